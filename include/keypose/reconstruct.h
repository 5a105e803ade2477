#pragma once
// Rebuilding a motion from its key frames.

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "keypose/kinematics.h"
#include "keypose/motion.h"

namespace keypose {

enum class Interpolation : unsigned char {
  kLinear,  ///< the paper's: every channel linearly between neighbouring keys
  kSlerp,   ///< per-joint quaternion slerp for rotations, linear for positions
  /// Cubic Hermite between keys with tangents from the original motion at each key (central
  /// differences, one-sided at the ends; docs/algorithms.md): rotations as glTF CUBICSPLINE plays
  /// them (Hermite on quaternion components, then normalised), other channels by Hermite.
  kCubic,
};

/// "linear", "slerp", "cubic".
const char* interpolation_name(Interpolation interpolation) noexcept;
/// The interpolation of one of those names; nullopt for any other.
std::optional<Interpolation> parse_interpolation(std::string_view name) noexcept;

struct ReconstructOptions {
  Interpolation interpolation = Interpolation::kLinear;
  /// Linear only: unwrap Euler angles between keys so a ±180° wrap is not interpolated the long
  /// way. Off by default, as in the paper.
  bool unwrap_angles = false;
};

/// Cubic tangents, per frame (multiply by frames per second for per-second ones): central
/// differences (x[f+1] - x[f-1]) / 2, one-sided at the first and last frame (x[1] - x[0],
/// x[n-1] - x[n-2]), 0 for a one-frame motion. Rotations: of joint_rotation's quaternion
/// components, the neighbours' signs chosen nearest the rotation at f (q and -q are one rotation),
/// so the tangent belongs to joint_rotation(joint, frame f) as joint_rotation returns it.
Quat rotation_tangent(const Motion& motion, const Joint& joint, std::size_t frame) noexcept;
/// The same for one channel (column of the motion matrix).
double channel_tangent(const Motion& motion, std::size_t column, std::size_t frame) noexcept;
/// The rotation glTF CUBICSPLINE plays between keys a (s = 0) and b (s = 1) that are `frames`
/// frames apart: Hermite on the components of q0 and q1 (tangents m0, m1 per frame), normalised.
/// q1 and m1 are negated first when q1 lies on the other side of q0 (dot < 0), as a writer that
/// keeps consecutive keys in one hemisphere stores them.
Quat hermite_rotation(const Quat& q0, const Quat& m0, const Quat& q1, const Quat& m1, double s,
                      double frames) noexcept;

/// The frames of motion [first, first + count) as a motion of their own (same skeleton).
Motion slice_frames(const Motion& motion, std::size_t first, std::size_t count);

/// The frames between two keys, rebuilt one at a time into caller storage exactly as
/// reconstruct() rebuilds them (reconstruct() is built on it): for callers that try many
/// segments without building whole motions (optimal --objective position). Holds a reference to
/// the motion, which must outlive it; one instance per thread.
class SegmentInterpolator {
 public:
  SegmentInterpolator(const Motion& motion, const ReconstructOptions& options);
  /// Starts the segment between key frames a < b (their rotations, for slerp, are computed here).
  void set_segment(std::size_t a, std::size_t b);
  /// Writes frame a + offset (0 < offset < b - a) of the current segment into out, which holds
  /// motion.channels() values.
  void frame(std::size_t offset, std::span<double> out) const;

 private:
  void cubic_frame(double t, std::span<double> out) const;
  struct SlerpJoint {
    const Joint* joint;
    std::array<std::size_t, 3> cols;
    EulerOrder order;
    int axes = 3;  // 3: Euler order; 1 (cubic only): a single rotation channel about axis single_axis
    int single_axis = 0;
  };
  const Motion& motion_;
  ReconstructOptions options_;
  // Per channel, one byte each (a std::vector<bool> bit test per value kept frame() from being
  // vectorised): a rotation channel; written by a slerp joint.
  std::vector<unsigned char> is_rotation_;
  std::vector<unsigned char> slerped_;
  bool plain_linear_ = true;  // every channel linear, none unwrapped: frame() is one plain loop
  std::vector<SlerpJoint> slerp_joints_;
  std::vector<std::pair<Quat, Quat>> ends_;  // per slerp joint: rotation at a and at b
  std::vector<std::pair<Quat, Quat>> end_tangents_;  // cubic, per slerp joint: tangent at a and b
  std::vector<double> tangent_a_;  // cubic, per channel: tangent at a and at b
  std::vector<double> tangent_b_;
  std::size_t a_ = 0;
  std::size_t b_ = 0;
};

/// A motion with motion.frames frames whose key frames equal the original's and whose other frames
/// are interpolated. keys: sorted unique frame indices of motion, first 0 and last frames-1.
Motion reconstruct(const Motion& motion, std::span<const std::size_t> keys,
                   const ReconstructOptions& options = {});

}  // namespace keypose
