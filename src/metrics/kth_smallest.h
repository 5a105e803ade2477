#pragma once
// Internal to keypose: the selection behind position_error's p95 (src/metrics/position_error.cpp).

#include <cstddef>
#include <span>

namespace keypose::detail {

/// The k-th smallest of values (k 0-based, k < values.size(), no NaN): what std::nth_element
/// gives, in a few passes instead of its ~10 ns per value. Values are bucketed by the top 12 bits
/// (sign and exponent) of an order-preserving key of their bits, then those of rank k's bucket by
/// the next 8; only the values sharing rank k's 20 bits are then selected exactly. Allocates
/// nothing. Reorders values.
double kth_smallest(std::span<double> values, std::size_t k);

}  // namespace keypose::detail
