#pragma once
// Rebuilding a motion from its key frames.

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "keypose/error.h"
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
  /// Per-joint quaternion components blended linearly between neighbouring keys (the later key's
  /// sign chosen in the earlier one's hemisphere), then normalised; positions linear. What
  /// Blender plays from quaternion F-curves with LINEAR keys and what game engines do at run time;
  /// independent of the bones' rest orientation (docs/algorithms.md). Joints with one rotation
  /// channel are blended as quaternions too; joints with two, linearly per channel.
  kNlerp,
};

/// Every interpolation, in the order of the enum (for lists a message or a check walks).
inline constexpr std::array<Interpolation, 4> kInterpolations{Interpolation::kLinear, Interpolation::kSlerp,
                                                              Interpolation::kCubic, Interpolation::kNlerp};

/// "linear", "slerp", "cubic", "nlerp".
const char* interpolation_name(Interpolation interpolation) noexcept;
/// The interpolation of one of those names; nullopt for any other.
std::optional<Interpolation> parse_interpolation(std::string_view name) noexcept;

struct ReconstructOptions {
  Interpolation interpolation = Interpolation::kLinear;
  /// Linear only: unwrap Euler angles between keys so a ±180° wrap is not interpolated the long
  /// way. Off by default, as in the paper.
  bool unwrap_angles = false;
};

/// The argument check of every function that takes key frames of a motion of `frames` frames:
/// kInvalidArgument, the message naming `name`, unless keys is not empty, strictly ascending (no
/// duplicate), every key < frames, the first key 0 and the last frames - 1.
Result<void> check_keys(std::span<const std::size_t> keys, std::size_t frames,
                        std::string_view name = "keys");

/// Cubic tangents, per frame (multiply by frames per second for per-second ones): central
/// differences (x[f+1] - x[f-1]) / 2, one-sided at the first and last frame (x[1] - x[0],
/// x[n-1] - x[n-2]), 0 for a one-frame motion. Rotations: of joint_rotation's quaternion
/// components, the neighbours' signs chosen nearest the rotation at f (q and -q are one rotation),
/// so the tangent belongs to joint_rotation(joint, frame f) as joint_rotation returns it.
/// kInvalidArgument when the motion fails check_motion, frame >= motion.frames or the joint's
/// channels are not columns of the motion.
Result<Quat> rotation_tangent(const Motion& motion, const Joint& joint, std::size_t frame);
/// The same for one channel (column of the motion matrix). kInvalidArgument when the motion fails
/// check_motion, column >= motion.channels() or frame >= motion.frames.
Result<double> channel_tangent(const Motion& motion, std::size_t column, std::size_t frame);
/// The rotation glTF CUBICSPLINE plays between keys a (s = 0) and b (s = 1) that are `frames`
/// frames apart: Hermite on the components of q0 and q1 (tangents m0, m1 per frame), normalised.
/// q1 and m1 are negated first when q1 lies on the other side of q0 (dot < 0), as a writer that
/// keeps consecutive keys in one hemisphere stores them.
Quat hermite_rotation(const Quat& q0, const Quat& m0, const Quat& q1, const Quat& m1, double s,
                      double frames) noexcept;

/// The frames of motion [first, first + count) as a motion of their own (same skeleton).
/// kInvalidArgument when the motion fails check_motion or first + count > motion.frames.
Result<Motion> slice_frames(const Motion& motion, std::size_t first, std::size_t count);

/// A motion with motion.frames frames whose key frames equal the original's and whose other frames
/// are interpolated. keys: sorted unique frame indices of motion, first 0 and last frames-1.
/// kInvalidArgument when the motion fails check_motion or has no frames, or the keys fail
/// check_keys. (The segment-by-segment interpolator that reconstruct is built on, for callers that
/// try many segments, is private: src/reconstruct/segment_interpolator.h.)
Result<Motion> reconstruct(const Motion& motion, std::span<const std::size_t> keys,
                           const ReconstructOptions& options = {});

}  // namespace keypose
