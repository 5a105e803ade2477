// The SIMD forward kinematics lanes (fk_kernels.h): four or eight frames posed at once, built
// for three instruction sets (KEYPOSE_LANES_CLONES), their body in fk_lanes_body.h. The only file
// compiled with -ffp-contract=fast (CMakeLists.txt): where the clone has FMA, a * b + c is fused;
// fk_lanes_exact.cpp builds the same body without it.

#include "fk_lanes_body.h"

namespace keypose {

// Built three times where the compiler can (KEYPOSE_LANES_CLONES, fk_kernels.h). A lane's
// numbers do not depend on the lane count: each lane runs the same operations on its own frame.
std::size_t detail::fk_lanes_scratch_size(const Skeleton& skeleton, std::size_t lanes) noexcept {
  return (skeleton.joints.size() * 9 + rotation_channel_count(skeleton) * 2) * lanes;
}

KEYPOSE_LANES_CLONES
void detail::forward_kinematics_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                                      std::span<double> out, std::span<double> scratch) noexcept {
  fk_lanes<kFkLanes, false>(skeleton, RowChannels<kFkLanes>(frames), out, scratch);
}

KEYPOSE_LANES_CLONES
void detail::forward_kinematics_wide_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                                           std::span<double> out, std::span<double> scratch) noexcept {
  fk_lanes<kFkWideLanes, false>(skeleton, RowChannels<kFkWideLanes>(frames), out, scratch);
}

KEYPOSE_LANES_CLONES
void detail::forward_kinematics_wide_lanes_linear(const Skeleton& skeleton, std::span<const double> start,
                                                  std::span<const double> change, std::span<const double> t,
                                                  std::span<double> out, std::span<double> scratch) noexcept {
  assert(start.size() == skeleton.channel_count() && change.size() == start.size());
  fk_lanes<kFkWideLanes, false>(skeleton, LinearChannels<kFkWideLanes>(start, change, t), out, scratch);
}

}  // namespace keypose
