// Evenly spaced key frames: the simplest baseline for the paper's method.

#include <algorithm>
#include <cmath>

#include "keypose/select.h"

namespace keypose {

std::size_t default_uniform_count(std::size_t rows) noexcept {
  const auto n = static_cast<std::size_t>(std::llround(0.05 * static_cast<double>(rows)));
  return std::min(rows, std::max<std::size_t>(n, 2));
}

Result<KeySelection> select_uniform(std::size_t rows, std::size_t count) {
  if (auto ok = check_key_budget(rows, count); !ok) return std::unexpected(ok.error());
  KeySelection sel;
  sel.method = "uniform";
  sel.params = {{"keys", static_cast<double>(count)}};
  const double step = static_cast<double>(rows - 1) / static_cast<double>(count - 1);
  for (std::size_t i = 0; i < count; ++i) {
    // Rounding the ideal position; with count <= rows the step is >= 1, so keys stay unique.
    sel.keys.push_back(static_cast<std::size_t>(std::llround(step * static_cast<double>(i))));
  }
  return sel;
}

}  // namespace keypose
