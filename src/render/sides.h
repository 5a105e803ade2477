#pragma once
// Left/right from joint names, shared by the bone colours (skeleton_bones) and the lateral axis
// of the up-axis rule (detect_up_axis). Internal to keypose_render.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "keypose/motion.h"
#include "keypose/pose_track.h"

namespace keypose::detail {

/// The side a joint's own name gives it and the index of its mirrored twin: a Left/left/L/l
/// prefix whose Right/right/R/r counterpart names another joint (and the mirror), else a
/// _L/_l/.L suffix with its _R/_r/.R twin (and the mirror). kCentre and nullopt otherwise.
inline std::pair<BodySide, std::optional<std::size_t>> name_side(const Skeleton& skeleton,
                                                                 const std::string& name) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 4> kPrefixes = {
      {{"Left", "Right"}, {"left", "right"}, {"L", "R"}, {"l", "r"}}};
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 3> kSuffixes = {
      {{"_L", "_R"}, {"_l", "_r"}, {".L", ".R"}}};
  for (const auto& [l, r] : kPrefixes) {
    for (int mirror = 0; mirror < 2; ++mirror) {
      const std::string_view mine = mirror == 0 ? l : r;
      const std::string_view other = mirror == 0 ? r : l;
      if (name.size() > mine.size() && std::string_view(name).starts_with(mine)) {
        const std::string twin = std::string(other) + name.substr(mine.size());
        if (auto t = skeleton.find(twin)) return {mirror == 0 ? BodySide::kLeft : BodySide::kRight, t};
      }
    }
  }
  for (const auto& [l, r] : kSuffixes) {
    for (int mirror = 0; mirror < 2; ++mirror) {
      const std::string_view mine = mirror == 0 ? l : r;
      const std::string_view other = mirror == 0 ? r : l;
      if (name.size() > mine.size() && std::string_view(name).ends_with(mine)) {
        const std::string twin = name.substr(0, name.size() - mine.size()) + std::string(other);
        if (auto t = skeleton.find(twin)) return {mirror == 0 ? BodySide::kLeft : BodySide::kRight, t};
      }
    }
  }
  return {BodySide::kCentre, std::nullopt};
}

}  // namespace keypose::detail
