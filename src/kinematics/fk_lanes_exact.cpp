// The SIMD forward kinematics lanes with the scalar forward kinematics' numbers to the bit
// (forward_kinematics_exact_lanes, fk_kernels.h): the body of fk_lanes_body.h with Exact = true,
// compiled with -ffp-contract=off (CMakeLists.txt), so that every lane does the scalar code's
// operations in its order, each rounded on its own, in every clone (x86-64-v4, -v3, baseline).
// For the foot contacts, whose numbers are those of the scalar world_positions (issue 27).

#include "fk_lanes_body.h"

namespace keypose {

KEYPOSE_LANES_CLONES
void detail::forward_kinematics_exact_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                                            std::span<double> out, std::span<double> scratch) noexcept {
  fk_lanes<kFkWideLanes, true>(skeleton, RowChannels<kFkWideLanes>(frames), out, scratch);
}

}  // namespace keypose
