// k-means++ seeding and Lloyd's k-means iterations (src/select/common/lloyd.h), for the kmeans and afsa
// selectors.

#include "lloyd.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "distance.h"
#include "unit_random.h"

namespace keypose::detail {

std::vector<double> kmeans_plus_plus(const double* x, std::size_t rows, std::size_t dims, std::size_t k,
                                     std::mt19937_64& rng) {
  std::vector<double> centres(k * dims);
  std::vector<double> nearest(rows, std::numeric_limits<double>::infinity());
  auto set_centre = [&](std::size_t c, std::size_t row) {
    std::copy(x + row * dims, x + (row + 1) * dims, centres.begin() + static_cast<std::ptrdiff_t>(c * dims));
    for (std::size_t r = 0; r < rows; ++r)
      nearest[r] = std::min(nearest[r], squared_distance(x + r * dims, &centres[c * dims], dims));
  };
  set_centre(0, static_cast<std::size_t>(rng() % rows));
  for (std::size_t c = 1; c < k; ++c) {
    double total = 0.0;
    for (double d : nearest) total += d;
    std::size_t pick = rows - 1;
    if (total > 0.0) {
      double target = unit_random(rng) * total;
      for (std::size_t r = 0; r < rows; ++r) {
        target -= nearest[r];
        if (target < 0.0) {
          pick = r;
          break;
        }
      }
    } else {
      pick = static_cast<std::size_t>(rng() % rows);  // every row equals a centre already
    }
    set_centre(c, pick);
  }
  return centres;
}

LloydClusters lloyd(const double* x, std::size_t rows, std::size_t dims, std::size_t k,
                    std::size_t max_iterations, std::vector<double>& centres) {
  std::vector<std::size_t> label(rows, k);
  std::vector<double> dist(rows, 0.0);
  std::size_t iterations = 0;
  for (; iterations < max_iterations; ++iterations) {
    bool changed = false;
    for (std::size_t r = 0; r < rows; ++r) {
      std::size_t best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t c = 0; c < k; ++c) {
        const double d = squared_distance(x + r * dims, &centres[c * dims], dims);
        if (d < best_d) {
          best_d = d;
          best = c;
        }
      }
      if (label[r] != best) changed = true;
      label[r] = best;
      dist[r] = best_d;
    }
    // An empty cluster takes the point farthest from its own centre, from a cluster that keeps
    // at least one point.
    std::vector<std::size_t> size(k, 0);
    for (std::size_t r = 0; r < rows; ++r) ++size[label[r]];
    for (std::size_t c = 0; c < k; ++c) {
      if (size[c] != 0) continue;
      std::size_t far = 0;
      for (std::size_t r = 1; r < rows; ++r) {
        if (size[label[r]] > 1 && (size[label[far]] <= 1 || dist[r] > dist[far])) far = r;
      }
      --size[label[far]];
      label[far] = c;
      dist[far] = 0.0;
      size[c] = 1;
      changed = true;
    }
    std::fill(centres.begin(), centres.end(), 0.0);
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t d = 0; d < dims; ++d) centres[label[r] * dims + d] += x[r * dims + d];
    }
    for (std::size_t c = 0; c < k; ++c) {
      for (std::size_t d = 0; d < dims; ++d) centres[c * dims + d] /= static_cast<double>(size[c]);
    }
    if (!changed) break;
  }
  return {std::move(label), iterations};
}

}  // namespace keypose::detail
