// Position error after forward kinematics, in centimetres, angular error per joint, and error
// budgets (docs/algorithms.md, "Position error" and "Error budgets").

#include "keypose/position_error.h"

#include "kth_smallest.h"
#include "max_position_error.h"

#include <fmt/format.h>
#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "core/stage_storage.h"
#include "keypose/kinematics.h"
#include "kinematics/fk_kernels.h"
#include "lane_distance.h"

namespace keypose {

using detail::fk_lanes_scratch_size;
using detail::forward_kinematics_lanes;
using detail::kFkLanes;

namespace {

// Distance between joint j of lane l in two forward_kinematics_lanes outputs, skeleton units.
double lane_distance(std::span<const double> a, std::span<const double> b, std::size_t j,
                     std::size_t l) noexcept {
  return detail::lane_distance(a, l, b, l, j);
}

// Frames f0 .. f0 + lanes - 1 of both motions posed (forward_kinematics_lanes) into pa and pb.
void pose_block(const Motion& a, const Motion& b, std::size_t f0, std::size_t lanes, std::span<double> pa,
                std::span<double> pb, std::span<double> scratch) noexcept {
  std::array<const double*, kFkLanes> rows_a{};
  std::array<const double*, kFkLanes> rows_b{};
  for (std::size_t l = 0; l < lanes; ++l) {
    rows_a[l] = a.frame(f0 + l).data();
    rows_b[l] = b.frame(f0 + l).data();
  }
  forward_kinematics_lanes(a.skeleton, std::span(rows_a.data(), lanes), pa, scratch);
  forward_kinematics_lanes(b.skeleton, std::span(rows_b.data(), lanes), pb, scratch);
}

bool has_rotation(const Joint& j) {
  return std::any_of(j.channels.begin(), j.channels.end(), [](ChannelType c) { return is_rotation(c); });
}

}  // namespace

double detail::kth_smallest(std::span<double> values, std::size_t k, Workspace* workspace) {
  assert(k < values.size());
  // Order-preserving key of a double's bits: negative numbers reversed, positive ones above them.
  const auto key = [](double v) {
    const auto bits = std::bit_cast<std::uint64_t>(v);
    return (bits >> 63) != 0 ? ~bits : bits | (std::uint64_t{1} << 63);
  };
  // 14 bits (sign, exponent, 2 of the mantissa): a 64 KB table, the workspace's kept one when
  // given, else glibc's heap serves it (and keeps it there for the next call). With 16 bits the 256 KB table
  // was mapped afresh per call until glibc's mmap threshold rose, about 100 of the first file's page faults
  // from Python (issue 29, docs/results.md "Whole processes"); the larger bucket leaves nth_element a little
  // more to do.
  constexpr int kBucketBits = 14;
  static_assert(kKthSmallestBuckets == std::size_t{1} << kBucketBits);
  constexpr int kShift = 64 - kBucketBits;
  std::vector<std::uint32_t> count = workspace != nullptr
                                         ? workspace->take_counts(kKthSmallestBuckets)
                                         : std::vector<std::uint32_t>(kKthSmallestBuckets, 0);
  for (const double v : values) ++count[key(v) >> kShift];
  std::size_t bucket = 0;
  std::size_t below = 0;  // values in the buckets before `bucket`
  while (below + count[bucket] <= k) below += count[bucket++];
  // Gather that bucket's values at the front and select among them.
  std::size_t n = 0;
  for (const double v : values) {
    if ((key(v) >> kShift) == bucket) values[n++] = v;
  }
  const auto nth = values.begin() + static_cast<std::ptrdiff_t>(k - below);
  std::nth_element(values.begin(), nth, values.begin() + static_cast<std::ptrdiff_t>(n));
  if (workspace != nullptr) workspace->give_back(std::move(count));
  return *nth;
}

namespace {

// position_error, with the distances in a spare of workspace when given.
Result<PositionError> measure_position_error(const Motion& original, const Motion& reconstructed,
                                             const PositionErrorOptions& options, Workspace* workspace) {
  if (auto ok = check_motion(original, "original"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_motion(reconstructed, "reconstructed"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_same_shape(original, "original", reconstructed, "reconstructed"); !ok)
    return std::unexpected(ok.error());
  if (!(options.unit_cm > 0.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unit_cm must be > 0, got {}", options.unit_cm));
  }
  if (original.frames == 0) return fail(ErrorCode::kInvalidArgument, "", 0, 0, "no frames to compare");
  const Skeleton& sk = original.skeleton;
  const std::size_t nj = sk.joints.size();
  const std::size_t n = original.frames;
  // kFkLanes frames at a time into two small buffers (forward_kinematics_lanes): the poses of
  // a long motion (frames x joints x 24 B, twice) are never stored.
  constexpr std::size_t L = kFkLanes;
  std::vector<double> pa(nj * 3 * L);
  std::vector<double> pb(nj * 3 * L);
  std::vector<double> rot(fk_lanes_scratch_size(sk));

  PositionError e;
  e.frame_mean_cm.assign(n, 0.0);
  e.frame_max_cm.assign(n, 0.0);
  std::vector<double> all;  // every entry written below
  if (workspace != nullptr) all = workspace->take_values(n * nj);
  all.resize(n * nj);
  struct GiveBack {  // on every return below
    Workspace* workspace;
    std::vector<double>& values;
    ~GiveBack() {
      if (workspace != nullptr) workspace->give_back(std::move(values));
    }
  } give_back{workspace, all};
  double sum = 0.0;
  double sum2 = 0.0;
  for (std::size_t f0 = 0; f0 < n; f0 += L) {
    const std::size_t lanes = std::min(L, n - f0);
    pose_block(original, reconstructed, f0, lanes, pa, pb, rot);
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::size_t f = f0 + l;
      double fsum = 0.0;
      double fmax = 0.0;
      double* out = all.data() + f * nj;
      for (std::size_t j = 0; j < nj; ++j) {
        const double d = lane_distance(pa, pb, j, l) * options.unit_cm;
        out[j] = d;
        fsum += d;
        sum2 += d * d;
        fmax = std::max(fmax, d);
        if (d > e.worst.cm) e.worst = {f, j, sk.joints[j].name, d};
      }
      sum += fsum;
      e.frame_max_cm[f] = fmax;
      e.frame_mean_cm[f] = fsum / static_cast<double>(nj);
    }
  }
  const double count = static_cast<double>(all.size());
  e.mean_cm = sum / count;
  e.rms_cm = std::sqrt(sum2 / count);
  e.max_cm = e.worst.cm;
  if (e.max_cm == 0.0) e.worst = {0, 0, sk.joints.empty() ? "" : sk.joints[0].name, 0.0};
  // Per joint, from the distances kept for the percentile (before kth_smallest reorders them).
  e.joint_mean_cm.assign(nj, 0.0);
  e.joint_max_cm.assign(nj, 0.0);
  for (std::size_t f = 0; f < n; ++f) {
    const double* row = all.data() + f * nj;
    for (std::size_t j = 0; j < nj; ++j) {
      e.joint_mean_cm[j] += row[j];
      e.joint_max_cm[j] = std::max(e.joint_max_cm[j], row[j]);
    }
  }
  for (double& m : e.joint_mean_cm) m /= static_cast<double>(n);
  // Nearest-rank 95th percentile: the ceil(0.95 N)-th smallest value.
  const auto rank = static_cast<std::size_t>(std::ceil(0.95 * count));
  e.p95_cm = detail::kth_smallest(all, std::max<std::size_t>(rank, 1) - 1, workspace);
  if (!options.angles) return e;

  // Angular error of each joint's local rotation, via quaternions (q and -q are the same
  // rotation, which angle_between_deg accounts for).
  e.joint_mean_deg.assign(nj, 0.0);
  e.joint_max_deg.assign(nj, 0.0);
  double asum = 0.0;
  std::size_t acount = 0;
  for (std::size_t f = 0; f < n; ++f) {
    const auto fa = original.frame(f);
    const auto fb = reconstructed.frame(f);
    for (std::size_t j = 0; j < nj; ++j) {
      const Joint& joint = sk.joints[j];
      if (!has_rotation(joint)) continue;
      const double deg = angle_between_deg(joint_rotation(joint, fa), joint_rotation(joint, fb));
      e.joint_mean_deg[j] += deg;
      e.joint_max_deg[j] = std::max(e.joint_max_deg[j], deg);
      e.angle_max_deg = std::max(e.angle_max_deg, deg);
      asum += deg;
      ++acount;
    }
  }
  for (double& m : e.joint_mean_deg) m /= static_cast<double>(n);
  e.angle_mean_deg = acount > 0 ? asum / static_cast<double>(acount) : 0.0;
  return e;
}

}  // namespace

Result<PositionError> position_error(const Motion& original, const Motion& reconstructed,
                                     const PositionErrorOptions& options) {
  return measure_position_error(original, reconstructed, options, nullptr);
}

Result<PositionError> detail::position_error_with(const Motion& original, const Motion& reconstructed,
                                                  const PositionErrorOptions& options, Workspace* workspace) {
  return measure_position_error(original, reconstructed, options, workspace);
}

double detail::max_position_error_cm(const Motion& original, const Motion& reconstructed, std::size_t first,
                                     std::size_t last, double unit_cm, double stop_above_cm) {
  // Posed kFkLanes frames at a time, as in position_error (the same distances, to the bit); the
  // early stop is checked after each block.
  const Skeleton& sk = original.skeleton;
  const std::size_t nj = sk.joints.size();
  constexpr std::size_t L = kFkLanes;
  std::vector<double> pa(nj * 3 * L);
  std::vector<double> pb(nj * 3 * L);
  std::vector<double> scratch(fk_lanes_scratch_size(sk));
  double worst = 0.0;
  for (std::size_t f0 = first; f0 <= last; f0 += L) {
    const std::size_t lanes = std::min(L, last - f0 + 1);
    pose_block(original, reconstructed, f0, lanes, pa, pb, scratch);
    for (std::size_t l = 0; l < lanes; ++l) {
      for (std::size_t j = 0; j < nj; ++j) worst = std::max(worst, lane_distance(pa, l, pb, l, j) * unit_cm);
    }
    if (worst > stop_above_cm) return worst;
  }
  return worst;
}

}  // namespace keypose
