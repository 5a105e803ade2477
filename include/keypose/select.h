#pragma once
// Key frame selectors. Every selector takes the feature matrix (and, where it needs one, the
// motion) and returns a KeySelection of row indices into the analysed frames.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <string>
#include <utility>
#include <vector>

#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/motion.h"
#include "keypose/reconstruct.h"

namespace keypose {

/// Sorted, unique row indices (into FeatureMatrix rows), always holding the first and last row.
struct KeySelection {
  std::vector<std::size_t> keys;
  std::string method;                                   ///< "cosine", "uniform", ...
  std::vector<std::pair<std::string, double>> params;   ///< e.g. {"alpha", 0.95}
  bool last_key_added = false;  ///< true when the last row was added so interpolation reaches it
};

/// The argument check every selector starts with: kInvalidArgument "key frame selection needs at
/// least 2 frames, got N" when frames < 2 (a key set must hold a first and a different last frame).
Result<void> check_frame_count(std::size_t frames);

/// The argument check of every selector with a key budget: check_frame_count(frames), then
/// kInvalidArgument "key count must be between 2 and the N analysed frames, got K" unless
/// 2 <= key_count <= frames.
Result<void> check_key_budget(std::size_t frames, std::size_t key_count);

/// The paper's method (Sec. 2, Steps 1-5).
struct CosineOptions {
  double alpha = 0.95;  ///< similarity threshold, in (-1, 1); a frame with m < alpha is a new key
};

/// Paper Steps 1-5: row 0 is a key; the current key is compared with each following row and a
/// row whose similarity drops below alpha becomes the new key. The last row is appended when it
/// is not a key already. kInvalidArgument for alpha outside (-1, 1) or fewer than 2 rows.
Result<KeySelection> select_cosine(const FeatureMatrix& features, const CosineOptions& options = {});

/// The cosine method with a key budget instead of alpha: alpha is searched by bisection on
/// (-1, 1) for a selection of exactly key_count keys. The key count of Steps 1-5 grows with alpha
/// only approximately (not strictly monotone), so when no alpha gives exactly key_count keys the
/// selection with the nearest count among all alphas tried is returned (ties: the larger count).
/// params: alpha (the one used), requested_keys. kInvalidArgument when key_count < 2, key_count >
/// rows, or fewer than 2 rows.
Result<KeySelection> select_cosine_count(const FeatureMatrix& features, std::size_t key_count);

/// Evenly spaced keys: row round(i (rows-1) / (count-1)) for i = 0..count-1. A baseline.
/// kInvalidArgument when count < 2, count > rows, or fewer than 2 rows.
Result<KeySelection> select_uniform(std::size_t rows, std::size_t count);

/// Default key count of the uniform selector when no budget is given: 5 % of the rows, at least 2.
std::size_t default_uniform_count(std::size_t rows) noexcept;

/// What every selector sees: the analysed frames as a motion (T-pose already dropped, so row r of
/// features is frame r of motion) and their features.
struct SelectorInput {
  const Motion& motion;
  const FeatureMatrix& features;
};

/// What a selector is asked for. key_count set: exactly that many keys (a budget from --keys or
/// --ratio); unset: the selector's own parameters decide (cosine: alpha).
struct SelectionRequest {
  std::optional<std::size_t> key_count;
  CosineOptions cosine;
  std::uint64_t seed = 1;  ///< for the seeded selectors (kmeans, tsne, afsa, qpso)
  /// What the optimal selector minimises (the other selectors ignore it).
  enum class Objective : unsigned char {
    kE,         ///< the paper's E for linear interpolation of every channel (prefix sums)
    kPosition,  ///< the joint position error after forward kinematics (position_mean_cm)
  };
  Objective objective = Objective::kE;
  /// kPosition: how frames between keys are rebuilt, as reconstruct() does it; set it to the
  /// reconstruction the result will be judged with (ExtractOptions::reconstruct).
  ReconstructOptions reconstruct;
  /// kPosition: centimetres per skeleton unit, only for the reported value (default: CMU).
  double unit_cm = 2.54 / 0.45;
  /// kPosition: longest segment between keys, frames (0: none; OptimalPositionOptions).
  std::size_t max_segment = 0;
  // The cited methods' own controls (keypose/select_cited.h; the other selectors ignore them).
  double saliency_threshold = 1.0;  ///< saliency: candidates need S >= threshold * mean(S)
  std::size_t swarm_size = 0;       ///< afsa, qpso: fish / particles; 0: the method's default
  std::size_t iterations = 0;       ///< afsa, qpso: swarm iterations; 0: the method's default
};

using SelectorFn = Result<KeySelection> (*)(const SelectorInput& input, const SelectionRequest& request);

/// One entry of the selector table that the CLI offers as --method NAME.
struct SelectorInfo {
  std::string_view name;
  std::string_view description;
  SelectorFn select;
};

/// The selector table (constant; src/select/registry.cpp).
std::span<const SelectorInfo> selectors() noexcept;
/// The entry with this name, or nullptr.
const SelectorInfo* find_selector(std::string_view name) noexcept;

}  // namespace keypose
