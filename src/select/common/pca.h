#pragma once
// Internal to src/select: principal component analysis of a rows x dims point set, for the
// selectors of the cited methods (saliency picks the motion curves to analyse with it; afsa runs
// its swarm on the leading scores to keep the fitness affordable).

#include <cstddef>
#include <vector>

namespace keypose::detail {

/// The leading principal components of a point set.
struct PrincipalComponents {
  std::size_t rows = 0;
  std::size_t dims = 0;
  std::size_t components = 0;     ///< kept components (0 only when every point is the same)
  std::vector<double> mean;       ///< dims: the centre the scores are taken about
  std::vector<double> axes;       ///< components x dims, unit rows, by decreasing variance
  std::vector<double> variances;  ///< components: the eigenvalues (variance along each axis)
  double total_variance = 0.0;    ///< sum over all dims of the column variances
  std::vector<double> scores;     ///< rows x components: (x_r - mean) . axis_c
};

/// PCA by a cyclic Jacobi eigen-decomposition of the dims x dims covariance (population, 1/rows).
/// Keeps the fewest leading components whose variances reach variance_kept of the total (in
/// (0, 1]), and at most max_components (0: no cap). Each axis is signed so that its largest
/// entry is positive, so the scores are reproducible. Deterministic.
PrincipalComponents principal_components(const double* values, std::size_t rows, std::size_t dims,
                                         double variance_kept, std::size_t max_components);

}  // namespace keypose::detail
