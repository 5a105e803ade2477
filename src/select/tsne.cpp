// t-SNE (van der Maaten & Hinton 2008) with the Barnes-Hut approximation for large inputs
// (van der Maaten 2014, "Accelerating t-SNE using tree-based algorithms"), and the key frame
// selector on its embedding (after Zhang et al. 2015).
//
// Input similarities: p_{j|i} = exp(-beta_i |x_i - x_j|^2) / sum_k ..., beta_i found by bisection
// so that the entropy of row i is log(perplexity); P = (p_{j|i} + p_{i|j}) / (2n). Output
// similarities: q_ij = (1 + |y_i - y_j|^2)^-1 / Z. Gradient (Eq. 5 of the 2008 paper):
//   dC/dy_i = 4 sum_j (p_ij - q_ij) (y_i - y_j) (1 + |y_i - y_j|^2)^-1.
// Exact: all pairs. Barnes-Hut: P is kept on the 3 * perplexity nearest neighbours of each point
// (attraction over those pairs) and the repulsion sum_j q_ij^2 Z (y_i - y_j) is approximated with
// a quadtree, a cell of width w at distance d standing for all its points when w / d < theta.
// Optimiser as in the reference implementation (learning rate by scikit-learn's "auto" rule
// unless given): momentum 0.5 then 0.8, per-coordinate gains
// (+0.2 when the gradient changes sign, x0.8 otherwise, at least 0.01), early exaggeration.
// Barnes-Hut runs share the rows between threads (the nearest neighbours, the repulsion and the
// attraction of each row); each row's sums keep their order, so the threads change no bit.

#include "keypose/tsne.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "core/thread_pool.h"
#include "keypose/select_extra.h"
#include "select/common/distance.h"

namespace keypose {

namespace {

// Conditional probabilities of one row from its squared distances (self excluded by the caller):
// bisection on beta for entropy log(perplexity). Writes p (same length as dist), sums to 1.
void calibrate_row(std::span<const double> dist, double perplexity, std::span<double> p) {
  const double target = std::log(perplexity);
  // Distances are shifted by their minimum so exp() never underflows to all zeros.
  const double dmin = *std::min_element(dist.begin(), dist.end());
  double beta = 1.0;
  double lo = 0.0;
  double hi = std::numeric_limits<double>::infinity();
  // Scale-free start: beta ~ 1 / mean distance.
  double mean = 0.0;
  for (double d : dist) mean += d - dmin;
  mean /= static_cast<double>(dist.size());
  if (mean > 0.0) beta = 1.0 / mean;
  for (int it = 0; it < 200; ++it) {
    double sum = 0.0;
    double weighted = 0.0;
    for (std::size_t j = 0; j < dist.size(); ++j) {
      p[j] = std::exp(-beta * (dist[j] - dmin));
      sum += p[j];
      weighted += (dist[j] - dmin) * p[j];
    }
    const double entropy = std::log(sum) + beta * weighted / sum;
    for (double& v : p) v /= sum;
    if (std::abs(entropy - target) < 1e-5) break;
    if (entropy > target) {  // too flat: sharpen
      lo = beta;
      beta = std::isinf(hi) ? beta * 2.0 : 0.5 * (beta + hi);
    } else {
      hi = beta;
      beta = 0.5 * (beta + lo);
    }
  }
}

// A quadtree over the embedding, stored flat.
struct QuadTree {
  struct Node {
    double cx, cy, half;    // cell centre and half width
    double mx = 0, my = 0;  // centre of mass
    std::size_t count = 0;
    std::size_t child = 0;  // index of the first of four children, 0 for a leaf
    std::size_t point = 0;  // the point of a leaf holding one (or several coincident) points
  };
  std::vector<Node> nodes;
  const double* y = nullptr;

  void build(const double* xy, std::size_t n) {
    y = xy;
    nodes.clear();
    double minx = xy[0], maxx = xy[0], miny = xy[1], maxy = xy[1];
    for (std::size_t i = 0; i < n; ++i) {
      minx = std::min(minx, xy[2 * i]);
      maxx = std::max(maxx, xy[2 * i]);
      miny = std::min(miny, xy[2 * i + 1]);
      maxy = std::max(maxy, xy[2 * i + 1]);
    }
    const double half = 0.5 * std::max(maxx - minx, maxy - miny) + 1e-9;
    nodes.push_back({0.5 * (minx + maxx), 0.5 * (miny + maxy), half});
    for (std::size_t i = 0; i < n; ++i) insert(0, i, 0);
  }

