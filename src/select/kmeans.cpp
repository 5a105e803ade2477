// Clustering after Liu et al. (2003), "3D motion retrieval with motion index tree": the frames
// are clustered in pose (feature) space and each cluster is represented by its first frame.
// keypose uses k-means with k-means++ seeding (Arthur & Vassilvitskii 2007) and a seeded
// generator, so a seed always gives the same keys.

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "keypose/select_extra.h"
#include "select/common/distance.h"
#include "select/common/lloyd.h"

namespace keypose {

namespace {

using detail::lloyd;
using detail::LloydClusters;
using detail::squared_distance;

}  // namespace

Result<KeySelection> select_kmeans(const FeatureMatrix& features, const KmeansOptions& options) {
  const std::size_t n = features.rows;
  const std::size_t dims = features.dims;
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(n, options.key_count); !ok) return std::unexpected(ok.error());
  const std::size_t k = options.key_count - 1;
  const double* x = features.values.data();
  std::mt19937_64 rng(options.seed);

  // k-means++ seeding (lloyd.h).
  std::vector<double> centres = detail::kmeans_plus_plus(x, n, dims, k, rng);

  // Lloyd iterations (lloyd.h): every cluster keeps a frame, so every cluster has a first frame.
  const LloydClusters clusters = lloyd(x, n, dims, k, options.max_iterations, centres);
  const std::vector<std::size_t>& label = clusters.label;
  const std::size_t iterations = clusters.iterations;
  std::vector<double> dist(n, 0.0);
  for (std::size_t r = 0; r < n; ++r)
    dist[r] = squared_distance(x + r * dims, &centres[label[r] * dims], dims);

  // The key of a cluster is its first frame in time (Liu et al.); the last frame closes the motion.
  std::vector<char> is_key(n, 0);
  std::vector<char> seen(k, 0);
  for (std::size_t r = 0; r < n; ++r) {
    if (seen[label[r]] == 0) {
      seen[label[r]] = 1;
      is_key[r] = 1;
    }
  }
  is_key[n - 1] = 1;
  std::size_t count = 0;
  for (char c : is_key) count += c != 0 ? 1 : 0;
  while (count < options.key_count) {
    std::size_t far = n;
    for (std::size_t r = 0; r < n; ++r) {
      if (is_key[r] == 0 && (far == n || dist[r] > dist[far])) far = r;
    }
    is_key[far] = 1;
    ++count;
  }
  KeySelection sel;
  sel.method = "kmeans";
  for (std::size_t r = 0; r < n; ++r) {
    if (is_key[r] != 0) sel.keys.push_back(r);
  }
  sel.params = {{"keys", static_cast<double>(sel.keys.size())},
                {"clusters", static_cast<double>(k)},
                {"seed", static_cast<double>(options.seed)},
                {"iterations", static_cast<double>(iterations)}};
  return sel;
}

}  // namespace keypose
