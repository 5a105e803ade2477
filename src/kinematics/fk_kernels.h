#pragma once
// The allocation-free forward kinematics kernels, unchecked: the position error, the optimal and
// exact-budget selectors, the unit rule and the drawings pose every frame through them, so they
// check nothing. The public, checked entries are forward_kinematics and world_positions
// (keypose/kinematics.h); a caller here has checked its motion (check_motion) first.

#include <cstddef>
#include <span>

#include "keypose/kinematics.h"

// Built three times where the compiler can (GCC on x86-64): for x86-64-v4 (AVX-512: eight lanes
// in one register), x86-64-v3 (AVX2 + FMA: four lanes in one instruction instead of two SSE2
// halves, multiply-adds fused) and baseline x86-64; the loader picks one for the CPU at hand
// (ifunc). Same formulas either way; fused multiply-adds round once instead of twice, so the
// clones differ in the last bits only. For the kernels below and the loops over their lanes.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__gnu_linux__)
#define KEYPOSE_LANES_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define KEYPOSE_LANES_CLONES
#endif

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

/// Frames posed together by forward_kinematics_wide_lanes: two AVX2 or one AVX-512 register of
/// doubles. For callers that pose many frames per call (the optimal position search).
inline constexpr std::size_t kFkWideLanes = 8;

/// Doubles of scratch forward_kinematics_lanes (lanes = kFkLanes) or forward_kinematics_wide_lanes
/// (lanes = kFkWideLanes) needs: (joints * 9 + rotation channels * 2) * lanes (the world
/// rotations, then a sine and a cosine per rotation channel).
std::size_t fk_lanes_scratch_size(const Skeleton& skeleton, std::size_t lanes = kFkLanes) noexcept;

/// Joint positions (End Sites left out) of up to kFkLanes frames at once, vectorised across the
/// frames: the same numbers as forward_kinematics for each frame (to rounding: the sines come
/// from sincos_deg in either), several times faster. frames[l] is the channel row of lane l
/// (skeleton.channel_count() values); 1 <= frames.size() <= kFkLanes, lanes beyond it repeat the
/// last frame. out[(j * 3 + axis) * kFkLanes + l] receives coordinate axis (0 x, 1 y, 2 z) of
/// joint j in lane l, skeleton units; out.size() >= joints * 3 * kFkLanes. scratch receives the
/// world rotations and the channels' sines: scratch.size() >= fk_lanes_scratch_size(skeleton).
void forward_kinematics_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                              std::span<double> out, std::span<double> scratch) noexcept;

/// forward_kinematics_lanes with kFkWideLanes lanes: frames.size() <= kFkWideLanes, out[(j * 3 +
/// axis) * kFkWideLanes + l], out.size() >= joints * 3 * kFkWideLanes, scratch.size() >=
/// fk_lanes_scratch_size(skeleton, kFkWideLanes). Each lane's numbers equal those of
/// forward_kinematics_lanes for the same frame, to the bit (the same operations per lane).
void forward_kinematics_wide_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                                   std::span<double> out, std::span<double> scratch) noexcept;

/// forward_kinematics_wide_lanes with the numbers of the scalar forward_kinematics to the bit, in
/// every lane and every clone (fk_lanes_exact.cpp: the same kernel without contraction, the scalar
/// order of operations), at the speed of the lanes: for the foot contacts (ChainPositions,
/// src/metrics/posed_joints.h), whose contacts, slide and contact error must equal those of the
/// scalar math. frames, out and scratch as for forward_kinematics_wide_lanes; out holds the
/// joints only (End Sites left out).
void forward_kinematics_exact_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                                    std::span<double> out, std::span<double> scratch) noexcept;

/// forward_kinematics_wide_lanes of frames on a line between two keys, without building them:
/// lane l poses the frame whose channel c is start[c] + t[l] * change[c] (SegmentInterpolator::
/// frame's formula for linear interpolation; fused into a multiply-add where the CPU has one).
/// start.size() == change.size() == skeleton.channel_count(); 1 <= t.size() <= kFkWideLanes, lanes
/// beyond it repeat the last t; 0 <= t[l] <= 1. out and scratch as for
/// forward_kinematics_wide_lanes. A channel with |start| + |change| >= 1e15 or not finite takes
/// the scalar sines for all lanes (never on real data).
void forward_kinematics_wide_lanes_linear(const Skeleton& skeleton, std::span<const double> start,
                                          std::span<const double> change, std::span<const double> t,
                                          std::span<double> out, std::span<double> scratch) noexcept;

}  // namespace keypose::detail
