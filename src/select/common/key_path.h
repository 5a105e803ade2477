#pragma once
// Internal to src/select: reading the keys back from the table of a key-count dynamic program
// (optimal.cpp for E, optimal_position.cpp for the centimetre error), and the pinned rows a
// segment of those programs (and of the exact budget, exact_budget.cpp) may not span.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "keypose/motion.h"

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

/// For every row j of rows: the largest pinned row below j, else 0. A segment (i, j) spans no
/// pinned row iff i >= pin_before[j]; a path of such segments from row 0 to the last row passes
/// through every pin. pinned: sorted and unique (check_pinned).
inline std::vector<std::size_t> pin_before_rows(std::size_t rows, std::span<const std::size_t> pinned) {
  std::vector<std::size_t> pin_before(rows, 0);
  for (std::size_t j = 1, pin = 0, next = 0; j < rows; ++j) {
    while (next < pinned.size() && pinned[next] < j) pin = pinned[next++];
    pin_before[j] = pin;
  }
  return pin_before;
}

/// For every row i of rows: the smallest pinned row above i, else the last row (rows - 1). A
/// segment (i, j) spans no pinned row iff j <= pin_after[i]. pinned: sorted and unique.
inline std::vector<std::size_t> pin_after_rows(std::size_t rows, std::span<const std::size_t> pinned) {
  std::vector<std::size_t> pin_after(rows, rows == 0 ? 0 : rows - 1);
  std::size_t next = pinned.size();
  for (std::size_t i = rows; i-- > 0;) {
    while (next > 0 && pinned[next - 1] > i) --next;
    pin_after[i] = next < pinned.size() ? pinned[next] : rows - 1;
  }
  return pin_after;
}

/// The E-optimal path of select_optimal (optimal.cpp), its keys and summed E, among the key sets
/// whose segments span at most max_segment frames (0: no bound) and no pinned row; nullopt when
/// no such key set exists. Preconditions: the motion passes check_motion, key_count passes
/// check_key_budget, pinned passes check_pinned. select_optimal is this with max_segment 0; the
/// optimal position search takes its start bound from it.
struct EOptimalPath {
  double total = 0.0;
  std::vector<std::size_t> keys;
};
std::optional<EOptimalPath> e_optimal_path(const Motion& motion, std::size_t key_count,
                                           std::span<const std::size_t> pinned, std::size_t max_segment);

}  // namespace keypose::detail
