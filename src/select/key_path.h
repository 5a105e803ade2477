#pragma once
// Internal to src/select: reading the keys back from the table of a key-count dynamic program
// (optimal.cpp for E, optimal_position.cpp for the centimetre error).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace keypose::detail {

/// The key_count keys of the best path that ends at frame frames - 1, where from[j * key_count + k]
/// is the key before frame j on the best path of k + 1 keys that ends at j (k >= 1).
inline std::vector<std::size_t> backtrack_keys(std::span<const std::uint32_t> from, std::size_t frames,
                                               std::size_t key_count) {
  std::vector<std::size_t> keys(key_count);
  std::size_t j = frames - 1;
  for (std::size_t k = key_count - 1;; --k) {
    keys[k] = j;
    if (k == 0) break;
    j = from[j * key_count + k];
  }
  return keys;
}

}  // namespace keypose::detail
