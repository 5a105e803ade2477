#pragma once
// A lower bound of a frame's position error in one segment from its error in another segment
// with the same start key, without posing it: optimal --objective position drops most hopeless
// long segments this way (docs/algorithms.md, "optimal --objective position").
//
// With linear interpolation (unwrapped or not) the rebuilt channels of frame a + o in segment
// (a, b) are x_a + o * slope(a, b), so between segments (a, r) and (a, b) every channel of that
// frame differs by o * |slope(a, b) - slope(a, r)|. Forward kinematics turns a channel change into
// a bounded joint movement: changing rotation channel c of joint J by d radians, all else fixed,
// turns J's subtree rigidly about an axis through J, so a joint j below J moves by at most
// |d| * |p_j - p_J| <= |d| * (the bone lengths from J down to j); changing J's position channels
// by a vector v moves J and its subtree by |v|. Changing the channels one after another, the
// summed movement of all joints is at most rate * o, rate = sum_c weight_c * |delta slope_c| +
// sum_J joints(J) * |delta slope of J's position channels|, and by the triangle inequality the
// frame's cost (summed joint distance to the original) in (a, b) is at least its cost in (a, r)
// minus rate * o. A bone with position channels is bounded by its largest values in the motion
// (a rebuilt frame lies between the motion's frames, channel by channel).

#include <array>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "keypose/motion.h"
#include "keypose/reconstruct.h"

namespace keypose::detail {

class SlackBound {
 public:
  /// Precondition: the motion passes check_motion.
  SlackBound(const Motion& motion, const ReconstructOptions& options);

  /// True when the rebuilt channels are linear in the offset (linear interpolation, unwrapped or
  /// not; not slerp or cubic), so that rate() bounds anything.
  static bool applies_to(const ReconstructOptions& options) noexcept {
    return options.interpolation == Interpolation::kLinear;
  }
  [[nodiscard]] bool applies() const noexcept { return applies_; }

  /// Summed joint movement (skeleton units) per frame of offset between two segments of one
  /// start whose channel slopes (SegmentInterpolator::linear_slopes) are given, enlarged against
  /// rounding.
  [[nodiscard]] double rate(std::span<const double> slopes, std::span<const double> other) const;

  /// A lower bound (>= 0) of the cost of frame a + offset in one segment from its cost `recorded`
  /// in the other and the rate between them; rounding of either cost cannot make it too large.
  [[nodiscard]] double frame_lower_bound(double recorded, std::size_t offset, double rate) const noexcept;

 private:
  struct Translation {
    std::array<std::size_t, 3> columns{};
    std::size_t count = 0;
    double joints = 0;  // the joints it moves: its joint's subtree
  };
  bool applies_;
  std::vector<std::pair<std::size_t, double>> rotation_weights_;  // column, units per degree
  std::vector<Translation> translations_;
  double frame_epsilon_ = 0.0;
};

}  // namespace keypose::detail
