// Selection params as JSON, counts as integers (params_json.h).

#include "params_json.h"

#include <array>
#include <cmath>
#include <cstdint>

namespace keypose::cli {

bool is_count_param(std::string_view name) noexcept {
  static constexpr std::array<std::string_view, 14> kCounts = {
      "keys",       "requested_keys", "clusters",        "seed",       "swarm_size",
      "iterations", "pca_dims",       "curves",          "candidates", "below_threshold",
      "filled",     "posed_frames",   "longest_segment", "max_segment"};
  for (std::string_view c : kCounts) {
    if (c == name) return true;
  }
  return false;
}

nlohmann::ordered_json params_json(const std::vector<std::pair<std::string, double>>& params) {
  constexpr double kExactLimit = 9007199254740992.0;  // 2^53: every whole double up to it is exact
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [name, value] : params) {
    if (is_count_param(name) && value >= 0 && value <= kExactLimit && std::floor(value) == value) {
      j[name] = static_cast<std::uint64_t>(value);
    } else {
      j[name] = value;
    }
  }
  return j;
}

}  // namespace keypose::cli
