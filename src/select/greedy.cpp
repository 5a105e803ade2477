// Greedy error-driven key removal: start with every frame a key and remove, one at a time, the
// key whose removal raises the paper's E least (linear interpolation of all channels).
//
// Removing key k between its neighbours p and q replaces segments [p, k] and [k, q] by [p, q],
// so the rise in the error sum is C(p, q) - C(p, k) - C(k, q) (segment_cost.h, O(dims) each).
// A removal changes only the costs of the two neighbours; the loop (greedy_removal.h, shared with
// the centimetre bound of select_max_error) recomputes just those, so the run is O(n log n * dims).

#include <vector>

#include "greedy_removal.h"
#include "keypose/select_extra.h"
#include "segment_cost.h"

namespace keypose {

Result<KeySelection> select_greedy(const Motion& motion, std::size_t key_count) {
  const std::size_t n = motion.frames;
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(n, key_count); !ok) return std::unexpected(ok.error());
  const detail::LinearSegmentCost cost(motion.values.data(), n, motion.channels());
  KeySelection sel;
  sel.method = "greedy";
  sel.keys = detail::greedy_remove_keys(
      n, [&](std::size_t p, std::size_t k, std::size_t q) { return cost(p, q) - cost(p, k) - cost(k, q); },
      [&](double, std::size_t keys_left) { return keys_left <= key_count; });
  sel.params = {{"keys", static_cast<double>(sel.keys.size())}};
  return sel;
}

}  // namespace keypose
