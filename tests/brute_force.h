#pragma once
// The brute-force reference of the exact error budget's tests (contacts_test.cpp,
// joint_promise_test.cpp): every key set of a small motion tried.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace keypose::test {

/// The fewest keys of an n-frame motion (2 <= n <= 24: 2^(n-2) key sets) among the key sets,
/// frames 0 and n - 1 always keys, that keeps(keys) accepts; n when only every frame does (keeps
/// is not asked about the key sets with n keys or more than the fewest found so far).
template <typename Keeps>
std::size_t fewest_keys_by_brute_force(std::size_t n, Keeps&& keeps) {
  std::size_t fewest = n;
  for (std::uint32_t mask = 0; mask < (1U << (n - 2)); ++mask) {
    std::vector<std::size_t> keys{0};
    for (std::size_t k = 1; k + 1 < n; ++k) {
      if ((mask >> (k - 1)) & 1U) keys.push_back(k);
    }
    keys.push_back(n - 1);
    if (keys.size() < fewest && keeps(keys)) fewest = keys.size();
  }
  return fewest;
}

}  // namespace keypose::test
