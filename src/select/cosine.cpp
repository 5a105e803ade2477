// The paper's key frame selection (Li et al., Sec. 2, Steps 1-5).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "keypose/select.h"

namespace keypose {

namespace {

// Steps 1-5 without argument checks; pinned rows (sorted) become keys whatever their similarity.
KeySelection run_steps(const FeatureMatrix& features, double alpha, std::span<const std::size_t> pinned) {
  KeySelection sel;
  sel.method = "cosine";
  sel.params = {{"alpha", alpha}};
  // Step 1: the first frame is a key frame, and the current key.
  std::size_t current = 0;
  sel.keys.push_back(0);
  auto next_pin = std::upper_bound(pinned.begin(), pinned.end(), std::size_t{0});
  // Steps 2-4: compare the current key with each following frame; the first frame whose
  // similarity m drops below alpha becomes a key and the new current key, and the comparison
  // goes on from the frame after it.
  for (std::size_t r = 1; r < features.rows; ++r) {
    // Two rows of one matrix have the same size: the similarity cannot fail.
    const bool is_pinned = next_pin != pinned.end() && *next_pin == r;
    if (is_pinned) ++next_pin;
    const double m = *cosine_similarity(features.row(current), features.row(r));
    if (m < alpha || is_pinned) {
      sel.keys.push_back(r);
      current = r;
    }
  }
  // Not in the paper: the last frame is made a key too, so that interpolation reaches the end of
  // the motion (otherwise the frames after the last key could not be rebuilt).
  if (sel.keys.back() != features.rows - 1) {
    sel.keys.push_back(features.rows - 1);
    sel.last_key_added = true;
  }
  return sel;
}

}  // namespace

Result<KeySelection> select_cosine(const FeatureMatrix& features, const CosineOptions& options,
                                   std::span<const std::size_t> pinned) {
  if (!(options.alpha > -1.0 && options.alpha < 1.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("alpha must be in (-1, 1), got {}", options.alpha));
  }
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (auto ok = check_frame_count(features.rows); !ok) return std::unexpected(ok.error());
  if (auto ok = check_pinned(features.rows, pinned); !ok) return std::unexpected(ok.error());
  KeySelection sel = run_steps(features, options.alpha, pinned);
  if (!pinned.empty()) sel.params.push_back({"pinned", static_cast<double>(pinned.size())});
  return sel;
}

Result<KeySelection> select_cosine_count(const FeatureMatrix& features, std::size_t key_count,
                                         std::span<const std::size_t> pinned) {
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(features.rows, key_count); !ok) return std::unexpected(ok.error());
  if (auto ok = check_pinned(features.rows, pinned, key_count); !ok) return std::unexpected(ok.error());
  // Bisection on alpha: lo gives too few keys, hi too many (or exactly enough). The count is only
  // roughly monotone in alpha, so every tried alpha is remembered and the nearest count wins.
  double lo = -1.0;
  double hi = 1.0;
  KeySelection best;
  std::size_t best_diff = std::numeric_limits<std::size_t>::max();
  auto consider = [&](KeySelection sel) {
    const std::size_t n = sel.keys.size();
    const std::size_t diff = n > key_count ? n - key_count : key_count - n;
    if (diff < best_diff || (diff == best_diff && n > best.keys.size())) {
      best_diff = diff;
      best = std::move(sel);
    }
    return n;
  };
  for (int it = 0; it < 100 && best_diff != 0; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;  // interval exhausted at double precision
    const std::size_t n = consider(run_steps(features, mid, pinned));
    if (n < key_count) {
      lo = mid;
    } else if (n > key_count) {
      hi = mid;
    }
  }
  best.params.push_back({"requested_keys", static_cast<double>(key_count)});
  if (!pinned.empty()) best.params.push_back({"pinned", static_cast<double>(pinned.size())});
  return best;
}

}  // namespace keypose