  void insert(std::size_t node, std::size_t i, int depth) {
    const double px = y[2 * i];
    const double py = y[2 * i + 1];
    for (;;) {
      Node& nd = nodes[node];
      const double c = static_cast<double>(nd.count);
      nd.mx = (nd.mx * c + px) / (c + 1.0);
      nd.my = (nd.my * c + py) / (c + 1.0);
      ++nd.count;
      if (nd.count == 1) {  // empty leaf: take the point
        nd.point = i;
        return;
      }
      if (nd.child == 0) {
        // A leaf that held one point: split it, unless the points coincide or the tree is deep
        // (then the leaf keeps them together, which is exact for coincident points).
        const std::size_t old = nd.point;
        if (depth > 48 || (y[2 * old] == px && y[2 * old + 1] == py)) return;
        split(node);
        push_down(node, old, depth);
      }
      node = quadrant(node, px, py);
      ++depth;
    }
  }

  void split(std::size_t node) {
    const std::size_t first = nodes.size();
    const double h = 0.5 * nodes[node].half;
    const double cx = nodes[node].cx;
    const double cy = nodes[node].cy;
    nodes.push_back({cx - h, cy - h, h});
    nodes.push_back({cx + h, cy - h, h});
    nodes.push_back({cx - h, cy + h, h});
    nodes.push_back({cx + h, cy + h, h});
    nodes[node].child = first;
  }

  // Moves the point a split leaf held into its child.
  void push_down(std::size_t node, std::size_t old, int) {
    Node& leaf = nodes[quadrant(node, y[2 * old], y[2 * old + 1])];
    leaf.mx = y[2 * old];
    leaf.my = y[2 * old + 1];
    leaf.count = 1;
    leaf.point = old;
  }

  [[nodiscard]] std::size_t quadrant(std::size_t node, double px, double py) const {
    const Node& nd = nodes[node];
    return nd.child + (px >= nd.cx ? 1u : 0u) + (py >= nd.cy ? 2u : 0u);
  }

