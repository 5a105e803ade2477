#pragma once
// Internal to src/select: the cost of rebuilding a segment of frames by linear interpolation of
// its two end frames, in O(dims) from prefix sums (used by the optimal and greedy selectors).
//
// For a segment [i, j] with L = j - i, end frames a = x_i and b = x_j, and weights
// w_t = (t - i) / L, the interpolated frame is p_t = (1 - w_t) a + w_t b and the cost is
//   C(i, j) = sum_t |x_t - p_t|^2
//           = sum_t |x_t|^2 - 2 [a . sum_t (1 - w_t) x_t + b . sum_t w_t x_t] + sum_t |p_t|^2,
// with sum_t w_t x_t = (S1 - i S0) / L, S0 = sum_t x_t, S1 = sum_t t x_t (prefix sums), and
//   sum_t |p_t|^2 = (|a|^2 + |b|^2) s2 + 2 a.b (s1 - s2),
// s1 = sum_t w_t = (L + 1) / 2, s2 = sum_t w_t^2 = (L + 1)(2L + 1) / (6L) (= sum_t (1 - w_t)^2).
// Sums run over t = i..j; the end frames contribute 0 to the true cost, so the formula needs no
// special case. Columns are centred first (the cost does not change under a common shift of all
// frames, because interpolation is affine) to keep the prefix sums small.

#include <algorithm>
#include <cstddef>
#include <vector>

#include "keypose/motion.h"

namespace keypose::detail {

class LinearSegmentCost {
 public:
  /// values: rows x dims, row-major.
  LinearSegmentCost(const double* values, std::size_t rows, std::size_t dims)
      : rows_(rows),
        dims_(dims),
        x_(values, values + rows * dims),
        p0_((rows + 1) * dims, 0.0),
        p1_((rows + 1) * dims, 0.0),
        q_(rows + 1, 0.0),
        sq_(rows, 0.0) {
    for (std::size_t d = 0; d < dims; ++d) {
      double mean = 0.0;
      for (std::size_t r = 0; r < rows; ++r) mean += x_[r * dims + d];
      mean /= static_cast<double>(rows == 0 ? 1 : rows);
      for (std::size_t r = 0; r < rows; ++r) x_[r * dims + d] -= mean;
    }
    for (std::size_t r = 0; r < rows; ++r) {
      const double t = static_cast<double>(r);
      double s = 0.0;
      for (std::size_t d = 0; d < dims; ++d) {
        const double v = x_[r * dims + d];
        p0_[(r + 1) * dims + d] = p0_[r * dims + d] + v;
        p1_[(r + 1) * dims + d] = p1_[r * dims + d] + t * v;
        s += v * v;
      }
      sq_[r] = s;
      q_[r + 1] = q_[r] + s;
    }
  }

  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }

  /// C(i, j) for i < j < rows; never negative (rounding is clamped).
  [[nodiscard]] double operator()(std::size_t i, std::size_t j) const noexcept {
    if (j <= i + 1) return 0.0;
    const double len = static_cast<double>(j - i);
    const double inv_len = 1.0 / len;
    const double fi = static_cast<double>(i);
    const double* a = &x_[i * dims_];
    const double* b = &x_[j * dims_];
    const double* p0i = &p0_[i * dims_];
    const double* p0j = &p0_[(j + 1) * dims_];
    const double* p1i = &p1_[i * dims_];
    const double* p1j = &p1_[(j + 1) * dims_];
    double cross = 0.0;
    double ab = 0.0;
    for (std::size_t d = 0; d < dims_; ++d) {
      const double s0 = p0j[d] - p0i[d];
      const double w = (p1j[d] - p1i[d] - fi * s0) * inv_len;
      cross += a[d] * (s0 - w) + b[d] * w;
      ab += a[d] * b[d];
    }
    const double s1 = 0.5 * (len + 1.0);
    const double s2 = (len + 1.0) * (2.0 * len + 1.0) / (6.0 * len);
    const double pp = (sq_[i] + sq_[j]) * s2 + 2.0 * ab * (s1 - s2);
    const double cost = (q_[j + 1] - q_[i]) - 2.0 * cross + pp;
    return std::max(cost, 0.0);
  }

 private:
  std::size_t rows_;
  std::size_t dims_;
  std::vector<double> x_;
  std::vector<double> p0_;
  std::vector<double> p1_;
  std::vector<double> q_;
  std::vector<double> sq_;
};

/// Sum over frames i..j of the squared distance (all channels) between the motion and the linear
/// interpolation of frames i and j, evaluated directly: the check of LinearSegmentCost's
/// prefix-sum formula in the tests (src/select/optimal.cpp). Preconditions: i < j < motion.frames.
double linear_segment_cost(const Motion& motion, std::size_t i, std::size_t j);

}  // namespace keypose::detail
