// Artificial fish swarm + k-means after Sun, Zhang & Liu (2011). Their paper (a video method on
// colour features) could not be read past its abstract: an improved fish swarm builds an initial
// clustering, k-means refines it, and the frame at each cluster centre is a key. keypose uses the
// standard fish swarm of Li Xiaolei (prey, swarm, follow; visual range, step, crowd factor) on
// the paper's pose features; docs/algorithms.md ("afsa") lists what is ours.

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "keypose/select_cited.h"
#include "select/common/distance.h"
#include "select/common/lloyd.h"
#include "select/common/pca.h"
#include "select/common/unit_random.h"

namespace keypose {

namespace {

using detail::squared_distance;
using detail::unit_random;

// The k-means objective J of k centres (k x dims) on rows x dims points: the sum of squared
// distances of the points to their nearest centre.
// The swarm evaluates it thousands of times, so a centre's distance stops being summed as soon
// as it exceeds the nearest so far (the result is the same).
double kmeans_objective(const std::vector<double>& x, std::size_t rows, std::size_t dims,
                        const double* centres, std::size_t k) {
  double j = 0.0;
  for (std::size_t r = 0; r < rows; ++r) {
    const double* p = &x[r * dims];
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < k; ++c) {
      const double* q = centres + c * dims;
      double s = 0.0;
      for (std::size_t d = 0; d < dims && s < best; ++d) {
        const double v = p[d] - q[d];
        s += v * v;
      }
      best = std::min(best, s);
    }
    j += best;
  }
  return j;
}

// The fish swarm on points x (rows x dims) for k centres. A fish is k centres end to end (D = k
// dims) and its food is Y = -J; the bulletin board keeps the best fish seen.
class FishSwarm {
 public:
  FishSwarm(const std::vector<double>& x, std::size_t rows, std::size_t dims, std::size_t k,
            const AfsaOptions& o, double visual, std::mt19937_64& rng)
      : x_(x),
        rows_(rows),
        dims_(dims),
        k_(k),
        o_(o),
        visual_(visual),
        step_(o.step_ratio * visual),
        rng_(rng),
        // A prey try draws every coordinate from U(-1, 1) and scales the vector by sqrt(3 / D),
        // so that its expected length is 1 and visual stays a distance in fish space.
        try_scale_(std::sqrt(3.0 / static_cast<double>(k * dims))) {}

  double food(const std::vector<double>& fish) const {
    return -kmeans_objective(x_, rows_, dims_, fish.data(), k_);
  }

  void run(std::vector<std::vector<double>>& fish, std::vector<double>& y) {
    board_ = fish[0];
    board_y_ = y[0];
    for (std::size_t i = 1; i < fish.size(); ++i) note(fish[i], y[i]);
    const std::size_t m = fish.size();
    for (std::size_t it = 0; it < o_.iterations; ++it) {
      for (std::size_t i = 0; i < m; ++i) {
        // Neighbours within the visual range, from the fish as they stand now.
        std::vector<std::size_t> near;
        for (std::size_t j = 0; j < m; ++j) {
          if (j != i && std::sqrt(squared_distance(fish[j].data(), fish[i].data(), fish[i].size())) < visual_)
            near.push_back(j);
        }
        const bool roomy = static_cast<double>(near.size()) / static_cast<double>(m) < o_.crowd_factor;
        // Swarm: towards the centre of the neighbours when it has more food and is not crowded.
        std::vector<double> swarm_to;
        double swarm_y = -std::numeric_limits<double>::infinity();
        if (!near.empty() && roomy) {
          std::vector<double> centre(fish[i].size(), 0.0);
          for (std::size_t j : near)
            for (std::size_t d = 0; d < centre.size(); ++d) centre[d] += fish[j][d];
          for (double& v : centre) v /= static_cast<double>(near.size());
          const double centre_y = food(centre);
          note(centre, centre_y);
          if (centre_y > y[i]) {
            swarm_to = toward(fish[i], centre);
            swarm_y = food(swarm_to);
          }
        }
        if (swarm_to.empty()) prey(fish[i], y[i], swarm_to, swarm_y);
        // Follow: towards the best neighbour under the same tests.
        std::vector<double> follow_to;
        double follow_y = -std::numeric_limits<double>::infinity();
        if (!near.empty() && roomy) {
          std::size_t best = near[0];
          for (std::size_t j : near)
            if (y[j] > y[best]) best = j;
          if (y[best] > y[i]) {
            follow_to = toward(fish[i], fish[best]);
            follow_y = food(follow_to);
          }
        }
        if (follow_to.empty()) prey(fish[i], y[i], follow_to, follow_y);
        // The fish takes the better of the two moves.
        if (follow_y > swarm_y) {
          fish[i] = std::move(follow_to);
          y[i] = follow_y;
        } else {
          fish[i] = std::move(swarm_to);
          y[i] = swarm_y;
        }
        note(fish[i], y[i]);
      }
    }
  }

