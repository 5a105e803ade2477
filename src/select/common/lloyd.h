#pragma once
// Internal to src/select: k-means++ seeding and Lloyd's k-means iterations, shared by kmeans.cpp
// (Lloyd from the k-means++ centres) and afsa.cpp (k-means++ fish, Lloyd from the swarm's best
// centres), so that both seed and refine clusters by one rule, empty clusters included.

#include <cstddef>
#include <random>
#include <vector>

namespace keypose::detail {

/// k-means++ (Arthur & Vassilvitskii 2007) on the points x (rows x dims, row-major): k centres
/// (k x dims), the first a uniform row, each next one a row drawn with probability proportional to
/// its squared distance to the nearest centre so far (a uniform row when every row equals a centre
/// already). Draws from rng with unit_random, so a seed gives the same centres on every standard
/// library. Needs rows >= 1 and k >= 1.
std::vector<double> kmeans_plus_plus(const double* x, std::size_t rows, std::size_t dims, std::size_t k,
                                     std::mt19937_64& rng);

/// The clusters Lloyd's iterations end with.
struct LloydClusters {
  std::vector<std::size_t> label;  ///< rows: the cluster of each point, in [0, k)
  /// The passes that moved a point or filled an empty cluster (the last pass, which changes
  /// nothing, is not counted); max_iterations when it did not settle.
  std::size_t iterations = 0;
};

/// Lloyd iterations on the points x (rows x dims, row-major) from the k centres `centres`
/// (k x dims, replaced by the final centres: each the mean of its cluster's points) until no
/// point changes cluster, at most max_iterations. Each iteration assigns every point to its
/// nearest centre (squared Euclidean distance, the lowest index on a tie), then gives each empty
/// cluster the point farthest from its centre among the clusters of two or more points, so that
/// every cluster keeps a point (and a first frame), then moves the centres. Needs rows >= k >= 1
/// and max_iterations >= 1 (else labels stay k, outside the clusters). Deterministic.
LloydClusters lloyd(const double* x, std::size_t rows, std::size_t dims, std::size_t k,
                    std::size_t max_iterations, std::vector<double>& centres);

}  // namespace keypose::detail
