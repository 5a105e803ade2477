// The paper's reconstruction error E (Li et al., Sec. 3).

#include <fmt/format.h>

#include <array>
#include <vector>

#include "keypose/metrics.h"

namespace keypose {

namespace {

// The checks both measures start with: two well-formed motions of the same size, with frames.
Result<void> check_pair(const Motion& original, const Motion& reconstructed) {
  if (auto ok = check_motion(original, "original"); !ok) return ok;
  if (auto ok = check_motion(reconstructed, "reconstructed"); !ok) return ok;
  if (original.frames == 0) return fail(ErrorCode::kInvalidArgument, "", 0, 0, "original has no frames");
  if (original.frames != reconstructed.frames) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("original and reconstructed differ in length: {} vs {} frames", original.frames,
                            reconstructed.frames));
  }
  if (original.channels() != reconstructed.channels()) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("original and reconstructed differ in channels: {} vs {}", original.channels(),
                            reconstructed.channels()));
  }
  return {};
}

}  // namespace

Result<double> paper_error(const Motion& original, const Motion& reconstructed) {
  if (auto ok = check_pair(original, reconstructed); !ok) return std::unexpected(ok.error());
  // E = (1/n) sum_i |M1(i) - M2(i)|^2: the squared Euclidean distance of the frame vectors,
  // averaged over the n frames. The paper does not say which channels; here: all of them.
  // Four partial sums: one running sum waits a whole addition per value (a third of the
  // metrics' time); four independent ones overlap, and add up in a fixed order.
  const double* a = original.values.data();
  const double* b = reconstructed.values.data();
  const std::size_t n = original.values.size();
  std::array<double, 4> sum{};
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    for (std::size_t k = 0; k < 4; ++k) {
      const double d = a[i + k] - b[i + k];
      sum[k] += d * d;
    }
  }
  for (; i < n; ++i) {
    const double d = a[i] - b[i];
    sum[0] += d * d;
  }
  return ((sum[0] + sum[1]) + (sum[2] + sum[3])) / static_cast<double>(original.frames);
}

Result<std::vector<double>> paper_error_per_frame(const Motion& original, const Motion& reconstructed) {
  if (auto ok = check_pair(original, reconstructed); !ok) return std::unexpected(ok.error());
  std::vector<double> terms(original.frames, 0.0);
  for (std::size_t f = 0; f < original.frames; ++f) {
    const auto a = original.frame(f);
    const auto b = reconstructed.frame(f);
    double sum = 0.0;
    for (std::size_t c = 0; c < a.size(); ++c) sum += (a[c] - b[c]) * (a[c] - b[c]);
    terms[f] = sum;
  }
  return terms;
}

Result<double> feature_error(const Motion& original, const Motion& reconstructed,
                             const FeatureMatrix& features) {
  if (auto ok = check_pair(original, reconstructed); !ok) return std::unexpected(ok.error());
  for (std::size_t d = 0; d < features.columns.size(); ++d) {
    if (features.columns[d].motion_column >= original.channels()) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("features.columns[{}].motion_column is {}, not one of the motions' {} channels",
                              d, features.columns[d].motion_column, original.channels()));
    }
  }
  // Each frame's sum of squares in its own chain, so that frames overlap (as in paper_error).
  std::array<double, 2> sum{};
  for (std::size_t f = 0; f < original.frames; ++f) {
    const auto a = original.frame(f);
    const auto b = reconstructed.frame(f);
    double frame_sum = 0;
    for (const FeatureColumn& col : features.columns) {
      const double d = a[col.motion_column] - b[col.motion_column];
      frame_sum += d * d;
    }
    sum[f % 2] += frame_sum;
  }
  return (sum[0] + sum[1]) / static_cast<double>(original.frames);
}

}  // namespace keypose
