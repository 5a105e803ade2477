#pragma once
// The key frame methods that Li et al. cite and argue against, rebuilt so that their claims can
// be measured: multiscale motion saliency (Halit & Capin 2011, after Bulut & Capin 2007), an
// artificial fish swarm searching k-means centres (Sun, Zhang & Liu 2011) and quantum-behaved
// particle swarm optimisation over key sets (Yang, Sun & Ye 2014). None of the three papers could
// be read in full; docs/algorithms.md says, per method, what the papers state and what keypose
// chose. Every selector returns sorted, unique row indices holding the first and last row.

#include <cstddef>
#include <cstdint>
#include <optional>

#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/motion.h"
#include "keypose/select.h"

namespace keypose {

/// Multiscale motion saliency (src/select/saliency.cpp). No randomness.
struct SaliencyOptions {
  /// Candidates are the local maxima of the saliency S with S >= threshold * mean(S) (>= 0).
  double threshold = 1.0;
  /// Frame rate of the rows, frames per second: the base scale is epsilon = fps / 120 frames.
  double fps = 120.0;
  double variance_kept = 0.90;  ///< PCA: the fewest principal curves reaching this share, in (0, 1]
  std::size_t max_curves = 8;   ///< ... and at most this many (>= 1)
  /// Frame reduction: salient frames closer than gap_scales * epsilon frames are one group (> 0).
  double gap_scales = 4.0;
};

/// Keys at the salient frames of the motion curves. The feature channels are unwrapped in time,
/// PCA picks the principal curves (scores), each curve's |second derivative| (Gaussian, sigma =
/// epsilon) is filtered centre-surround at the scales m * epsilon, m = 2..6, and the normalised
/// maps are summed, weighted by the curves' variance shares. Without key_count: the local maxima
/// above the threshold, one per group of frames closer than the gap, plus the first and last
/// row. With key_count: the maxima by decreasing saliency, skipping any within the gap of one
/// taken, first above the threshold, then below it, then frames inserted where linear
/// interpolation of the features errs most, until exactly key_count keys. params: keys,
/// threshold, curves, epsilon_frames, candidates (maxima above the threshold), below_threshold
/// and filled (keys taken by the two fallbacks). kInvalidArgument for fewer than 2 rows, a key
/// count outside [2, rows], or an option out of range.
Result<KeySelection> select_saliency(const FeatureMatrix& features, std::optional<std::size_t> key_count,
                                     const SaliencyOptions& options = {});

/// Artificial fish swarm + k-means (src/select/afsa.cpp). Seeded.
struct AfsaOptions {
  std::size_t swarm_size = 20;  ///< fish (>= 1)
  std::size_t iterations = 30;  ///< swarm iterations (each fish: swarm and follow)
  std::size_t try_number = 3;   ///< prey: random tries within the visual range before a random step
  double crowd_factor =
      0.618;  ///< delta in (0, 1]: a fish moves to a better place only if neighbours / swarm < delta
  /// Visual range as a multiple of s * sqrt(K), s the RMS distance of the frames from their mean
  /// (feature units), K the clusters: the neighbour radius and the length of a prey try (> 0).
  double visual_scale = 0.02;
  double step_ratio = 0.25;             ///< step = step_ratio * visual (> 0)
  double variance_kept = 0.99;          ///< the swarm works on the PCA scores keeping this share, in (0, 1]
  std::size_t kmeans_iterations = 100;  ///< Lloyd iterations at most after the swarm
  std::uint64_t seed = 1;               ///< seeds each fish's k-means++ start and the moves
};

/// K = key_count - 2 clusters of the frames' features: every fish is K centres; prey, swarm and
/// follow behaviours minimise the k-means objective J (sum of squared distances of the frames to
/// their nearest centre) on the leading PCA scores; Lloyd k-means refines the best fish seen, in
/// the full feature space. Each cluster's key is its frame nearest the centre (the next nearest
/// when that one is taken); with the first and last row, sorted in time: exactly key_count keys.
/// params: keys, clusters, seed, swarm_size, iterations, pca_dims, J_start (best k-means++
/// start) and J_swarm (best fish after the swarm), both on the PCA scores, J (after Lloyd, in the
/// full feature space; feature units squared, summed over frames),
/// kmeans_iterations, order_inversions (pairs of cluster keys out of time order before sorting,
/// in the order the clusters were drawn) and order_pairs (all pairs). Deterministic for a seed.
/// kInvalidArgument as for select_saliency.
Result<KeySelection> select_afsa(const FeatureMatrix& features, std::size_t key_count,
                                 const AfsaOptions& options = {});

/// Quantum-behaved particle swarm over key sets (src/select/qpso.cpp). Seeded.
struct QpsoOptions {
  std::size_t swarm_size = 40;   ///< particles (>= 1)
  std::size_t iterations = 200;  ///< QPSO iterations
  double beta_start = 1.0;       ///< contraction-expansion coefficient at the first iteration (> 0)
  double beta_end = 0.5;         ///< ... falling linearly to this at the last (> 0)
  std::uint64_t seed = 1;        ///< seeds the start positions and the moves
};

/// Every particle is a key set: key_count - 2 real frame positions in [1, rows - 2], rounded,
/// sorted, a duplicate moved to the nearest free frame, plus the first and last row. Fitness: the
/// paper's E of linear interpolation of every channel of motion (segment costs from prefix sums,
/// as select_optimal). QPSO update with the mean best position C and the coefficient beta:
/// x <- a +- beta |C - x| ln(1/u), a = phi P_i + (1 - phi) G. params: keys, seed, swarm_size,
/// iterations, E_start (best random start), E (the best found). Deterministic for a seed.
/// kInvalidArgument as for select_saliency.
Result<KeySelection> select_qpso(const Motion& motion, std::size_t key_count,
                                 const QpsoOptions& options = {});

}  // namespace keypose
