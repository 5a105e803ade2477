#include "keypose/tpose.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace keypose {

namespace {
// RMS difference over rotation channels between two frames, in degrees.
double rotation_rms(const Motion& m, const std::vector<std::size_t>& columns, std::size_t a,
                    std::size_t b) {
  const auto fa = m.frame(a);
  const auto fb = m.frame(b);
  double sum = 0;
  for (std::size_t c : columns) {
    const double d = fa[c] - fb[c];
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(columns.size()));
}
}  // namespace

std::optional<std::size_t> detect_tpose(const Motion& motion, const TposeOptions& options) {
  if (motion.frames < 3 || motion.skeleton.joints.empty()) return std::nullopt;
  std::vector<std::size_t> rotation_columns;
  for (const Joint& j : motion.skeleton.joints) {
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      if (is_rotation(j.channels[c])) rotation_columns.push_back(j.first_channel + c);
    }
  }
  if (rotation_columns.empty()) return std::nullopt;
  const Joint& root = motion.skeleton.joints.front();
  const auto first = motion.frame(0);
  for (std::size_t c = 0; c < root.channels.size(); ++c) {
    if (is_rotation(root.channels[c]) &&
        std::abs(first[root.first_channel + c]) > options.root_rotation_epsilon_deg)
      return std::nullopt;
  }
  const double jump = rotation_rms(motion, rotation_columns, 0, 1);
  // Median of the following neighbour differences (up to 200 of them: enough to be robust).
  std::vector<double> steps;
  const std::size_t last = std::min<std::size_t>(motion.frames - 1, 201);
  for (std::size_t f = 1; f < last; ++f) steps.push_back(rotation_rms(motion, rotation_columns, f, f + 1));
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  const double median = *mid;
  if (jump >= options.min_jump_deg && jump > options.jump_factor * median) return 0;
  return std::nullopt;
}

}  // namespace keypose
