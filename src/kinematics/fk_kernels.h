#pragma once
// The allocation-free forward kinematics kernels, unchecked: the position error, the optimal and
// exact-budget selectors, the unit rule and the drawings pose every frame through them, so they
// check nothing. The public, checked entries are forward_kinematics and world_positions
// (keypose/kinematics.h); a caller here has checked its motion (check_motion) first.

#include <cstddef>
#include <span>

#include "keypose/kinematics.h"

namespace keypose::detail {

/// Forward kinematics of one frame into caller storage. Preconditions: the skeleton passes
/// check_skeleton, frame.size() == skeleton.channel_count(), points.size() ==
/// fk_point_count(skeleton) (joints, then end sites, skeleton units), world_rotations.size() ==
/// skeleton.joints.size() (receives each joint's world rotation, parent_world * R).
void forward_kinematics(const Skeleton& skeleton, std::span<const double> frame, std::span<Vec3> points,
                        std::span<Mat3> world_rotations) noexcept;

/// The same into a Pose (stack scratch for real skeletons). Preconditions as above.
void forward_kinematics(const Skeleton& skeleton, std::span<const double> frame, Pose& out);

/// Frames posed together by forward_kinematics_lanes: one SIMD pass of doubles.
inline constexpr std::size_t kFkLanes = 4;

/// Doubles of scratch forward_kinematics_lanes needs: (joints * 9 + rotation channels * 2) *
/// kFkLanes (the world rotations, then a sine and a cosine per rotation channel).
std::size_t fk_lanes_scratch_size(const Skeleton& skeleton) noexcept;

/// Joint positions (End Sites left out) of up to kFkLanes frames at once, vectorised across the
/// frames: the same numbers as forward_kinematics for each frame (to rounding: the sines come
/// from sincos_deg in either), several times faster. frames[l] is the channel row of lane l
/// (skeleton.channel_count() values); 1 <= frames.size() <= kFkLanes, lanes beyond it repeat the
/// last frame. out[(j * 3 + axis) * kFkLanes + l] receives coordinate axis (0 x, 1 y, 2 z) of
/// joint j in lane l, skeleton units; out.size() >= joints * 3 * kFkLanes. scratch receives the
/// world rotations and the channels' sines: scratch.size() >= fk_lanes_scratch_size(skeleton).
void forward_kinematics_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                              std::span<double> out, std::span<double> scratch) noexcept;

}  // namespace keypose::detail
