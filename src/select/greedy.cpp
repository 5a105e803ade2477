// Greedy error-driven key removal: start with every frame a key and remove, one at a time, the
// key whose removal raises the paper's E least (linear interpolation of all channels).
//
// Removing key k between its neighbours p and q replaces segments [p, k] and [k, q] by [p, q],
// so the rise in the error sum is C(p, q) - C(p, k) - C(k, q) (segment_cost.h, O(dims) each).
// A removal changes only the costs of the two neighbours; the heap keeps stale entries and skips
// them by a version stamp per key (lazy deletion), so the whole run is O(n log n * dims).

#include <fmt/format.h>
#include <queue>
#include <vector>

#include "keypose/select_extra.h"
#include "segment_cost.h"

namespace keypose {

Result<KeySelection> select_greedy(const Motion& motion, std::size_t key_count) {
  const std::size_t n = motion.frames;
  if (n < 2) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("key frame selection needs at least 2 frames, got {}", n));
  }
  if (key_count < 2 || key_count > n) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("key count must be between 2 and the {} analysed frames, got {}", n, key_count));
  }
  const detail::LinearSegmentCost cost(motion.values.data(), n, motion.channels());
  std::vector<std::size_t> prev(n);
  std::vector<std::size_t> next(n);
  std::vector<std::size_t> version(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    prev[k] = k == 0 ? 0 : k - 1;
    next[k] = k + 1;
  }
  struct Entry {
    double delta;
    std::size_t key;
    std::size_t version;
    bool operator>(const Entry& o) const noexcept {
      // Ties: the earlier frame first, so the run is deterministic.
      return delta != o.delta ? delta > o.delta : key > o.key;
    }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  auto delta_of = [&](std::size_t k) {
    return cost(prev[k], next[k]) - cost(prev[k], k) - cost(k, next[k]);
  };
  for (std::size_t k = 1; k + 1 < n; ++k) heap.push({delta_of(k), k, 0});
  std::size_t remaining = n;
  while (remaining > key_count && !heap.empty()) {
    const Entry e = heap.top();
    heap.pop();
    if (e.version != version[e.key]) continue;  // stale
    const std::size_t p = prev[e.key];
    const std::size_t q = next[e.key];
    next[p] = q;
    prev[q] = p;
    version[e.key] = static_cast<std::size_t>(-1);  // removed: every entry of it is stale
    --remaining;
    // Only the neighbours' removal costs changed.
    if (p != 0) heap.push({delta_of(p), p, ++version[p]});
    if (q != n - 1) heap.push({delta_of(q), q, ++version[q]});
  }
  KeySelection sel;
  sel.method = "greedy";
  for (std::size_t k = 0; k < n; k = next[k]) sel.keys.push_back(k);
  sel.params = {{"keys", static_cast<double>(sel.keys.size())}};
  return sel;
}

Result<KeySelection> run_greedy_selector(const SelectorInput& input, const SelectionRequest& request) {
  auto count = request.key_count ? Result<std::size_t>(*request.key_count) : default_key_count(input, request);
  if (!count) return std::unexpected(count.error());
  return select_greedy(input.motion, *count);
}

}  // namespace keypose
