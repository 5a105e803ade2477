// The optimal key set for linear interpolation: dynamic programming over segment costs.
//
// E (paper, Sec. 3) of a key set is (1/n) sum_i |M1(i) - M2(i)|^2; with linear interpolation
// between neighbouring keys it splits into independent segment costs C(k_m, k_{m+1}) (see
// segment_cost.h), so the best N keys are a shortest path with exactly N - 1 edges from frame 0
// to frame n - 1:
//   D[j][k] = min_{i < j} D[i][k - 1] + C(i, j),   D[0][0] = 0,   answer D[n - 1][N - 1].
// Each C(i, j) is computed once, when column j is processed, and used for every k, so the time is
// O(n^2 (dims + N)) and the memory O(n N). No Knuth/Monge speed-up is used: C is not known to
// satisfy the quadrangle inequality for linear interpolation, so such a speed-up would not be
// provably exact.

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "keypose/select_extra.h"
#include "select/common/key_path.h"
#include "select/common/segment_cost.h"

namespace keypose {

double detail::linear_segment_cost(const Motion& motion, std::size_t i, std::size_t j) {
  // Direct evaluation (used by tests to check the prefix-sum formula).
  const std::size_t c = motion.channels();
  double cost = 0.0;
  for (std::size_t t = i + 1; t < j; ++t) {
    const double w = static_cast<double>(t - i) / static_cast<double>(j - i);
    for (std::size_t d = 0; d < c; ++d) {
      const double a = motion.values[i * c + d];
      const double b = motion.values[j * c + d];
      const double diff = motion.values[t * c + d] - ((1.0 - w) * a + w * b);
      cost += diff * diff;
    }
  }
  return cost;
}

std::optional<detail::EOptimalPath> detail::e_optimal_path(const Motion& motion, std::size_t key_count,
                                                           std::span<const std::size_t> pinned,
                                                           std::size_t max_segment) {
  const std::size_t n = motion.frames;
  const std::size_t cap = max_segment == 0 ? n - 1 : std::min(max_segment, n - 1);
  // A segment (i, j) may not span a pinned row: i >= the last pin before j. Every path then
  // passes through every pin, and the DP is otherwise unchanged (exact among those key sets).
  const std::vector<std::size_t> pin_before = detail::pin_before_rows(n, pinned);
  const detail::LinearSegmentCost cost(motion.values.data(), n, motion.channels());
  const std::size_t nk = key_count;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> best(n * nk, kInf);      // best[j * nk + k]: k + 1 keys, the last at j
  std::vector<std::uint32_t> from(n * nk, 0);  // the key before j on that path
  best[0] = 0.0;
  for (std::size_t j = 1; j < n; ++j) {
    // k + 1 keys end at j: at most j + 1 of them fit in 0..j, and the N - 1 - k keys still to
    // come need that many frames after j.
    const std::size_t k_hi = std::min(nk - 1, j);
    const std::size_t after = n - 1 - j;
    const std::size_t k_lo = (nk - 1 > after) ? nk - 1 - after : 1;
    if (k_lo > k_hi) continue;
    double* bj = &best[j * nk];
    std::uint32_t* fj = &from[j * nk];
    for (std::size_t i = std::max({k_lo - 1, pin_before[j], j - std::min(j, cap)}); i < j; ++i) {
      const double c = cost(i, j);
      const double* bi = &best[i * nk];
      const std::size_t kmax = std::min(k_hi, i + 1);
      for (std::size_t k = k_lo; k <= kmax; ++k) {
        const double cand = bi[k - 1] + c;
        if (cand < bj[k]) {
          bj[k] = cand;
          fj[k] = static_cast<std::uint32_t>(i);
        }
      }
    }
  }
  const double total = best[(n - 1) * nk + nk - 1];
  if (!(total < kInf)) return std::nullopt;
  return EOptimalPath{total, detail::backtrack_keys(from, n, nk)};
}

Result<KeySelection> select_optimal(const Motion& motion, std::size_t key_count,
                                    std::span<const std::size_t> pinned) {
  const std::size_t n = motion.frames;
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(n, key_count); !ok) return std::unexpected(ok.error());
  if (auto ok = check_pinned(n, pinned, key_count); !ok) return std::unexpected(ok.error());
  auto path = detail::e_optimal_path(motion, key_count, pinned, 0);
  if (!path) {
    // Only when no key set of that size holds the pins and the ends (check_pinned rules out
    // fewer keys than pins; more are always placeable, so this does not happen).
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("no key set of {} keys holds the {} pinned frames", key_count, pinned.size()));
  }
  KeySelection sel;
  sel.method = "optimal";
  sel.keys = std::move(path->keys);
  sel.params = {{"keys", static_cast<double>(key_count)}, {"E", path->total / static_cast<double>(n)}};
  if (!pinned.empty()) sel.params.push_back({"pinned", static_cast<double>(pinned.size())});
  return sel;
}

}  // namespace keypose
