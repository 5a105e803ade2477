// Curve simplification after Lim & Thalmann (2001), "Key-posture extraction out of human motion
// data by curve simplification": the motion is a curve in the space of its feature vectors and
// Ramer-Douglas-Peucker keeps the frames that lie farthest from the chords. A key budget replaces
// RDP's tolerance by splitting, always, the segment whose farthest frame is farthest (a
// priority queue of segments): RDP with any tolerance keeps exactly the frames this order picks
// before the largest remaining distance falls below the tolerance.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "keypose/select_extra.h"

namespace keypose {

namespace {

struct Segment {
  double distance;  // squared distance of the farthest interior point to the chord
  std::size_t first;
  std::size_t last;
  std::size_t farthest;
  bool operator<(const Segment& o) const noexcept {
    // Largest distance first; ties: the earlier segment, for determinism.
    return distance != o.distance ? distance < o.distance : first > o.first;
  }
};

// Farthest interior point of [i, j] from the line through points i and j (perpendicular
// distance; the distance to point i when both ends coincide).
Segment farthest(std::span<const double> pts, std::size_t dims, std::size_t i, std::size_t j) {
  const double* a = &pts[i * dims];
  const double* b = &pts[j * dims];
  std::vector<double> u(dims);
  double len2 = 0.0;
  for (std::size_t d = 0; d < dims; ++d) {
    u[d] = b[d] - a[d];
    len2 += u[d] * u[d];
  }
  Segment s{-1.0, i, j, i + 1};
  for (std::size_t t = i + 1; t < j; ++t) {
    const double* x = &pts[t * dims];
    double xx = 0.0;
    double xu = 0.0;
    for (std::size_t d = 0; d < dims; ++d) {
      const double v = x[d] - a[d];
      xx += v * v;
      xu += v * u[d];
    }
    const double dist = len2 > 0.0 ? std::max(0.0, xx - xu * xu / len2) : xx;
    if (dist > s.distance) {
      s.distance = dist;
      s.farthest = t;
    }
  }
  return s;
}

}  // namespace

Result<std::vector<std::size_t>> rdp_split_order(std::span<const double> points, std::size_t rows,
                                                 std::size_t dims, std::size_t key_count,
                                                 double* last_split_distance) {
  if (auto ok = check_key_budget(rows, key_count); !ok) return std::unexpected(ok.error());
  if (dims != 0 && rows > std::numeric_limits<std::size_t>::max() / dims) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("rows x dims ({} x {}) is too large", rows, dims));
  }
  if (points.size() != rows * dims) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("points holds {} values, not rows x dims = {} x {}", points.size(), rows, dims));
  }
  // check_key_budget holds rows >= 2; said again here so the compiler's bounds analysis sees it.
  if (rows < 2) return fail(ErrorCode::kInvalidArgument, "", 0, 0, "rows must be at least 2");
  std::vector<char> is_key(rows, 0);
  is_key.front() = 1;
  is_key.back() = 1;
  std::size_t count = 2;
  std::priority_queue<Segment> queue;
  if (rows > 2) queue.push(farthest(points, dims, 0, rows - 1));
  double last = 0.0;
  while (count < key_count && !queue.empty()) {
    const Segment s = queue.top();
    queue.pop();
    is_key[s.farthest] = 1;
    ++count;
    last = std::sqrt(std::max(0.0, s.distance));
    if (s.farthest > s.first + 1) queue.push(farthest(points, dims, s.first, s.farthest));
    if (s.last > s.farthest + 1) queue.push(farthest(points, dims, s.farthest, s.last));
  }
  if (last_split_distance != nullptr) *last_split_distance = last;
  std::vector<std::size_t> keys;
  for (std::size_t r = 0; r < rows; ++r) {
    if (is_key[r] != 0) keys.push_back(r);
  }
  return keys;
}

Result<KeySelection> select_curve(const FeatureMatrix& features, std::size_t key_count) {
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(features.rows, key_count); !ok) return std::unexpected(ok.error());
  KeySelection sel;
  sel.method = "curve";
  double tolerance = 0.0;
  auto keys = rdp_split_order(features.values, features.rows, features.dims, key_count, &tolerance);
  if (!keys) return std::unexpected(keys.error());
  sel.keys = std::move(*keys);
  sel.params = {{"keys", static_cast<double>(sel.keys.size())}, {"tolerance", tolerance}};
  return sel;
}

}  // namespace keypose
