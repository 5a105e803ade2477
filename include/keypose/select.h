#pragma once
// The paper's key frame selector (Li et al., Sec. 2) and the key selection every selector returns:
// row indices into the analysed frames. The other selectors are in select_extra.h and
// select_cited.h; the table of all of them, by name, in selectors.h.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "keypose/error.h"
#include "keypose/features.h"

namespace keypose {

/// Sorted, unique row indices (into FeatureMatrix rows), always holding the first and last row.
struct KeySelection {
  std::vector<std::size_t> keys;
  std::string method;                                  ///< "cosine", "uniform", ...
  std::vector<std::pair<std::string, double>> params;  ///< e.g. {"alpha", 0.95}
  bool last_key_added = false;  ///< true when the last row was added so interpolation reaches it
};

/// The argument check every selector starts with: kInvalidArgument "key frame selection needs at
/// least 2 frames, got N" when frames < 2 (a key set must hold a first and a different last frame).
Result<void> check_frame_count(std::size_t frames);

/// The argument check of every selector with a key budget: check_frame_count(frames), then
/// kInvalidArgument "key count must be between 2 and the N analysed frames, got K" unless
/// 2 <= key_count <= frames.
Result<void> check_key_budget(std::size_t frames, std::size_t key_count);

/// The check of a selector that keeps pinned rows as keys: pinned sorted, unique and each below
/// rows (kInvalidArgument naming the first that is not); with a key_count, the keys that must be
/// there (pinned_key_floor) must fit in it.
Result<void> check_pinned(std::size_t rows, std::span<const std::size_t> pinned,
                          std::optional<std::size_t> key_count = std::nullopt);

/// The fewest keys a selection with these pins can have: the pinned rows and the first and last
/// row, each once.
std::size_t pinned_key_floor(std::size_t rows, std::span<const std::size_t> pinned) noexcept;

/// The paper's method (Sec. 2, Steps 1-5).
struct CosineOptions {
  double alpha = 0.95;  ///< similarity threshold, in (-1, 1); a frame with m < alpha is a new key
};

/// Paper Steps 1-5: row 0 is a key; the current key is compared with each following row and a
/// row whose similarity drops below alpha becomes the new key. The last row is appended when it
/// is not a key already. A pinned row becomes a key, and the current key, whatever its similarity
/// (the comparison goes on from it, as from any new key). kInvalidArgument for alpha outside
/// (-1, 1), fewer than 2 rows, or pins that fail check_pinned.
Result<KeySelection> select_cosine(const FeatureMatrix& features, const CosineOptions& options = {},
                                   std::span<const std::size_t> pinned = {});

/// The cosine method with a key budget instead of alpha: alpha is searched by bisection on
/// (-1, 1) for a selection of exactly key_count keys. The key count of Steps 1-5 grows with alpha
/// only approximately (not strictly monotone), so when no alpha gives exactly key_count keys the
/// selection with the nearest count among all alphas tried is returned (ties: the larger count).
/// params: alpha (the one used), requested_keys. Pinned rows as for select_cosine (the count
/// includes them). kInvalidArgument when key_count < 2, key_count > rows, fewer than 2 rows, or
/// pins that fail check_pinned(rows, pinned, key_count).
Result<KeySelection> select_cosine_count(const FeatureMatrix& features, std::size_t key_count,
                                         std::span<const std::size_t> pinned = {});

/// Evenly spaced keys: row round(i (rows-1) / (count-1)) for i = 0..count-1. A baseline.
/// kInvalidArgument when count < 2, count > rows, or fewer than 2 rows.
Result<KeySelection> select_uniform(std::size_t rows, std::size_t count);

/// Default key count of the uniform selector when no budget is given: 5 % of the rows, at least 2.
std::size_t default_uniform_count(std::size_t rows) noexcept;

}  // namespace keypose
