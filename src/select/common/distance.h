#pragma once
// Private helper of the selectors that work in feature space (kmeans.cpp, tsne.cpp).

#include <cstddef>

namespace keypose::detail {

/// Squared Euclidean distance between the dims-long rows a and b (units of the rows, squared).
inline double squared_distance(const double* a, const double* b, std::size_t dims) noexcept {
  double s = 0.0;
  for (std::size_t d = 0; d < dims; ++d) {
    const double v = a[d] - b[d];
    s += v * v;
  }
  return s;
}

}  // namespace keypose::detail
