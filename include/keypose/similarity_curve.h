#pragma once
// The series the similarity plot draws (plots.h, similarity_plot_svg): each analysed row's
// cosine similarity (keypose/features.h, cosine_similarity) to the key before it. Part of
// keypose_render (keypose/render.h includes it).

#include <cstddef>
#include <span>
#include <vector>

#include "keypose/error.h"
#include "keypose/features.h"

namespace keypose {

/// The similarity curve of the cosine method: value r is cos(features row r, current key row)
/// where the current key of row r is the last key before r (paper Eq. 1 and Steps 2-4), so a
/// row that became a key shows the drop below alpha that made it one; row 0 gives 1.
/// kInvalidArgument when the features fail check_features, or key_rows is empty, not strictly
/// ascending, does not start at 0 or holds a row >= features.rows.
Result<std::vector<double>> similarity_to_current_key(const FeatureMatrix& features,
                                                      std::span<const std::size_t> key_rows);

}  // namespace keypose
