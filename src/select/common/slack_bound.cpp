#include "slack_bound.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace keypose::detail {

SlackBound::SlackBound(const Motion& motion, const ReconstructOptions& options)
    : applies_(applies_to(options)) {
  const Skeleton& sk = motion.skeleton;
  const std::size_t joints = sk.joints.size();
  std::vector<double> bone(joints, 0.0);  // bound of |translation from the parent|
  std::vector<std::size_t> translation_joint;
  double largest_value = 0.0;
  for (std::size_t j = 0; j < joints; ++j) {
    const Joint& joint = sk.joints[j];
    Vec3 t{std::abs(joint.offset.x), std::abs(joint.offset.y), std::abs(joint.offset.z)};
    Translation translation;
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      const std::size_t column = joint.first_channel + k;
      double most = 0.0;
      for (std::size_t f = 0; f < motion.frames; ++f)
        most = std::max(most, std::abs(motion.frame(f)[column]));
      largest_value = std::max(largest_value, most);
      if (is_rotation(joint.channels[k])) continue;
      translation.columns[translation.count++] = column;
      switch (channel_axis(joint.channels[k])) {
        case 0: t.x = most; break;
        case 1: t.y = most; break;
        default: t.z = most; break;
      }
    }
    bone[j] = std::sqrt(t.x * t.x + t.y * t.y + t.z * t.z);
    if (translation.count > 0) {
      translations_.push_back(translation);
      translation_joint.push_back(j);
    }
  }
  // reach[J]: the sum over the joints j below J of the bone lengths from J down to j; below[J]:
  // the joints of J's subtree, J included. Parents precede children (check_skeleton).
  std::vector<double> reach(joints, 0.0);
  std::vector<std::size_t> below(joints, 0);
  for (std::size_t j = 0; j < joints; ++j) {
    ++below[j];
    double length = 0.0;
    for (std::size_t k = j; sk.joints[k].parent >= 0;) {
      length += bone[k];
      k = static_cast<std::size_t>(sk.joints[k].parent);
      reach[k] += length;
      ++below[k];
    }
  }
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  double total_weight = 0.0;
  for (std::size_t j = 0; j < joints; ++j) {
    const Joint& joint = sk.joints[j];
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      if (!is_rotation(joint.channels[k]) || reach[j] == 0.0) continue;
      rotation_weights_.emplace_back(joint.first_channel + k, reach[j] * kRadPerDeg);
      total_weight += reach[j] * kRadPerDeg;
    }
  }
  for (std::size_t g = 0; g < translations_.size(); ++g)
    translations_[g].joints = static_cast<double>(below[translation_joint[g]]);
  // Rounding of a frame's cost and of its rebuilt channels, far above what the arithmetic can
  // lose: a coordinate is at most a root position plus the skeleton's reach.
  double coordinates = 2.0 * largest_value;
  for (const double b : bone) coordinates += b;
  frame_epsilon_ =
      1e-10 * (static_cast<double>(joints) * coordinates + total_weight * (largest_value + 360.0));
}

double SlackBound::rate(std::span<const double> slopes, std::span<const double> other) const {
  double rate = 0.0;
  for (const auto& [column, weight] : rotation_weights_)
    rate += weight * std::abs(slopes[column] - other[column]);
  for (const Translation& t : translations_) {
    double d2 = 0.0;
    for (std::size_t k = 0; k < t.count; ++k) {
      const double d = slopes[t.columns[k]] - other[t.columns[k]];
      d2 += d * d;
    }
    rate += t.joints * std::sqrt(d2);
  }
  return rate * (1.0 + 1e-9);
}

double SlackBound::frame_lower_bound(double recorded, std::size_t offset, double rate) const noexcept {
  return std::max(0.0, recorded * (1.0 - 1e-9) - static_cast<double>(offset) * rate - frame_epsilon_);
}

}  // namespace keypose::detail