  const std::vector<double>& board() const noexcept { return board_; }
  double board_food() const noexcept { return board_y_; }

 private:
  void note(const std::vector<double>& fish, double y) {
    if (y > board_y_) {
      board_ = fish;
      board_y_ = y;
    }
  }

  // A step of random length in [0, step) from `from` towards `to`.
  std::vector<double> toward(const std::vector<double>& from, const std::vector<double>& to) {
    const double dist = std::sqrt(squared_distance(from.data(), to.data(), from.size()));
    std::vector<double> out = from;
    if (dist == 0.0) return out;
    const double len = step_ * unit_random(rng_) / dist;
    for (std::size_t d = 0; d < out.size(); ++d) out[d] += len * (to[d] - from[d]);
    return out;
  }

  // Prey: up to try_number random places within the visual range; a step towards the first with
  // more food, or a random step when none has.
  void prey(const std::vector<double>& from, double from_y, std::vector<double>& out, double& out_y) {
    std::vector<double> probe(from.size());
    for (std::size_t t = 0; t < o_.try_number; ++t) {
      for (std::size_t d = 0; d < probe.size(); ++d)
        probe[d] = from[d] + visual_ * try_scale_ * (2.0 * unit_random(rng_) - 1.0);
      const double probe_y = food(probe);
      note(probe, probe_y);
      if (probe_y > from_y) {
        out = toward(from, probe);
        out_y = food(out);
        return;
      }
    }
    out = from;
    for (double& v : out) v += step_ * try_scale_ * (2.0 * unit_random(rng_) - 1.0);
    out_y = food(out);
  }

  const std::vector<double>& x_;
  std::size_t rows_;
  std::size_t dims_;
  std::size_t k_;
  const AfsaOptions& o_;
  double visual_;
  double step_;
  std::mt19937_64& rng_;
  double try_scale_;
  std::vector<double> board_;
  double board_y_ = -std::numeric_limits<double>::infinity();
};

}  // namespace

