#pragma once
// Greedy key removal with a lazily updated heap: the one loop behind select_greedy (the paper's
// E, src/select/greedy.cpp) and the position-bounded greedy of select_max_error (centimetres,
// src/budget/error_budget.cpp).
//
// Internal to src/select (greedy.cpp and error_budget.cpp). Header-only and free of any stage's
// types: only the removal cost and the stop rule differ between the callers; they come in as
// callables.

#include <cstddef>
#include <functional>
#include <queue>
#include <vector>

namespace keypose::detail {

/// Starts with every frame 0..n-1 a key and removes, one at a time, the interior key whose
/// removal is cheapest, until stop says so or only the two end frames are left.
///
/// cost(p, k, q) -> double: what removing key k costs while its neighbouring keys are p < k < q
/// (any unit; smaller is better). It is called once for each interior key at the start and,
/// after each removal, once for each of the two neighbours of the removed key (the only costs
/// a removal changes), so the whole run makes O(n) calls and O(n log n) heap operations.
/// stop(cheapest_cost, keys_left) -> bool: called before each removal with the cost of the
/// cheapest removal and the current key count; true ends the run with that removal not made.
/// Ties in cost go to the earlier frame, so the run is deterministic.
/// Returns the remaining keys, sorted, always holding 0 and n-1 (for n >= 1; empty for n = 0).
template <class Cost, class Stop>
std::vector<std::size_t> greedy_remove_keys(std::size_t n, Cost&& cost, Stop&& stop) {
  if (n == 0) return {};
  std::vector<std::size_t> prev(n);
  std::vector<std::size_t> next(n);
  std::vector<std::size_t> version(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    prev[k] = k == 0 ? 0 : k - 1;
    next[k] = k + 1;
  }
  struct Entry {
    double cost;
    std::size_t key;
    std::size_t version;
    bool operator>(const Entry& o) const noexcept { return cost != o.cost ? cost > o.cost : key > o.key; }
  };
  // Lazy deletion: a key's old entries stay in the heap and are skipped by their version stamp.
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  auto cost_of = [&](std::size_t k) { return static_cast<double>(cost(prev[k], k, next[k])); };
  for (std::size_t k = 1; k + 1 < n; ++k) heap.push({cost_of(k), k, 0});
  std::size_t remaining = n;
  while (!heap.empty()) {
    const Entry e = heap.top();
    if (e.version != version[e.key]) {  // stale
      heap.pop();
      continue;
    }
    if (stop(e.cost, remaining)) break;
    heap.pop();
    const std::size_t p = prev[e.key];
    const std::size_t q = next[e.key];
    next[p] = q;
    prev[q] = p;
    version[e.key] = static_cast<std::size_t>(-1);  // removed: every entry of it is stale
    --remaining;
    if (p != 0) heap.push({cost_of(p), p, ++version[p]});
    if (q != n - 1) heap.push({cost_of(q), q, ++version[q]});
  }
  std::vector<std::size_t> keys;
  keys.reserve(remaining);
  for (std::size_t k = 0; k < n; k = next[k]) keys.push_back(k);
  return keys;
}

}  // namespace keypose::detail
