#pragma once
// Internal to keypose: the selection behind position_error's p95 (src/metrics/position_error.cpp).

#include <cstddef>
#include <span>

namespace keypose {
class Workspace;
}

namespace keypose::detail {

/// The buckets of kth_smallest's table of counts (64 KB of std::uint32_t).
inline constexpr std::size_t kKthSmallestBuckets = std::size_t{1} << 14;

/// The k-th smallest of values (k 0-based, k < values.size(), no NaN): what std::nth_element
/// gives, in two passes instead of its ~10 ns per value. Values are bucketed by the top 14 bits
/// of an order-preserving key of their bits; only the bucket holding rank k is then selected
/// exactly. Reorders values. The table of counts comes from workspace's kept table when given
/// (Workspace::take_counts), so that a loop over files fills it in place instead of allocating it.
double kth_smallest(std::span<double> values, std::size_t k, Workspace* workspace = nullptr);

}  // namespace keypose::detail
