#pragma once
// Internal to keypose: the selection behind position_error's p95 (src/metrics/position_error.cpp).

#include <cstddef>
#include <span>

namespace keypose::detail {

/// The k-th smallest of values (k 0-based, k < values.size(), no NaN): what std::nth_element
/// gives, in two passes instead of its ~10 ns per value. Values are bucketed by the top 14 bits
/// of an order-preserving key of their bits; only the bucket holding rank k is then selected
/// exactly. Reorders values.
double kth_smallest(std::span<double> values, std::size_t k);

}  // namespace keypose::detail
