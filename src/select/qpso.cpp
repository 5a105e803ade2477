// Quantum-behaved particle swarm optimisation over key sets after Yang, Sun & Ye (2014). Their
// text could not be found; QPSO is Sun, Feng & Xu's (2004) in its usual mean-best form, and the
// fitness (the reconstruction error of a key set of fixed size) follows the same group's genetic
// algorithm (Symmetry 2014). docs/algorithms.md ("qpso") says what is ours.

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "keypose/select_cited.h"
#include "select/common/segment_cost.h"
#include "select/common/unit_random.h"

namespace keypose {

namespace {

using detail::unit_random;

// A particle's position -> its key set: every coordinate rounded to a frame in [1, n - 2], the
// frames sorted, a frame taken twice moved to the nearest free frame (the earlier one on a tie),
// then the first and last row added. Always exactly z.size() + 2 distinct keys.
void decode(const std::vector<double>& z, std::size_t n, std::vector<char>& taken,
            std::vector<std::size_t>& keys) {
  keys.clear();
  keys.push_back(0);
  for (double v : z)
    keys.push_back(static_cast<std::size_t>(std::llround(std::clamp(v, 1.0, static_cast<double>(n - 2)))));
  std::sort(keys.begin() + 1, keys.end());
  std::fill(taken.begin(), taken.end(), 0);
  taken[0] = 1;
  taken[n - 1] = 1;
  for (std::size_t i = 1; i < keys.size(); ++i) {
    std::size_t f = keys[i];
    if (taken[f] != 0) {
      for (std::size_t d = 1;; ++d) {
        if (f >= d && taken[f - d] == 0) {
          f -= d;
          break;
        }
        if (f + d < n && taken[f + d] == 0) {
          f += d;
          break;
        }
      }
    }
    taken[f] = 1;
    keys[i] = f;
  }
  keys.push_back(n - 1);
  std::sort(keys.begin(), keys.end());
}

}  // namespace

Result<KeySelection> select_qpso(const Motion& motion, std::size_t key_count, const QpsoOptions& o) {
  const std::size_t n = motion.frames;
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(n, key_count); !ok) return std::unexpected(ok.error());
  if (o.swarm_size == 0 || !(o.beta_start > 0.0) || !(o.beta_end > 0.0)) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("qpso options out of range: swarm_size {} (>= 1), beta_start {} (> 0), beta_end {} (> 0)",
                    o.swarm_size, o.beta_start, o.beta_end));
  }
  const detail::LinearSegmentCost cost(motion.values.data(), n, motion.channels());
  const std::size_t dims = key_count - 2;
  std::vector<char> taken(n, 0);
  std::vector<std::size_t> keys;
  auto fitness = [&](const std::vector<double>& z) {  // the paper's E of the decoded key set
    decode(z, n, taken, keys);
    double e = 0.0;
    for (std::size_t m = 0; m + 1 < keys.size(); ++m) e += cost(keys[m], keys[m + 1]);
    return e / static_cast<double>(n);
  };

  std::mt19937_64 rng(o.seed);
  const double lo = 1.0;
  const double hi = static_cast<double>(n - 2);
  const std::size_t m = o.swarm_size;
  std::vector<std::vector<double>> x(m, std::vector<double>(dims));
  for (auto& p : x)
    for (double& v : p) v = lo + (hi - lo) * unit_random(rng);
  std::vector<std::vector<double>> best = x;  // P_i: each particle's best position
  std::vector<double> best_e(m);
  for (std::size_t i = 0; i < m; ++i) best_e[i] = fitness(x[i]);
  std::size_t g = static_cast<std::size_t>(std::min_element(best_e.begin(), best_e.end()) - best_e.begin());
  const double e_start = best_e[g];

  std::vector<double> mean_best(dims);
  for (std::size_t it = 0; it < o.iterations && dims > 0; ++it) {
    const double beta = o.iterations > 1
                            ? o.beta_start + (o.beta_end - o.beta_start) * static_cast<double>(it) /
                                                 static_cast<double>(o.iterations - 1)
                            : o.beta_start;
    std::fill(mean_best.begin(), mean_best.end(), 0.0);
    for (const auto& p : best)
      for (std::size_t d = 0; d < dims; ++d) mean_best[d] += p[d];
    for (double& v : mean_best) v /= static_cast<double>(m);
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t d = 0; d < dims; ++d) {
        const double phi = unit_random(rng);
        const double attractor = phi * best[i][d] + (1.0 - phi) * best[g][d];
        const double u = 1.0 - unit_random(rng);  // (0, 1]: ln(1/u) stays finite
        const double jump = beta * std::abs(mean_best[d] - x[i][d]) * std::log(1.0 / u);
        x[i][d] = std::clamp((rng() & 1U) != 0 ? attractor + jump : attractor - jump, lo, hi);
      }
      const double e = fitness(x[i]);
      if (e < best_e[i]) {
        best_e[i] = e;
        best[i] = x[i];
        if (e < best_e[g]) g = i;
      }
    }
  }
  KeySelection sel;
  sel.method = "qpso";
  decode(best[g], n, taken, sel.keys);
  sel.params = {{"keys", static_cast<double>(sel.keys.size())},
                {"seed", static_cast<double>(o.seed)},
                {"swarm_size", static_cast<double>(m)},
                {"iterations", static_cast<double>(o.iterations)},
                {"E_start", e_start},
                {"E", best_e[g]}};
  return sel;
}

}  // namespace keypose
