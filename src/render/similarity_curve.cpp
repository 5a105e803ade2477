// The similarity to the current key of every analysed row (keypose/similarity_curve.h), with the
// library's cosine similarity (keypose/features.h).

#include "keypose/similarity_curve.h"

#include <fmt/format.h>

#include <cstddef>
#include <span>
#include <vector>

#include "keypose/features.h"

namespace keypose {

Result<std::vector<double>> similarity_to_current_key(const FeatureMatrix& features,
                                                      std::span<const std::size_t> key_rows) {
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (key_rows.empty() || key_rows.front() != 0) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "key_rows must start at row 0");
  }
  for (std::size_t k = 0; k < key_rows.size(); ++k) {
    if (key_rows[k] >= features.rows) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("key_rows[{}] = {} is out of range: the features have {} rows", k, key_rows[k],
                              features.rows));
    }
    if (k > 0 && key_rows[k] <= key_rows[k - 1]) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("key_rows must be sorted and unique: key_rows[{}] = {} follows {}", k,
                              key_rows[k], key_rows[k - 1]));
    }
  }
  std::vector<double> out(features.rows, 1.0);
  std::size_t next = 0;  // index of the first key > r (keys before it are behind r)
  std::size_t current = 0;
  for (std::size_t r = 0; r < features.rows; ++r) {
    // Step 4 compares row r with the key found before it; r itself becomes current afterwards.
    while (next < key_rows.size() && key_rows[next] < r) current = key_rows[next++];
    if (r == 0) continue;
    out[r] = *cosine_similarity(features.row(current), features.row(r));  // rows of one matrix: same size
  }
  return out;
}

}  // namespace keypose
