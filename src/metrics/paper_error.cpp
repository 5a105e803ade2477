// The paper's reconstruction error E (Li et al., Sec. 3).

#include <cassert>

#include "keypose/metrics.h"

namespace keypose {

double paper_error(const Motion& original, const Motion& reconstructed) noexcept {
  // E = (1/n) sum_i |M1(i) - M2(i)|^2: the squared Euclidean distance of the frame vectors,
  // averaged over the n frames. The paper does not say which channels; here: all of them.
  assert(original.frames == reconstructed.frames && original.channels() == reconstructed.channels());
  if (original.frames == 0) return 0.0;
  double sum = 0;
  for (std::size_t i = 0; i < original.values.size(); ++i) {
    const double d = original.values[i] - reconstructed.values[i];
    sum += d * d;
  }
  return sum / static_cast<double>(original.frames);
}

double feature_error(const Motion& original, const Motion& reconstructed, const FeatureMatrix& features) noexcept {
  assert(original.frames == reconstructed.frames && original.channels() == reconstructed.channels());
  if (original.frames == 0) return 0.0;
  double sum = 0;
  for (std::size_t f = 0; f < original.frames; ++f) {
    const auto a = original.frame(f);
    const auto b = reconstructed.frame(f);
    for (const FeatureColumn& col : features.columns) {
      const double d = a[col.motion_column] - b[col.motion_column];
      sum += d * d;
    }
  }
  return sum / static_cast<double>(original.frames);
}

}  // namespace keypose
