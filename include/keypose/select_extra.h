#pragma once
// Selectors beyond the paper (Li et al.): curve simplification, clustering, t-SNE, greedy
// error-driven removal and the optimal key set, each for an exact key budget. They all return
// row indices into the analysed frames, sorted, unique, holding the first and last row, like the
// paper's selector in keypose/select.h. docs/algorithms.md says what each computes.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "keypose/cmu_unit.h"
#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/motion.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"

namespace keypose {

/// Curve simplification after Lim & Thalmann (2001): Ramer-Douglas-Peucker on the curve of
/// feature vectors. The budget replaces RDP's tolerance: starting from the chord first-last, the
/// segment whose farthest frame (perpendicular distance to the chord, feature units) is largest
/// is split at that frame, until key_count keys. This equals RDP with the tolerance set just
/// below the distance of the last split. params: keys, tolerance (distance of the last split).
/// kInvalidArgument when key_count < 2, key_count > rows, or fewer than 2 rows.
Result<KeySelection> select_curve(const FeatureMatrix& features, std::size_t key_count);

/// The same split order on any rows x dims point sequence (row-major), e.g. a t-SNE trajectory.
/// Returns sorted row indices with 0 and rows-1. kInvalidArgument unless 2 <= key_count <= rows
/// (check_key_budget) and points.size() == rows * dims.
Result<std::vector<std::size_t>> rdp_split_order(std::span<const double> points, std::size_t rows,
                                                 std::size_t dims, std::size_t key_count,
                                                 double* last_split_distance = nullptr);

/// Clustering after Liu et al. (2003).
struct KmeansOptions {
  std::size_t key_count = 20;        ///< keys wanted (>= 2); k = key_count - 1 clusters
  std::uint64_t seed = 1;            ///< seeds the k-means++ initialisation
  std::size_t max_iterations = 100;  ///< Lloyd iterations at most (stops earlier when stable)
};

/// k-means (k-means++ seeding, Lloyd iterations, Euclidean distance on features) with
/// k = key_count - 1 clusters; the key of a cluster is its first frame in time; the last frame is
/// added so interpolation reaches the end. When the last frame is itself the first frame of a
/// cluster, one key is missing: the frame farthest from its cluster centre is added, so the
/// result has exactly key_count keys. params: keys, clusters, seed, iterations.
/// Deterministic for a given seed. kInvalidArgument as for select_curve.
Result<KeySelection> select_kmeans(const FeatureMatrix& features, const KmeansOptions& options);

/// Greedy error-driven removal: all rows start as keys; the key whose removal increases the
/// paper's E the least (linear interpolation of every channel of motion, no unwrapping) is
/// removed, repeatedly, until key_count keys remain. A heap holds the removal cost of every key;
/// a removal only changes the costs of its two neighbours. O(n log n * channels). Pinned rows
/// are never removed. kInvalidArgument when key_count < 2, key_count > frames, fewer than 2
/// frames, or pins that fail check_pinned(frames, pinned, key_count) (select.h).
Result<KeySelection> select_greedy(const Motion& motion, std::size_t key_count,
                                   std::span<const std::size_t> pinned = {});

/// The key_count keys that minimise the paper's E for linear interpolation of every channel of
/// motion (no unwrapping), by dynamic programming over segment costs, each segment cost in
/// O(channels) from prefix sums. Exact. O(n^2 * (channels + key_count)) time, O(n * key_count)
/// memory: 343 frames take milliseconds, 5 000 frames seconds. params: keys, E (the optimum).
/// With pinned rows: the optimum among the key sets that hold them (no segment spans a pinned
/// row). kInvalidArgument as for select_greedy.
Result<KeySelection> select_optimal(const Motion& motion, std::size_t key_count,
                                    std::span<const std::size_t> pinned = {});

/// How select_optimal_position works (the objective is fixed: see there).
struct OptimalPositionOptions {
  ReconstructOptions reconstruct;  ///< the interpolation between keys the objective uses
  double unit_cm = kCmuUnitCm;     ///< centimetres per skeleton unit, for params only (> 0)
  /// Worker threads for the segment costs and the start bound; 0: the machine's CPUs. The result
  /// does not depend on it, nor on a thread that cannot be started (the others do its share).
  std::size_t threads = 0;
  /// Longest segment between two keys, frames (b - a); 0: no bound. A bound makes long inputs
  /// affordable (O(n * max_segment^2 * joints) at worst) but the result is then the optimum among
  /// key sets with no longer segment, which is the true optimum only when the bound does not
  /// bind. kInvalidArgument when key_count keys cannot cover the frames with it.
  std::size_t max_segment = 0;
  /// Rows kept as keys (sorted, unique, check_pinned): the optimum among the key sets that hold
  /// them, as no segment may span a pinned row.
  std::vector<std::size_t> pinned;
};

/// The key_count keys that minimise the joint position error after forward kinematics: the sum
/// over every frame and joint (joint origins, as position_error counts them) of the distance
/// between the original and the reconstructed joint, reconstruction by options.reconstruct from
/// the two neighbouring keys, so the result minimises position_error's mean_cm for key_count
/// keys. Exact: dynamic programming over segment costs, each segment posed frame by frame, with
/// pruning that only drops segments that improve no path or only paths worse than a known
/// solution (docs/algorithms.md, "optimal"). Worst case O(n^3 * joints) time, O(n * key_count)
/// memory, plus O(n * 512) for the frame costs that drop segments unposed (linear interpolation).
/// params: keys, position_mean_cm (the optimum, cm), upper_bound_cm (the start bound),
/// posed_frames (frames posed for segment costs), bounded_segments (segments dropped without
/// posing any frame; linear interpolation only), longest_segment (frames), and max_segment when
/// set, pinned (the count) when given. kInvalidArgument as for select_greedy, unit_cm <= 0, pins
/// that fail check_pinned, or a max_segment the key count cannot meet (with the pins).
Result<KeySelection> select_optimal_position(const Motion& motion, std::size_t key_count,
                                             const OptimalPositionOptions& options = {});

/// The objective of select_optimal_position for a key set: sum over the non-key frames and every
/// joint of the distance between original and reconstructed joint positions, skeleton units.
/// kInvalidArgument when the motion fails check_motion or has no frames, or the keys fail
/// check_keys (sorted, unique, first 0 and last motion.frames - 1).
Result<double> position_objective(const Motion& motion, std::span<const std::size_t> keys,
                                  const ReconstructOptions& reconstruct = {});

}  // namespace keypose
