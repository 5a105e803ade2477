// Multiscale motion saliency after Halit & Capin (2011), with the curve saliency of Bulut & Capin
// (2007) as its precursor: PCA picks the motion curves, a centre-surround operator over Gaussian
// scales (Lee et al.'s mesh saliency, carried to curves in time) marks the salient frames, and a
// frame reduction keeps one frame per group of nearby salient frames. The papers' method sections
// could not be read; the steps here are keypose's reading (docs/algorithms.md, "saliency").

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "keypose/select_cited.h"
#include "select/common/pca.h"

namespace keypose {

namespace {

// Gaussian-weighted mean of c over |s - t| <= radius (= ceil(2 sigma), at least 1), the weights
// renormalised where the window leaves the clip, so the ends are not pulled towards 0.
std::vector<double> gaussian_mean(const std::vector<double>& c, double sigma, double reach) {
  const std::size_t n = c.size();
  const auto radius = static_cast<std::ptrdiff_t>(std::max(1.0, std::ceil(reach * sigma)));
  std::vector<double> w(static_cast<std::size_t>(radius) + 1);
  for (std::ptrdiff_t k = 0; k <= radius; ++k) {
    const double x = static_cast<double>(k) / sigma;
    w[static_cast<std::size_t>(k)] = std::exp(-0.5 * x * x);
  }
  std::vector<double> out(n, 0.0);
  const auto sn = static_cast<std::ptrdiff_t>(n);
  for (std::ptrdiff_t t = 0; t < sn; ++t) {
    double sum = 0.0;
    double norm = 0.0;
    for (std::ptrdiff_t s = std::max<std::ptrdiff_t>(0, t - radius); s <= std::min(sn - 1, t + radius); ++s) {
      const double weight = w[static_cast<std::size_t>(std::abs(s - t))];
      sum += weight * c[static_cast<std::size_t>(s)];
      norm += weight;
    }
    out[static_cast<std::size_t>(t)] = sum / norm;
  }
  return out;
}

// Itti's normalisation as Lee et al. use it: the map rescaled to [0, 1], then multiplied by
// (1 - mean of its local maxima other than the global one)^2, so a map with one strong peak
// counts more than a map with many similar ones.
void normalise_map(std::vector<double>& map) {
  const auto [lo_it, hi_it] = std::minmax_element(map.begin(), map.end());
  const double lo = *lo_it;
  const double range = *hi_it - lo;
  if (!(range > 0.0)) {
    std::fill(map.begin(), map.end(), 0.0);
    return;
  }
  for (double& v : map) v = (v - lo) / range;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t t = 1; t + 1 < map.size(); ++t) {
    if (map[t] > map[t - 1] && map[t] >= map[t + 1] && map[t] < 1.0) {
      sum += map[t];
      ++count;
    }
  }
  const double mean_max = count > 0 ? sum / static_cast<double>(count) : 0.0;
  const double factor = (1.0 - mean_max) * (1.0 - mean_max);
  for (double& v : map) v *= factor;
}

// The saliency of every frame: sum over principal curves j (weight = its variance share) and
// scales m = 2..6 of the normalised max(G_{m eps}[c_j] - G_{2 m eps}[c_j], 0), c_j = |y_j''|.
std::vector<double> frame_saliency(const detail::PrincipalComponents& pc, double eps) {
  const std::size_t n = pc.rows;
  std::vector<double> total(n, 0.0);
  std::vector<double> y(n);
  for (std::size_t j = 0; j < pc.components; ++j) {
    for (std::size_t t = 0; t < n; ++t) y[t] = pc.scores[t * pc.components + j];
    // Second derivative of the curve smoothed at sigma_0 = eps (a Gaussian derivative).
    const std::vector<double> smooth = gaussian_mean(y, eps, 3.0);
    std::vector<double> c(n, 0.0);
    for (std::size_t t = 1; t + 1 < n; ++t) c[t] = std::abs(smooth[t + 1] - 2.0 * smooth[t] + smooth[t - 1]);
    if (n >= 3) {
      c[0] = c[1];
      c[n - 1] = c[n - 2];
    }
    const double weight = pc.variances[j] / pc.total_variance;
    for (int m = 2; m <= 6; ++m) {
      const double sigma = m * eps;
      const std::vector<double> fine = gaussian_mean(c, sigma, 2.0);
      const std::vector<double> coarse = gaussian_mean(c, 2.0 * sigma, 2.0);
      std::vector<double> map(n);
      // The centre's excess over its surround: Lee et al. take |fine - coarse|, whose negative
      // lobes ring around every salient frame at about 2.5 sigma and would each become a key.
      for (std::size_t t = 0; t < n; ++t) map[t] = std::max(fine[t] - coarse[t], 0.0);
      normalise_map(map);
      for (std::size_t t = 0; t < n; ++t) total[t] += weight * map[t];
    }
  }
  return total;
}

// Euler channels jump by 360 degrees when they wrap; such a jump would be the most salient event
// of the curve. Every column is made continuous (each step folded into [-180, 180)).
std::vector<double> unwrapped(const FeatureMatrix& f) {
  std::vector<double> v = f.values;
  for (std::size_t d = 0; d < f.dims; ++d) {
    double shift = 0.0;
    for (std::size_t r = 1; r < f.rows; ++r) {
      const double step = f.values[r * f.dims + d] - f.values[(r - 1) * f.dims + d];
      shift -= 360.0 * std::round(step / 360.0);
      v[r * f.dims + d] = f.values[r * f.dims + d] + shift;
    }
  }
  return v;
}

// Greedy insertion: while keys are missing, add the frame whose features the linear
// interpolation between its neighbouring keys misses most (squared distance, feature units).
std::size_t fill_by_insertion(const std::vector<double>& x, std::size_t n, std::size_t dims,
                              std::vector<char>& is_key, std::size_t wanted) {
  std::vector<double> residual(n, 0.0);
  auto update = [&](std::size_t p, std::size_t q) {
    for (std::size_t t = p + 1; t < q; ++t) {
      const double w = static_cast<double>(t - p) / static_cast<double>(q - p);
      double s = 0.0;
      for (std::size_t d = 0; d < dims; ++d) {
        const double v = x[t * dims + d] - ((1.0 - w) * x[p * dims + d] + w * x[q * dims + d]);
        s += v * v;
      }
      residual[t] = s;
    }
  };
  std::size_t have = 0;
  std::size_t prev = 0;
  for (std::size_t t = 0; t < n; ++t) {
    if (is_key[t] == 0) continue;
    ++have;
    if (t > 0) update(prev, t);
    prev = t;
  }
  std::size_t filled = 0;
  while (have < wanted) {
    std::size_t pick = n;
    for (std::size_t t = 0; t < n; ++t) {
      if (is_key[t] == 0 && (pick == n || residual[t] > residual[pick])) pick = t;
    }
    is_key[pick] = 1;
    residual[pick] = 0.0;
    std::size_t p = pick;
    while (is_key[p - 1] == 0) --p;
    std::size_t q = pick;
    while (is_key[q + 1] == 0) ++q;
    update(p - 1, pick);
    update(pick, q + 1);
    ++have;
    ++filled;
  }
  return filled;
}

}  // namespace

