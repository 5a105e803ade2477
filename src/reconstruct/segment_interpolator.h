#pragma once
// The interpolation kernels of reconstruct(), unchecked: the optimal and exact-budget selectors
// rebuild every candidate segment frame by frame through them. The public, checked entries are
// reconstruct, rotation_tangent and channel_tangent (keypose/reconstruct.h); a caller here has
// checked its motion (check_motion) and keys first.

#include <array>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "keypose/kinematics.h"
#include "keypose/motion.h"
#include "keypose/reconstruct.h"

namespace keypose::detail {

/// rotation_tangent without its checks. Preconditions: the motion passes check_motion, frame <
/// motion.frames, the joint's channels are columns of the motion.
Quat rotation_tangent(const Motion& motion, const Joint& joint, std::size_t frame) noexcept;
/// channel_tangent without its checks. Preconditions: column < motion.channels(), frame <
/// motion.frames.
double channel_tangent(const Motion& motion, std::size_t column, std::size_t frame) noexcept;

/// The frames between two keys, rebuilt one at a time into caller storage exactly as
/// reconstruct() rebuilds them (reconstruct() is built on it): for callers that try many
/// segments without building whole motions (optimal --objective position). Holds a reference to
/// the motion, which must outlive it and pass check_motion; one instance per thread.
class SegmentInterpolator {
 public:
  SegmentInterpolator(const Motion& motion, const ReconstructOptions& options);
  /// Starts the segment between key frames a < b < motion.frames (their rotations, for slerp,
  /// are computed here).
  void set_segment(std::size_t a, std::size_t b);
  /// Writes frame a + offset (0 < offset < b - a) of the current segment into out, which holds
  /// motion.channels() values.
  void frame(std::size_t offset, std::span<double> out) const;
  /// When every channel of the current segment changes linearly with the offset (linear
  /// interpolation, unwrapped or not; not slerp or cubic), writes each channel's change per frame
  /// into out (motion.channels() values: frame(o)[c] = x_a[c] + o * out[c], to rounding) and
  /// returns true; otherwise returns false and leaves out alone.
  bool linear_slopes(std::span<double> out) const;
  /// The same as linear_slopes, but each channel's whole change from key a to key b: frame(o)[c]
  /// = x_a[c] + t * out[c] with t = o / (b - a), frame()'s own formula.
  bool linear_changes(std::span<double> out) const;

 private:
  void cubic_frame(double t, std::span<double> out) const;
  // Channel c's change from key a to key b as linear interpolation takes it (the short way round
  // with unwrap_angles), for frame() and linear_slopes().
  [[nodiscard]] double linear_change(std::size_t c, std::span<const double> fa,
                                     std::span<const double> fb) const noexcept;
  struct SlerpJoint {
    const Joint* joint;
    std::array<std::size_t, 3> cols;
    EulerOrder order;
    int axes = 3;  // 3: Euler order; 1 (cubic, nlerp): a single rotation channel about axis single_axis
    int single_axis = 0;
  };
  // Writes the joint's rotation q as its channels' angles, nearest the linear in-between at t.
  void write_rotation(const SlerpJoint& sj, const Quat& q, double t, std::span<double> out) const;
  const Motion& motion_;
  ReconstructOptions options_;
  // Per channel, one byte each (a std::vector<bool> bit test per value kept frame() from being
  // vectorised): a rotation channel; written by a slerp joint.
  std::vector<unsigned char> is_rotation_;
  std::vector<unsigned char> slerped_;
  bool plain_linear_ = true;  // every channel linear, none unwrapped: frame() is one plain loop
  std::vector<SlerpJoint> slerp_joints_;
  std::vector<std::pair<Quat, Quat>> ends_;          // per slerp joint: rotation at a and at b
  std::vector<std::pair<Quat, Quat>> end_tangents_;  // cubic, per slerp joint: tangent at a and b
  std::vector<double> tangent_a_;                    // cubic, per channel: tangent at a and at b
  std::vector<double> tangent_b_;
  std::size_t a_ = 0;
  std::size_t b_ = 0;
};

}  // namespace keypose::detail