  // Adds the repulsion on point (px, py): force += sum q^2 Z (p - y_j), z += sum q Z.
  void repulse(std::size_t node, double px, double py, double theta, double& fx, double& fy,
               double& z) const {
    const Node& nd = nodes[node];
    if (nd.count == 0) return;
    const double dx = px - nd.mx;
    const double dy = py - nd.my;
    const double d2 = dx * dx + dy * dy;
    if (nd.child == 0 || (2.0 * nd.half) * (2.0 * nd.half) < theta * theta * d2) {
      const double q = 1.0 / (1.0 + d2);
      const double c = static_cast<double>(nd.count);
      z += c * q;
      fx += c * q * q * dx;
      fy += c * q * q * dy;
      return;
    }
    for (std::size_t k = 0; k < 4; ++k) repulse(nd.child + k, px, py, theta, fx, fy, z);
  }
};

// Rows per grab of the pool: cheap rows, uneven costs.
constexpr std::size_t kRowChunk = 32;

}  // namespace

Result<TsneEmbedding> tsne_embed(std::span<const double> points, std::size_t n, std::size_t dims,
                                 const TsneOptions& options) {
  if (n < 2) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("t-SNE needs at least 2 points, got {}", n));
  }
  if ((dims != 0 && n > std::numeric_limits<std::size_t>::max() / dims) || points.size() != n * dims) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("t-SNE: points holds {} values, not rows x dims = {} x {}", points.size(), n, dims));
  }
  if (n > std::numeric_limits<std::uint32_t>::max()) {  // pair indices are stored in 32 bits
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("t-SNE takes at most {} points, got {}", std::numeric_limits<std::uint32_t>::max(), n));
  }
  if (!(options.perplexity > 0.0) || !(options.theta >= 0.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "t-SNE: perplexity must be > 0 and theta >= 0");
  }
  TsneEmbedding out;
  out.rows = n;
  out.perplexity = std::min(options.perplexity, std::max(1.0, static_cast<double>(n - 1) / 3.0));
  out.barnes_hut = n > options.exact_max_rows;
  const double* x = points.data();

  // Symmetric input similarities, as sparse rows (exact: every other point is a neighbour).
  const std::size_t k =
      out.barnes_hut ? std::min(n - 1, static_cast<std::size_t>(3.0 * out.perplexity)) : n - 1;
  std::vector<std::size_t> nbr(n * k);
  std::vector<double> cond(n * k);
  std::size_t threads = detail::resolve_threads(options.threads);
  // Only Barnes-Hut runs are long enough to share; a thread has at least 256 rows.
  threads = out.barnes_hut ? std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(n / 256, 1)) : 1;
  detail::ThreadPool pool(threads);
  {
    struct Scratch {
      std::vector<double> dist;
      std::vector<std::size_t> order;
      std::vector<double> drow;
    };
    std::vector<Scratch> scratch(
        pool.size(), Scratch{std::vector<double>(n), std::vector<std::size_t>(n), std::vector<double>(k)});
    pool.for_each(n, kRowChunk, [&](std::size_t i, std::size_t worker) {
      auto& [dist, order, drow] = scratch[worker];
      for (std::size_t j = 0; j < n; ++j)
        dist[j] = j == i ? std::numeric_limits<double>::infinity()
                         : detail::squared_distance(x + i * dims, x + j * dims, dims);
      order.resize(n);
      std::iota(order.begin(), order.end(), std::size_t{0});
      if (k < n - 1) {
        std::nth_element(
            order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
            [&](std::size_t a, std::size_t b) { return dist[a] != dist[b] ? dist[a] < dist[b] : a < b; });
        std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k));
      } else {
        order.erase(order.begin() + static_cast<std::ptrdiff_t>(i));
      }
      for (std::size_t m = 0; m < k; ++m) {
        nbr[i * k + m] = order[m];
        drow[m] = dist[order[m]];
      }
      calibrate_row(drow, out.perplexity, std::span<double>(&cond[i * k], k));
    });
  }
  // P_ij = (p_{j|i} + p_{i|j}) / 2n, as a list of (i, j, p) with each unordered pair once per
  // direction it appears in; for the exact case a dense matrix is simpler and as fast.
  std::vector<double> dense;
  struct Pair {
    std::size_t i, j;
    double p;
  };
  std::vector<Pair> pairs;
  const double norm = 1.0 / (2.0 * static_cast<double>(n));
  if (!out.barnes_hut) {
    dense.assign(n * n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t m = 0; m < k; ++m) dense[i * n + nbr[i * k + m]] += cond[i * k + m] * norm;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const double s = dense[i * n + j] + dense[j * n + i];
        dense[i * n + j] = s;
        dense[j * n + i] = s;
      }
  } else {
    // p_{j|i} / 2n from row i and, below, p_{i|j} / 2n from row j: each directed entry is added
    // to both (i, j) and (j, i), which sums to the symmetric P.
    pairs.reserve(2 * n * k);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t m = 0; m < k; ++m) {
        const double p = cond[i * k + m] * norm;
        pairs.push_back({i, nbr[i * k + m], p});
        pairs.push_back({nbr[i * k + m], i, p});
      }
    std::sort(pairs.begin(), pairs.end(),
              [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  }
  // The pairs of row i are m = row_begin[i] .. row_begin[i + 1] - 1 (sorted by i), stored as the
  // other point pair_j[m] and pair_p[m]: 12 bytes a pair instead of 24, as the attraction pass
  // streams them all every iteration.
  std::vector<std::size_t> row_begin(n + 1, pairs.size());
  for (std::size_t m = pairs.size(); m-- > 0;) row_begin[pairs[m].i] = m;
  for (std::size_t i = n; i-- > 0;) row_begin[i] = std::min(row_begin[i], row_begin[i + 1]);
  std::vector<std::uint32_t> pair_j(pairs.size());
  std::vector<double> pair_p(pairs.size());
  for (std::size_t m = 0; m < pairs.size(); ++m) {
    pair_j[m] = static_cast<std::uint32_t>(pairs[m].j);
    pair_p[m] = pairs[m].p;
  }
  pairs = {};

  // Initial layout: N(0, 1e-4) from the seed (Box-Muller, portable).
  std::mt19937_64 rng(options.seed);
  auto unit = [&]() { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  std::vector<double>& y = out.xy;
  y.resize(2 * n);
  for (std::size_t i = 0; i < 2 * n; i += 2) {
    const double r = std::sqrt(-2.0 * std::log(unit()));
    const double a = 2.0 * 3.141592653589793 * unit();
    y[i] = 1e-2 * r * std::cos(a);
    y[i + 1] = 1e-2 * r * std::sin(a);
  }
  std::vector<double> grad(2 * n), update(2 * n, 0.0), gains(2 * n, 1.0);
  const double eta = options.learning_rate > 0.0
                         ? options.learning_rate
                         : std::max(static_cast<double>(n) / options.early_exaggeration / 4.0, 50.0);
  std::vector<double> qz;  // exact: (1 + d^2)^-1 per pair
  if (!out.barnes_hut) qz.resize(n * n);
  QuadTree tree;
  std::vector<double> rep(out.barnes_hut ? 2 * n : 0);  // Barnes-Hut: repulsion per row
  std::vector<double> zrow(out.barnes_hut ? n : 0);     // ... and its share of Z

  for (std::size_t it = 0; it < options.iterations; ++it) {
    const double exaggeration = it < options.exaggeration_iterations ? options.early_exaggeration : 1.0;
    const double momentum = it < options.exaggeration_iterations ? 0.5 : 0.8;
    std::fill(grad.begin(), grad.end(), 0.0);
    if (!out.barnes_hut) {
      double z = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        qz[i * n + i] = 0.0;
        for (std::size_t j = i + 1; j < n; ++j) {
          const double dx = y[2 * i] - y[2 * j];
          const double dy = y[2 * i + 1] - y[2 * j + 1];
          const double q = 1.0 / (1.0 + dx * dx + dy * dy);
          qz[i * n + j] = q;
          qz[j * n + i] = q;
          z += 2.0 * q;
        }
      }
      for (std::size_t i = 0; i < n; ++i) {
        double gx = 0.0, gy = 0.0;
        for (std::size_t j = 0; j < n; ++j) {
          const double q = qz[i * n + j];
          const double mult = (exaggeration * dense[i * n + j] - q / z) * q;
          gx += mult * (y[2 * i] - y[2 * j]);
          gy += mult * (y[2 * i + 1] - y[2 * j + 1]);
        }
        grad[2 * i] = 4.0 * gx;
        grad[2 * i + 1] = 4.0 * gy;
      }
    } else {
      tree.build(y.data(), n);
      // Per row, in parallel: the repulsion from the tree, then the attraction over the row's
      // pairs, each summed in the row's own order (the same sums for any thread count). Two
      // passes, not one: streaming the pairs between tree walks pushes the tree out of the cache.
      pool.for_each(n, kRowChunk, [&](std::size_t i, std::size_t) {
        double fx = 0.0, fy = 0.0, zi = 0.0;
        tree.repulse(0, y[2 * i], y[2 * i + 1], options.theta, fx, fy, zi);
        rep[2 * i] = fx;
        rep[2 * i + 1] = fy;
        zrow[i] = zi;
      });
      pool.for_each(n, kRowChunk, [&](std::size_t i, std::size_t) {
        double gx = 0.0, gy = 0.0;
        for (std::size_t m = row_begin[i]; m < row_begin[i + 1]; ++m) {
          const std::size_t j = pair_j[m];
          const double dx = y[2 * i] - y[2 * j];
          const double dy = y[2 * i + 1] - y[2 * j + 1];
          const double q = 1.0 / (1.0 + dx * dx + dy * dy);
          gx += exaggeration * pair_p[m] * q * dx;
          gy += exaggeration * pair_p[m] * q * dy;
        }
        grad[2 * i] = gx;
        grad[2 * i + 1] = gy;
      });
      double z = 0.0;
      for (std::size_t i = 0; i < n; ++i) z += zrow[i] - 1.0;  // the point itself (q = 1) is not a pair
      for (std::size_t i = 0; i < 2 * n; ++i) grad[i] = 4.0 * (grad[i] - rep[i] / z);
    }
    for (std::size_t i = 0; i < 2 * n; ++i) {
      gains[i] = (grad[i] > 0.0) != (update[i] > 0.0) ? gains[i] + 0.2 : gains[i] * 0.8;
      gains[i] = std::max(gains[i], 0.01);
      update[i] = momentum * update[i] - eta * gains[i] * grad[i];
      y[i] += update[i];
    }
    double mx = 0.0, my = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      mx += y[2 * i];
      my += y[2 * i + 1];
    }
    mx /= static_cast<double>(n);
    my /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      y[2 * i] -= mx;
      y[2 * i + 1] -= my;
    }
  }
  return out;
}

Result<KeySelection> select_tsne(const FeatureMatrix& features, std::size_t key_count,
                                 const TsneOptions& options) {
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(features.rows, key_count); !ok) return std::unexpected(ok.error());
  auto emb = tsne_embed(features.values, features.rows, features.dims, options);
  if (!emb) return std::unexpected(emb.error());
  KeySelection sel;
  sel.method = "tsne";
  double tolerance = 0.0;
  auto keys = rdp_split_order(emb->xy, emb->rows, 2, key_count, &tolerance);
  if (!keys) return std::unexpected(keys.error());
  sel.keys = std::move(*keys);
  sel.params = {{"keys", static_cast<double>(sel.keys.size())},
                {"perplexity", emb->perplexity},
                {"seed", static_cast<double>(options.seed)},
                {"barnes_hut", emb->barnes_hut ? 1.0 : 0.0}};
  return sel;
}

}  // namespace keypose
