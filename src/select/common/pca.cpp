// PCA for the selectors of the cited methods (pca.h): covariance, Jacobi rotations, sort.

#include "pca.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace keypose::detail {

namespace {

// Eigenvalues (diagonal of a on return) and eigenvectors (columns of v) of the symmetric n x n
// matrix a, by cyclic Jacobi sweeps until the off-diagonal mass is negligible. Jacobi is slow
// for large n but exact to rounding and needs no library; the feature dims here are below 200.
void jacobi_eigen(std::vector<double>& a, std::vector<double>& v, std::size_t n) {
  v.assign(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) v[i * n + i] = 1.0;
  double scale = 0.0;
  for (double x : a) scale += x * x;
  if (scale == 0.0) return;
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0.0;
    for (std::size_t p = 0; p < n; ++p)
      for (std::size_t q = p + 1; q < n; ++q) off += a[p * n + q] * a[p * n + q];
    if (off <= 1e-24 * scale) return;
    for (std::size_t p = 0; p < n; ++p) {
      for (std::size_t q = p + 1; q < n; ++q) {
        const double apq = a[p * n + q];
        if (std::abs(apq) <= 1e-300) continue;
        const double theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0);
        const double s = t * c;
        for (std::size_t k = 0; k < n; ++k) {  // columns p and q: A <- A J
          const double akp = a[k * n + p];
          const double akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (std::size_t k = 0; k < n; ++k) {  // rows p and q: A <- J^T A
          const double apk = a[p * n + k];
          const double aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
        for (std::size_t k = 0; k < n; ++k) {
          const double vkp = v[k * n + p];
          const double vkq = v[k * n + q];
          v[k * n + p] = c * vkp - s * vkq;
          v[k * n + q] = s * vkp + c * vkq;
        }
      }
    }
  }
}

}  // namespace

PrincipalComponents principal_components(const double* values, std::size_t rows, std::size_t dims,
                                         double variance_kept, std::size_t max_components) {
  PrincipalComponents pc;
  pc.rows = rows;
  pc.dims = dims;
  pc.mean.assign(dims, 0.0);
  if (rows == 0 || dims == 0) return pc;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t d = 0; d < dims; ++d) pc.mean[d] += values[r * dims + d];
  for (double& m : pc.mean) m /= static_cast<double>(rows);
  std::vector<double> cov(dims * dims, 0.0);
  std::vector<double> centred(dims);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t d = 0; d < dims; ++d) centred[d] = values[r * dims + d] - pc.mean[d];
    for (std::size_t i = 0; i < dims; ++i)
      for (std::size_t j = i; j < dims; ++j) cov[i * dims + j] += centred[i] * centred[j];
  }
  for (std::size_t i = 0; i < dims; ++i) {
    for (std::size_t j = i; j < dims; ++j) {
      cov[i * dims + j] /= static_cast<double>(rows);
      cov[j * dims + i] = cov[i * dims + j];
    }
    pc.total_variance += cov[i * dims + i];
  }
  std::vector<double> vec;
  jacobi_eigen(cov, vec, dims);
  std::vector<std::size_t> order(dims);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cov[a * dims + a] > cov[b * dims + b]; });
  if (!(pc.total_variance > 0.0)) return pc;
  const std::size_t cap = max_components == 0 ? dims : std::min(dims, max_components);
  double reached = 0.0;
  while (pc.components < cap) {
    const std::size_t e = order[pc.components];
    const double lambda = std::max(cov[e * dims + e], 0.0);
    pc.variances.push_back(lambda);
    std::size_t biggest = 0;
    for (std::size_t d = 1; d < dims; ++d)
      if (std::abs(vec[d * dims + e]) > std::abs(vec[biggest * dims + e])) biggest = d;
    const double sign = vec[biggest * dims + e] < 0.0 ? -1.0 : 1.0;
    for (std::size_t d = 0; d < dims; ++d) pc.axes.push_back(sign * vec[d * dims + e]);
    ++pc.components;
    reached += lambda;
    if (reached >= variance_kept * pc.total_variance) break;
  }
  pc.scores.assign(rows * pc.components, 0.0);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < pc.components; ++c) {
      double s = 0.0;
      for (std::size_t d = 0; d < dims; ++d) s += (values[r * dims + d] - pc.mean[d]) * pc.axes[c * dims + d];
      pc.scores[r * pc.components + c] = s;
    }
  }
  return pc;
}

}  // namespace keypose::detail
