#pragma once
// t-distributed stochastic neighbour embedding (van der Maaten & Hinton 2008), implemented here:
// exact gradients for small inputs, Barnes-Hut (van der Maaten 2014) for large ones. Seeded, so
// a seed always gives the same embedding. Used by the tsne key frame selector (after Zhang et
// al. 2015), which picks keys on the embedded 2-D trajectory of the frames.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "keypose/error.h"
#include "keypose/select.h"

namespace keypose {

/// Parameters of the embedding; the defaults are the usual ones of the t-SNE papers.
struct TsneOptions {
  double perplexity = 30.0;       ///< effective neighbour count; lowered to (rows - 1) / 3 if larger
  std::size_t iterations = 1000;  ///< gradient steps
  /// Step size (embedding units per unit gradient); 0: max(rows / early_exaggeration / 4, 50), the
  /// rule of scikit-learn's "auto" (a fixed 200 flings points apart on short inputs).
  double learning_rate = 0.0;
  double early_exaggeration = 12.0;           ///< P is multiplied by this during the first steps
  std::size_t exaggeration_iterations = 250;  ///< ... this many (momentum 0.5, then 0.8)
  std::size_t exact_max_rows = 1000;  ///< up to this many rows: exact O(n^2) gradient; above: Barnes-Hut
  double theta = 0.5;      ///< Barnes-Hut accuracy: a cell counts as one point when width/distance < theta
  std::uint64_t seed = 1;  ///< seeds the random initial layout
  /// Worker threads for the nearest neighbours and the Barnes-Hut gradient (the exact gradient
  /// runs on one; a thread takes at least 256 rows); 0: the machine's CPUs. The embedding does not
  /// depend on it: every row's terms are summed in the same order by whichever thread computes
  /// them. A thread that cannot be started is done without (the others share its rows).
  std::size_t threads = 0;
};

/// A 2-D embedding: rows points, xy[2 r] and xy[2 r + 1] for row r (dimensionless).
struct TsneEmbedding {
  std::size_t rows = 0;
  std::vector<double> xy;
  bool barnes_hut = false;  ///< true when the Barnes-Hut approximation was used
  double perplexity = 0.0;  ///< the perplexity used (after lowering)
};

/// Embeds rows x dims points (row-major) in 2-D. kInvalidArgument when rows < 2, points.size()
/// != rows * dims, perplexity <= 0 or theta < 0.
Result<TsneEmbedding> tsne_embed(std::span<const double> points, std::size_t rows, std::size_t dims,
                                 const TsneOptions& options = {});

/// Key frames from the embedded trajectory (after Zhang et al. 2015): the features are embedded
/// with t-SNE and the keys are picked on the 2-D curve frame 0 -> frame n-1 by the same
/// Ramer-Douglas-Peucker split order as select_curve (the turning points of the trajectory).
/// params: keys, perplexity, seed, barnes_hut. kInvalidArgument as for select_curve.
Result<KeySelection> select_tsne(const FeatureMatrix& features, std::size_t key_count,
                                 const TsneOptions& options = {});

}  // namespace keypose