Result<KeySelection> select_saliency(const FeatureMatrix& features, std::optional<std::size_t> key_count,
                                     const SaliencyOptions& options) {
  const std::size_t n = features.rows;
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (auto ok = key_count ? check_key_budget(n, *key_count) : check_frame_count(n); !ok) {
    return std::unexpected(ok.error());
  }
  if (!(options.threshold >= 0.0) || !(options.fps > 0.0) ||
      !(options.variance_kept > 0.0 && options.variance_kept <= 1.0) || options.max_curves == 0 ||
      !(options.gap_scales > 0.0)) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("saliency options out of range: threshold {} (>= 0), fps {} (> 0), variance_kept {} "
                    "(0, 1], max_curves {} (>= 1), gap_scales {} (> 0)",
                    options.threshold, options.fps, options.variance_kept, options.max_curves,
                    options.gap_scales));
  }
  const double eps = options.fps / 120.0;
  const double gap = options.gap_scales * eps;
  const std::vector<double> x = unwrapped(features);
  const detail::PrincipalComponents pc =
      detail::principal_components(x.data(), n, features.dims, options.variance_kept, options.max_curves);
  const std::vector<double> s = frame_saliency(pc, eps);
  const double mean_s = std::accumulate(s.begin(), s.end(), 0.0) / static_cast<double>(n);

  // Interior local maxima (a plateau counts once, at its first frame).
  std::vector<std::size_t> maxima;
  for (std::size_t t = 1; t + 1 < n; ++t) {
    if (s[t] > s[t - 1] && s[t] >= s[t + 1] && s[t] > 0.0) maxima.push_back(t);
  }
  auto above = [&](std::size_t t) { return s[t] >= options.threshold * mean_s; };
  std::size_t candidates = 0;
  for (std::size_t t : maxima) candidates += above(t) ? 1 : 0;

  std::vector<char> is_key(n, 0);
  is_key[0] = 1;
  is_key[n - 1] = 1;
  std::size_t below_threshold = 0;
  std::size_t filled = 0;
  if (!key_count) {
    // Frame reduction: time-ordered candidates closer than the gap form a group; the group's
    // most salient frame is its key.
    std::size_t group_best = n;
    std::size_t last = 0;
    for (std::size_t t : maxima) {
      if (!above(t)) continue;
      if (group_best != n && static_cast<double>(t - last) >= gap) {
        is_key[group_best] = 1;
        group_best = n;
      }
      if (group_best == n || s[t] > s[group_best]) group_best = t;
      last = t;
    }
    if (group_best != n) is_key[group_best] = 1;
  } else {
    std::vector<std::size_t> ranked = maxima;
    std::stable_sort(ranked.begin(), ranked.end(), [&](std::size_t a, std::size_t b) { return s[a] > s[b]; });
    std::vector<std::size_t> taken = {0, n - 1};
    auto clear_of_taken = [&](std::size_t t) {
      return std::all_of(taken.begin(), taken.end(),
                         [&](std::size_t k) { return static_cast<double>(t > k ? t - k : k - t) >= gap; });
    };
    std::size_t have = 2;  // the first and last row
    for (int pass = 0; pass < 2 && have < *key_count; ++pass) {
      for (std::size_t t : ranked) {
        if (have >= *key_count) break;
        if (is_key[t] != 0 || above(t) != (pass == 0) || !clear_of_taken(t)) continue;
        is_key[t] = 1;
        taken.push_back(t);
        ++have;
        if (pass == 1) ++below_threshold;
      }
    }
    if (have < *key_count) filled = fill_by_insertion(x, n, features.dims, is_key, *key_count);
  }
  KeySelection sel;
  sel.method = "saliency";
  for (std::size_t t = 0; t < n; ++t) {
    if (is_key[t] != 0) sel.keys.push_back(t);
  }
  sel.params = {{"keys", static_cast<double>(sel.keys.size())},
                {"threshold", options.threshold},
                {"curves", static_cast<double>(pc.components)},
                {"epsilon_frames", eps},
                {"candidates", static_cast<double>(candidates)},
                {"below_threshold", static_cast<double>(below_threshold)},
                {"filled", static_cast<double>(filled)}};
  return sel;
}

}  // namespace keypose
