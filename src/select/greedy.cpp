// Greedy error-driven key removal: start with every frame a key and remove, one at a time, the
// key whose removal raises the paper's E least (linear interpolation of all channels).
//
// Removing key k between its neighbours p and q replaces segments [p, k] and [k, q] by [p, q],
// so the rise in the error sum is C(p, q) - C(p, k) - C(k, q) (segment_cost.h, O(dims) each).
// A removal changes only the costs of the two neighbours; the loop (greedy_removal.h, shared with
// the centimetre bound of select_max_error) recomputes just those, so the run is O(n log n * dims).

#include <limits>
#include <vector>

#include "keypose/select_extra.h"
#include "select/common/greedy_removal.h"
#include "select/common/segment_cost.h"

namespace keypose {

Result<KeySelection> select_greedy(const Motion& motion, std::size_t key_count,
                                   std::span<const std::size_t> pinned) {
  const std::size_t n = motion.frames;
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(n, key_count); !ok) return std::unexpected(ok.error());
  if (auto ok = check_pinned(n, pinned, key_count); !ok) return std::unexpected(ok.error());
  const detail::LinearSegmentCost cost(motion.values.data(), n, motion.channels());
  std::vector<char> is_pinned(n, 0);
  for (std::size_t p : pinned) is_pinned[p] = 1;
  // A pinned key costs infinitely much to remove; check_pinned made sure the count is reached
  // before only pinned keys (and the ends) are left, so the stop rule never sees that cost.
  constexpr double kKeep = std::numeric_limits<double>::infinity();
  KeySelection sel;
  sel.method = "greedy";
  sel.keys = detail::greedy_remove_keys(
      n,
      [&](std::size_t p, std::size_t k, std::size_t q) {
        return is_pinned[k] ? kKeep : cost(p, q) - cost(p, k) - cost(k, q);
      },
      [&](double cheapest, std::size_t keys_left) { return keys_left <= key_count || cheapest == kKeep; });
  sel.params = {{"keys", static_cast<double>(sel.keys.size())}};
  if (!pinned.empty()) sel.params.push_back({"pinned", static_cast<double>(pinned.size())});
  return sel;
}

}  // namespace keypose
