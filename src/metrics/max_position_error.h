#pragma once
// Internal to keypose: the early-exit position error that the error budgets test segments with
// (src/budget/error_budget.cpp). Defined in src/metrics/position_error.cpp beside position_error,
// whose posing it shares.

#include <cstddef>

#include "keypose/motion.h"

namespace keypose::detail {

/// Largest joint position error in cm of reconstructed frames [first, last] against original,
/// with early exit: returns as soon as a frame exceeds stop_above_cm (then the value returned is
/// only known to exceed it). Preconditions (the callers are internal and check them once):
/// skeletons with the same channels, equal frame counts, first <= last < frames, unit_cm > 0.
double max_position_error_cm(const Motion& original, const Motion& reconstructed, std::size_t first,
                             std::size_t last, double unit_cm, double stop_above_cm);

}  // namespace keypose::detail