Result<KeySelection> select_afsa(const FeatureMatrix& features, std::size_t key_count, const AfsaOptions& o) {
  const std::size_t n = features.rows;
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(n, key_count); !ok) return std::unexpected(ok.error());
  if (o.swarm_size == 0 || !(o.crowd_factor > 0.0 && o.crowd_factor <= 1.0) || !(o.visual_scale > 0.0) ||
      !(o.step_ratio > 0.0) || !(o.variance_kept > 0.0 && o.variance_kept <= 1.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("afsa options out of range: swarm_size {} (>= 1), crowd_factor {} (0, 1], "
                            "visual_scale {} (> 0), step_ratio {} (> 0), variance_kept {} (0, 1]",
                            o.swarm_size, o.crowd_factor, o.visual_scale, o.step_ratio, o.variance_kept));
  }
  const std::size_t dims = features.dims;
  const std::size_t k = key_count - 2;  // the first and last row are keys of their own
  KeySelection sel;
  sel.method = "afsa";
  std::vector<char> is_key(n, 0);
  is_key[0] = 1;
  is_key[n - 1] = 1;
  std::size_t pca_dims = 0;
  double j_start = 0.0;
  double j_swarm = 0.0;
  double j_final = 0.0;
  std::size_t lloyd_iterations = 0;
  std::size_t inversions = 0;
  if (k > 0) {
    // The swarm works on the leading principal scores: distances between frames change by at
    // most the dropped variance, and J costs a fraction of the full feature space's.
    const detail::PrincipalComponents pc =
        detail::principal_components(features.values.data(), n, dims, o.variance_kept, 0);
    pca_dims = std::max<std::size_t>(pc.components, 1);
    std::vector<double> scores = pc.components > 0 ? pc.scores : std::vector<double>(n, 0.0);
    double spread = 0.0;  // RMS distance of the frames from their mean (the scores' mean is 0)
    for (double v : scores) spread += v * v;
    spread = std::sqrt(spread / static_cast<double>(n));
    const double visual = std::max(o.visual_scale * spread * std::sqrt(static_cast<double>(k)), 1e-12);

    std::mt19937_64 rng(o.seed);
    std::vector<std::vector<double>> fish(o.swarm_size);
    std::vector<double> y(o.swarm_size);
    FishSwarm swarm(scores, n, pca_dims, k, o, visual, rng);
    for (std::size_t i = 0; i < o.swarm_size; ++i) {
      fish[i] = detail::kmeans_plus_plus(scores.data(), n, pca_dims, k, rng);
      y[i] = swarm.food(fish[i]);
    }
    j_start = -*std::max_element(y.begin(), y.end());
    swarm.run(fish, y);
    j_swarm = -swarm.board_food();

    // Lloyd in the full feature space, from the best fish's centres mapped back from the scores.
    std::vector<double> centres(k * dims);
    for (std::size_t c = 0; c < k; ++c) {
      for (std::size_t d = 0; d < dims; ++d) {
        double v = pc.mean[d];
        for (std::size_t a = 0; a < pc.components; ++a)
          v += swarm.board()[c * pca_dims + a] * pc.axes[a * dims + d];
        centres[c * dims + d] = v;
      }
    }
    const detail::LloydClusters clusters =
        detail::lloyd(features.values.data(), n, dims, k, o.kmeans_iterations, centres);
    const std::vector<std::size_t>& label = clusters.label;
    lloyd_iterations = clusters.iterations;
    j_final = kmeans_objective(features.values, n, dims, centres.data(), k);

    // Each cluster's key: its frame nearest the centre, or the next nearest free one (the ends
    // are taken already). Clusters in the order they were drawn; that order is what the
    // "time series consistency" count compares with time.
    std::vector<std::size_t> drawn;
    for (std::size_t c = 0; c < k; ++c) {
      std::size_t best = n;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t r = 0; r < n; ++r) {
        if (label[r] != c || is_key[r] != 0) continue;
        const double d = squared_distance(&features.values[r * dims], &centres[c * dims], dims);
        if (d < best_d) {
          best_d = d;
          best = r;
        }
      }
      if (best == n) {  // every frame of the cluster is a key already: the nearest free frame anywhere
        for (std::size_t r = 0; r < n; ++r) {
          if (is_key[r] != 0) continue;
          const double d = squared_distance(&features.values[r * dims], &centres[c * dims], dims);
          if (d < best_d) {
            best_d = d;
            best = r;
          }
        }
      }
      is_key[best] = 1;
      drawn.push_back(best);
    }
    for (std::size_t a = 0; a < drawn.size(); ++a)
      for (std::size_t b = a + 1; b < drawn.size(); ++b) inversions += drawn[a] > drawn[b] ? 1 : 0;
  }
  for (std::size_t r = 0; r < n; ++r) {
    if (is_key[r] != 0) sel.keys.push_back(r);
  }
  sel.params = {{"keys", static_cast<double>(sel.keys.size())},
                {"clusters", static_cast<double>(k)},
                {"seed", static_cast<double>(o.seed)},
                {"swarm_size", static_cast<double>(o.swarm_size)},
                {"iterations", static_cast<double>(o.iterations)},
                {"pca_dims", static_cast<double>(pca_dims)},
                {"J_start", j_start},
                {"J_swarm", j_swarm},
                {"J", j_final},
                {"kmeans_iterations", static_cast<double>(lloyd_iterations)},
                {"order_inversions", static_cast<double>(inversions)},
                {"order_pairs", static_cast<double>(k * (k == 0 ? 0 : k - 1)) / 2.0}};
  return sel;
}

}  // namespace keypose
