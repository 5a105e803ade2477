#pragma once
// Internal to the library: the distance between one joint in two outputs of
// forward_kinematics_lanes, as position_error measures it. position_error.cpp and the exact error
// budget (src/budget/exact_budget.cpp) share it, so that a bound the budget checks frame by frame
// is the bound position_error then reports, to the bit.

#include <cmath>
#include <cstddef>
#include <span>

#include "kinematics/fk_kernels.h"

namespace keypose::detail {

/// Distance between joint j of lane la of a and joint j of lane lb of b, skeleton units; a and b
/// are laid out as forward_kinematics_lanes writes them (coordinate axis of joint j in lane l at
/// (j * 3 + axis) * kFkLanes + l).
inline double lane_distance(std::span<const double> a, std::size_t la, std::span<const double> b,
                            std::size_t lb, std::size_t j) noexcept {
  constexpr std::size_t L = kFkLanes;
  const std::size_t ia = j * 3 * L + la;
  const std::size_t ib = j * 3 * L + lb;
  const double dx = a[ia] - b[ib];
  const double dy = a[ia + L] - b[ib + L];
  const double dz = a[ia + 2 * L] - b[ib + 2 * L];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace keypose::detail
