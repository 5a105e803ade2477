// The optimal key set for the joint position error after forward kinematics (--objective
// position): the same dynamic program as optimal.cpp, over segment costs that are posed.
//
// Every frame between two keys a < b is rebuilt from those two keys only (reconstruct.h), so the
// objective sum_i sum_joints |FK(x_i) - FK(r_i)| splits into segment costs
//   C(a, b) = sum_{a < i < b} sum_j |FK(x_i)_j - FK(interp(x_a, x_b, (i - a) / (b - a)))_j|
// and the best N keys are the shortest path with N - 1 edges, as for E. C has no prefix-sum form
// (FK is not linear), so each C(a, b) is summed frame by frame; the pruning below is what keeps
// that affordable, and it is exact:
//   - UB is the objective of a feasible N-key set (the best of the E-optimal keys within the
//     segment bound, greedy's and uniform's, then improved by moving single keys between their
//     neighbours), slightly enlarged against rounding.
//   - Columns b are processed in order, so when C(a, b) is summed the best paths ending at a,
//     D[a][k], are final. Within a column the starts a go from b - 1 down, so D[b][k] only falls.
//     Segment (a, b) can matter only if for some k it improves D[b][k] and keeps the path within
//     UB: C(a, b) < min(D[b][k], UB) - D[a][k - 1]. The largest of these over k is its room; once
//     a partial sum of C(a, b) exceeds the room, the segment is dropped (infinite): it improves
//     no path, or only paths above UB. By induction over the keys of any solution of cost <= UB,
//     the optimum (<= UB) survives, and the tie rule keeps the same keys as a plain DP.
//   - The frames of a segment are summed coarse to fine (offsets 8, 4, 12, 2, 6, ... of the
//     segment), so that the large errors in its middle push a hopeless long segment over the
//     limit after a few poses. The sum is the same set of terms in a fixed order, so a segment's
//     cost does not depend on when or by which thread it is computed.
//   - With linear interpolation most hopeless segments are dropped without posing any frame:
//     the frame costs of the last segment posed from the same start bound its costs from below
//     (slack_bound.h).
// The segment costs of a block of starts are computed in parallel (the workers take one start at
// a time; a segment's cost does not depend on who computes it); the DP update is serial, so the
// result does not depend on the threads.

#include <fmt/format.h>
#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "core/thread_pool.h"
#include "keypose/kinematics.h"
#include "keypose/select_extra.h"
#include "kinematics/fk_kernels.h"
#include "reconstruct/segment_interpolator.h"
#include "select/common/key_path.h"
#include "select/common/slack_bound.h"

namespace keypose {

using detail::fk_lanes_scratch_size;
using detail::forward_kinematics_wide_lanes;
using detail::forward_kinematics_wide_lanes_linear;
using detail::kFkWideLanes;
using detail::SegmentInterpolator;
using detail::SlackBound;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The cost of each lane of forward_kinematics_wide_lanes' output: the summed distance of its
// joints to the original frame's, joints in order. original[l] holds lane l's original joint
// positions. Vectorised across the lanes (this file is built with -fno-math-errno so that the
// square roots can be: their arguments are never negative); each lane runs the same operations,
// so its cost does not depend on the other lanes.
KEYPOSE_LANES_CLONES
void lane_costs(std::span<const double> posed, const std::array<const Vec3*, kFkWideLanes>& original,
                std::size_t joints, std::array<double, kFkWideLanes>& costs) noexcept {
  constexpr std::size_t L = kFkWideLanes;
  std::array<double, L> sum{};
  for (std::size_t j = 0; j < joints; ++j) {
    const double* p = posed.data() + j * 3 * L;
    for (std::size_t l = 0; l < L; ++l) {
      const Vec3& o = original[l][j];
      const double dx = p[l] - o.x;
      const double dy = p[L + l] - o.y;
      const double dz = p[2 * L + l] - o.z;
      sum[l] += std::sqrt(dx * dx + dy * dy + dz * dz);
    }
  }
  costs = sum;
}

// Segment costs of one motion: the original poses once, then any (a, b) posed on demand.
class PositionSegmentCost {
 public:
  PositionSegmentCost(const Motion& motion, const ReconstructOptions& options)
      : motion_(motion),
        options_(options),
        channels_(motion.channels()),
        joints_(motion.skeleton.joints.size()),
        points_(fk_point_count(motion.skeleton)),
        linear_(options.interpolation == Interpolation::kLinear) {
    // The callers checked the motion (check_motion): this cannot fail.
    [[maybe_unused]] const auto posed = world_positions(motion, original_);
    assert(posed);
  }

  // Per-thread buffers, so that operator() allocates nothing.
  struct Scratch {
    std::vector<double> frames;  // kFkWideLanes rows of channels (not linear)
    std::array<const double*, kFkWideLanes> rows{};
    std::vector<double> changes;           // linear: each channel's change from a to b
    std::array<double, kFkWideLanes> t{};  // linear: each lane's place in the segment
    std::array<std::size_t, kFkWideLanes> offsets{};
    std::vector<double> out;  // the wide kernels' output
    std::vector<double> rotations;
    std::optional<SegmentInterpolator> segment;  // the frames reconstruct() would rebuild
    std::vector<double> slopes;                  // linear_slopes of a segment
    std::size_t posed = 0;                       // frames posed so far (statistics)
    std::size_t bounded = 0;                     // segments dropped by the slack bound unposed
  };

  // Where operator() writes the cost of each frame it poses, in posing order (at most capacity).
  struct FrameCosts {
    std::uint32_t* offsets = nullptr;
    double* costs = nullptr;
    std::size_t capacity = 0;
    std::size_t count = 0;
  };

  [[nodiscard]] Scratch make_scratch() const {
    Scratch s;
    s.frames.assign(kFkWideLanes * channels_, 0.0);
    for (std::size_t l = 0; l < kFkWideLanes; ++l) s.rows[l] = s.frames.data() + l * channels_;
    s.out.assign(joints_ * 3 * kFkWideLanes, 0.0);
    s.rotations.assign(fk_lanes_scratch_size(motion_.skeleton, kFkWideLanes), 0.0);
    s.segment.emplace(motion_, options_);
    s.changes.assign(channels_, 0.0);
    s.slopes.assign(channels_, 0.0);
    return s;
  }

  // C(a, b) for a < b, or kInf as soon as a partial sum exceeds limit (then the true cost
  // exceeds it too: every term is >= 0).
  // With record, the cost of every frame posed is written there as well.
  double operator()(std::size_t a, std::size_t b, double limit, Scratch& s,
                    FrameCosts* record = nullptr) const {
    const std::size_t len = b - a;
    if (record != nullptr) record->count = 0;
    if (len < 2) return 0.0;
    s.segment->set_segment(a, b);
    // Linear interpolation: the kernel builds each lane's channels from the change and t.
    if (linear_) {
      [[maybe_unused]] const bool linear = s.segment->linear_changes(s.changes);
      assert(linear);
    }
    std::size_t top = 1;
    while (top < len) top *= 2;
    double sum = 0.0;
    std::size_t lanes = 0;
    // Coarse to fine: at step h, the odd multiples of h; every offset 1..len-1 exactly once,
    // posed kFkWideLanes at a time and added in that order.
    for (std::size_t h = top / 2; h >= 1; h /= 2) {
      for (std::size_t o = h; o < len; o += 2 * h) {
        if (linear_) {
          s.t[lanes] = static_cast<double>(o) / static_cast<double>(len);  // frame()'s t
        } else {
          s.segment->frame(o, std::span<double>(s.frames.data() + lanes * channels_, channels_));
        }
        s.offsets[lanes++] = o;
        if (lanes == kFkWideLanes) {
          sum += pose_lanes(a, lanes, s, limit - sum, record);
          lanes = 0;
          if (sum > limit) return kInf;
        }
      }
    }
    if (lanes > 0) sum += pose_lanes(a, lanes, s, limit - sum, record);
    return sum > limit ? kInf : sum;
  }

  [[nodiscard]] std::size_t joints() const noexcept { return joints_; }
  [[nodiscard]] const ReconstructOptions& reconstruct_options() const noexcept { return options_; }

  // The slopes of segment (a, b) into s.slopes (only for a linear reconstruction, see
  // SlackBound).
  void segment_slopes(std::size_t a, std::size_t b, Scratch& s) const {
    s.segment->set_segment(a, b);
    [[maybe_unused]] const bool linear = s.segment->linear_slopes(s.slopes);
    assert(linear);
  }

 private:
  // Poses the first `lanes` lanes together and returns the sum of their costs, in lane order
  // (stopping once it exceeds limit: the caller then drops the segment).
  double pose_lanes(std::size_t a, std::size_t lanes, Scratch& s, double limit, FrameCosts* record) const {
    if (linear_) {
      forward_kinematics_wide_lanes_linear(motion_.skeleton, motion_.frame(a), s.changes,
                                           std::span<const double>(s.t.data(), lanes), s.out, s.rotations);
    } else {
      forward_kinematics_wide_lanes(motion_.skeleton, std::span<const double* const>(s.rows.data(), lanes),
                                    s.out, s.rotations);
    }
    s.posed += lanes;
    // Lanes beyond `lanes` repeat the last frame (the kernel's rule), and are left out below.
    std::array<const Vec3*, kFkWideLanes> original{};
    for (std::size_t l = 0; l < kFkWideLanes; ++l)
      original[l] = &original_[(a + s.offsets[std::min(l, lanes - 1)]) * points_];
    std::array<double, kFkWideLanes> costs{};
    lane_costs(s.out, original, joints_, costs);
    double sum = 0.0;
    for (std::size_t l = 0; l < lanes; ++l) {
      const double cost = costs[l];
      sum += cost;
      if (record != nullptr && record->count < record->capacity) {
        record->offsets[record->count] = static_cast<std::uint32_t>(s.offsets[l]);
        record->costs[record->count++] = cost;
      }
      if (sum > limit) break;
    }
    return sum;
  }

  const Motion& motion_;
  ReconstructOptions options_;
  std::size_t channels_;
  std::size_t joints_;
  std::size_t points_;
  bool linear_;  // linear interpolation (unwrapped or not): frames posed from key a and the changes
  std::vector<Vec3> original_;
};

double objective_of(const PositionSegmentCost& cost, std::span<const std::size_t> keys,
                    PositionSegmentCost::Scratch& s) {
  // Summed along the keys in the order the DP adds them, so the DP reproduces this value.
  double total = 0.0;
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) total += cost(keys[k], keys[k + 1], kInf, s);
  return total;
}

std::size_t longest_segment(std::span<const std::size_t> keys) {
  std::size_t longest = 0;
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) longest = std::max(longest, keys[k + 1] - keys[k]);
  return longest;
}

// Coordinate descent on the keys: each interior key that is not pinned moves to the frame between
// its neighbours that minimises its two segments, pass after pass until none moves (at most 8
// passes). A pinned row is always one of the keys, so no move can make a segment span it.
// With stop, it returns early once *stop is set (the caller then discards the keys).
void refine_keys(const PositionSegmentCost& cost, std::vector<std::size_t>& keys, std::size_t cap,
                 std::span<const std::size_t> pinned, PositionSegmentCost::Scratch& s,
                 const std::atomic<bool>* stop = nullptr) {
  if (keys.size() < 3) return;
  std::vector<double> seg(keys.size() - 1);
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) seg[k] = cost(keys[k], keys[k + 1], kInf, s);
  for (int pass = 0; pass < 8; ++pass) {
    bool moved = false;
    for (std::size_t k = 1; k + 1 < keys.size(); ++k) {
      if (stop != nullptr && stop->load(std::memory_order_relaxed)) return;
      if (std::binary_search(pinned.begin(), pinned.end(), keys[k])) continue;  // a pin stays
      const std::size_t p = keys[k - 1];
      const std::size_t q = keys[k + 1];
      double best = seg[k - 1] + seg[k];
      std::size_t best_x = keys[k];
      double best_left = seg[k - 1];
      double best_right = seg[k];
      for (std::size_t x = std::max(p + 1, q - std::min(q, cap)); x < q && x - p <= cap; ++x) {
        if (x == keys[k]) continue;
        const double left = cost(p, x, best, s);
        if (left == kInf) continue;
        const double right = cost(x, q, best - left, s);
        if (right == kInf || left + right >= best) continue;
        best = left + right;
        best_x = x;
        best_left = left;
        best_right = right;
      }
      if (best_x != keys[k]) {
        keys[k] = best_x;
        seg[k - 1] = best_left;
        seg[k] = best_right;
        moved = true;
      }
    }
    if (!moved) break;
  }
}

// The shortest path of nk - 1 segments of at most cap frames from row 0 to row n - 1, every
// segment starting at or after pin_before of its end, dropping the segments no path costing at
// most limit_total can use (the comment at the top of this file). total is kInf when no path
// costs at most limit_total.
struct PathSearch {
  double total = kInf;
  std::vector<std::size_t> keys;
  std::size_t posed = 0;    // frames posed
  std::size_t bounded = 0;  // segments dropped unposed by the slack bound
};

PathSearch search_keys(const Motion& motion, const PositionSegmentCost& cost, std::size_t nk, std::size_t cap,
                       std::span<const std::size_t> pin_before, double limit_total,
                       detail::ThreadPool& pool) {
  const std::size_t n = motion.frames;
  std::vector<double> best(n * nk, kInf);      // best[j * nk + k]: k + 1 keys, the last at j
  std::vector<std::uint32_t> from(n * nk, 0);  // the key before j on that path
  best[0] = 0.0;
  std::vector<double> column(n, kInf);  // C(a, b) of the current column b

  std::vector<PositionSegmentCost::Scratch> scratch;
  for (std::size_t t = 0; t < pool.size(); ++t) scratch.push_back(cost.make_scratch());

  // Column bounds of the DP (as in optimal.cpp): k + 1 keys end at j.
  auto k_range = [&](std::size_t j, std::size_t& lo, std::size_t& hi) {
    hi = std::min(nk - 1, j);
    const std::size_t after = n - 1 - j;
    lo = (nk - 1 > after) ? nk - 1 - after : 1;
  };

  // The room of segment (a, b): the largest cost it may have and still matter. For k + 1 keys at
  // b it must improve the best path found so far, best[b][k] (the starts a are processed from b
  // down, so these only fall), and keep the path within UB (every later segment costs >= 0):
  // C(a, b) < min(best[b][k], UB) - best[a][k - 1]. The room is the largest of these over k;
  // best[b][k] is enlarged by 1e-9 so that a segment left out could not have won even by
  // rounding (its sum would exceed best[b][k] in floating point too).
  auto room_of = [&](std::size_t a, std::size_t b) {
    std::size_t k_lo = 0;
    std::size_t k_hi = 0;
    k_range(b, k_lo, k_hi);
    const double* ba = &best[a * nk];
    const double* bb = &best[b * nk];
    double room = -kInf;
    for (std::size_t k = k_lo; k <= std::min(k_hi, a + 1); ++k) {
      if (ba[k - 1] == kInf) continue;
      room = std::max(room, std::min(bb[k] + 1e-9 * bb[k], limit_total) - ba[k - 1]);
    }
    return room;
  };

  // Dropping segments without posing them (SlackBound): per start a, the frame costs of the last
  // segment (a, r) posed, its slopes, and r (0: none yet). A segment is posed until its sum
  // exceeds kRecordMargin times its room, not just the room, so that the recorded costs still
  // exceed the room after the slack of later ends b is taken off. Exact: a segment is dropped
  // this way only when its cost exceeds the room, when the plain test would drop it too; the
  // result is the same, only the work differs.
  constexpr double kRecordMargin = 3.0;
  constexpr std::size_t kRecordedFrames = 512;
  const SlackBound slack(motion, cost.reconstruct_options());
  const bool bound_segments = slack.applies();
  const std::size_t channels = motion.channels();
  const std::size_t recorded = bound_segments ? std::min(cap, kRecordedFrames) : 0;
  std::vector<std::uint32_t> record_end(bound_segments ? n : 0, 0);
  std::vector<std::size_t> record_count(bound_segments ? n : 0, 0);
  std::vector<std::uint32_t> record_offsets(n * recorded);
  std::vector<double> record_costs(n * recorded);
  std::vector<double> record_slopes(bound_segments ? n * channels : 0);

  // C(a, b) when it may improve a path of column b within UB, else kInf.
  auto segment_cost = [&](std::size_t a, std::size_t b, PositionSegmentCost::Scratch& s) {
    const double room = room_of(a, b);
    if (!(room >= 0.0)) return kInf;
    if (!bound_segments) return cost(a, b, room, s);
    const std::span<double> slopes(&record_slopes[a * channels], channels);
    cost.segment_slopes(a, b, s);  // for the bound, and recorded below if (a, b) is posed
    if (record_end[a] != 0) {
      const double rate = slack.rate(s.slopes, slopes);
      const double drop_above = room * (1.0 + 1e-9);
      double lower = 0.0;
      const std::size_t first = a * recorded;
      for (std::size_t i = first; i < first + record_count[a]; ++i) {
        lower += slack.frame_lower_bound(record_costs[i], record_offsets[i], rate);
        if (lower > drop_above) {
          ++s.bounded;
          return kInf;
        }
      }
    }
    PositionSegmentCost::FrameCosts record{&record_offsets[a * recorded], &record_costs[a * recorded],
                                           recorded};
    const double c = cost(a, b, kRecordMargin * room, s, &record);
    record_count[a] = record.count;
    record_end[a] = static_cast<std::uint32_t>(b);
    std::copy(s.slopes.begin(), s.slopes.end(), slopes.begin());
    return c > room ? kInf : c;
  };

  // Column b's starts, from b - 1 down, in blocks of kBlock: the costs of a block are computed in
  // parallel against the column's best paths as they stood before the block, then the block
  // updates them serially. The block size is fixed, so the work does not depend on the threads.
  // Starts from b down with <= keep the smallest a among equal costs, as ascending starts with <.
  constexpr std::size_t kBlock = 64;
  auto first_start = [&](std::size_t b, std::size_t k_lo) {
    return std::max({k_lo - 1, b - std::min(b, cap), pin_before[b]});
  };
  // The workers take the starts of a block one at a time (segment costs differ by orders of
  // magnitude); a segment's cost and work do not depend on who computes it.
  std::atomic<std::size_t> next_start{0};
  auto costs_of_block = [&](std::size_t b, std::size_t lo, std::size_t hi, std::size_t worker) {
    for (std::size_t i = next_start.fetch_add(1, std::memory_order_relaxed); i < hi - lo;
         i = next_start.fetch_add(1, std::memory_order_relaxed))
      column[hi - 1 - i] = segment_cost(hi - 1 - i, b, scratch[worker]);
  };
  auto update_block = [&](std::size_t b, std::size_t lo, std::size_t hi) {
    std::size_t k_lo = 0;
    std::size_t k_hi = 0;
    k_range(b, k_lo, k_hi);
    double* bb = &best[b * nk];
    std::uint32_t* fb = &from[b * nk];
    for (std::size_t a = hi; a-- > lo;) {
      const double c = column[a];
      if (c == kInf) continue;
      const double* ba = &best[a * nk];
      const std::size_t kmax = std::min(k_hi, a + 1);
      for (std::size_t k = k_lo; k <= kmax; ++k) {
        const double cand = ba[k - 1] + c;
        if (cand <= bb[k]) {
          bb[k] = cand;
          fb[k] = static_cast<std::uint32_t>(a);
        }
      }
    }
  };
  // Every worker walks the same columns and blocks.
  auto work = [&](std::size_t worker) {
    for (std::size_t b = 1; b < n; ++b) {
      std::size_t k_lo = 0;
      std::size_t k_hi = 0;
      k_range(b, k_lo, k_hi);
      if (k_lo > k_hi) continue;
      const std::size_t lo = first_start(b, k_lo);
      for (std::size_t hi = b; hi > lo;) {
        const std::size_t block_lo = hi - lo > kBlock ? hi - kBlock : lo;
        costs_of_block(b, block_lo, hi, worker);
        pool.sync();
        if (worker == 0) {
          update_block(b, block_lo, hi);
          next_start.store(0, std::memory_order_relaxed);  // the barrier publishes it
        }
        pool.sync();
        hi = block_lo;
      }
    }
  };
  pool.run(work);

  PathSearch result;
  result.total = best[(n - 1) * nk + nk - 1];
  if (result.total < kInf) result.keys = detail::backtrack_keys(from, n, nk);
  for (const auto& s : scratch) {
    result.posed += s.posed;
    result.bounded += s.bounded;
  }
  return result;
}

}  // namespace

Result<double> position_objective(const Motion& motion, std::span<const std::size_t> keys,
                                  const ReconstructOptions& reconstruct) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (motion.frames == 0) return fail(ErrorCode::kInvalidArgument, "", 0, 0, "motion has no frames");
  if (auto ok = check_keys(keys, motion.frames); !ok) return std::unexpected(ok.error());
  const PositionSegmentCost cost(motion, reconstruct);
  auto s = cost.make_scratch();
  return objective_of(cost, keys, s);
}

Result<KeySelection> select_optimal_position(const Motion& motion, std::size_t key_count,
                                             const OptimalPositionOptions& options) {
  const std::size_t n = motion.frames;
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_key_budget(n, key_count); !ok) return std::unexpected(ok.error());
  if (!(options.unit_cm > 0.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unit_cm must be > 0, got {}", options.unit_cm));
  }
  const std::span<const std::size_t> pinned = options.pinned;
  if (auto ok = check_pinned(n, pinned, key_count); !ok) return std::unexpected(ok.error());
  const std::size_t nk = key_count;
  const std::size_t cap = options.max_segment == 0 ? n - 1 : std::min(options.max_segment, n - 1);
  {
    // Segments needed with at most cap frames each, every pin a key: per stretch between
    // consecutive pins (and the ends), ceil(length / cap).
    std::size_t segments = 0;
    std::size_t from_row = 0;
    auto stretch = [&](std::size_t to_row) {
      segments += (to_row - from_row + cap - 1) / cap;
      from_row = to_row;
    };
    for (const std::size_t p : pinned)
      if (p != 0) stretch(p);
    if (from_row != n - 1) stretch(n - 1);
    if (segments > nk - 1) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("{} keys cannot cover {} frames with segments of at most {} frames{}", nk, n,
                              cap, pinned.empty() ? "" : " and the pinned frames as keys"));
    }
  }
  const std::vector<std::size_t> pin_before = detail::pin_before_rows(n, pinned);
  const PositionSegmentCost cost(motion, options.reconstruct);
  auto main_scratch = cost.make_scratch();
  // One pool for the start bound and the search; tiny inputs get none (16 frames a worker).
  detail::ThreadPool pool(
      std::clamp<std::size_t>(detail::resolve_threads(options.threads), 1, std::max<std::size_t>(n / 16, 1)));

  // The start bound: the best of a few feasible key sets of exactly nk keys (the E-optimal
  // keys among segments of at most cap frames, greedy's, uniform's), improved by moving single
  // keys between their neighbours while that lowers the objective (refine_keys: a local search;
  // the bound only has to be feasible, not optimal, and a tighter one prunes more).
  // On long clips the E-optimal program costs as much as the refinement, so with more than one
  // thread it runs on a second one while the better of greedy's and uniform's keys is refined
  // speculatively; that refinement is stopped and discarded when the E-optimal keys turn out
  // better. Either way the bound, and the frames counted as posed, are those of refining the
  // best of the three, for any thread count.
  double ub = kInf;
  // Enlarged so that rounding can never drop a segment of a solution costing exactly ub.
  auto enlarged = [](double bound) { return bound + 1e-9 * bound + 1e-300; };
  {
    std::vector<std::size_t> other;  // the better of greedy's and uniform's keys within cap
    double other_cost = kInf;
    {
      std::vector<std::vector<std::size_t>> candidates;
      if (auto g = select_greedy(motion, nk, pinned)) candidates.push_back(g->keys);
      // Uniform keys (gaps ceil((n-1)/(nk-1)) at most) always meet the segment bound, but hold
      // no pins; with pins a bound may leave no candidate but the E-optimal one.
      if (pinned.empty()) {
        if (auto u = select_uniform(n, nk)) candidates.push_back(u->keys);
      }
      for (const auto& keys : candidates) {
        if (longest_segment(keys) > cap) continue;
        const double c = objective_of(cost, keys, main_scratch);
        if (c < other_cost) {
          other_cost = c;
          other = keys;
        }
      }
    }
    std::optional<detail::EOptimalPath> e_path;
    double e_cost = kInf;
    auto e_scratch = cost.make_scratch();
    std::atomic<bool> e_wins{false};
    std::exception_ptr e_failure;  // an allocation failure on the second thread, rethrown here
    // The E-optimal keys win ties, as the first candidate.
    auto find_e_path = [&] {
      try {
        e_path = detail::e_optimal_path(motion, nk, pinned, cap);
        if (e_path) e_cost = objective_of(cost, e_path->keys, e_scratch);
      } catch (...) {
        e_failure = std::current_exception();
      }
      if (e_cost <= other_cost && e_cost < kInf) e_wins.store(true, std::memory_order_relaxed);
    };
    std::vector<std::size_t> refined = other;
    auto speculative = cost.make_scratch();
    if (pool.size() > 1 && !other.empty()) {
      pool.run([&](std::size_t worker) {
        if (worker == 0) refine_keys(cost, refined, cap, pinned, speculative, &e_wins);
        if (worker == 1) find_e_path();
      });
    } else {
      find_e_path();
      if (!e_wins.load(std::memory_order_relaxed) && !other.empty())
        refine_keys(cost, refined, cap, pinned, speculative);
    }
    if (e_failure) std::rethrow_exception(e_failure);
    main_scratch.posed += e_scratch.posed;
    if (e_wins.load(std::memory_order_relaxed)) {
      ub = e_cost;
      refine_keys(cost, e_path->keys, cap, pinned, main_scratch);
      ub = std::min(ub, objective_of(cost, e_path->keys, main_scratch));
    } else if (!other.empty()) {
      main_scratch.posed += speculative.posed;
      ub = std::min(other_cost, objective_of(cost, refined, main_scratch));
    }
  }
  const double limit_total = enlarged(ub);

  const PathSearch found = search_keys(motion, cost, nk, cap, pin_before, limit_total, pool);

  const double total = found.total;
  if (total == kInf) {
    // Cannot happen: the keys that gave ub survive the pruning. Kept as a loud failure.
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                "optimal position search lost every solution (internal error)");
  }
  KeySelection sel;
  sel.method = "optimal";
  sel.keys = found.keys;
  const std::size_t posed = main_scratch.posed + found.posed;
  const double per_cm = options.unit_cm / (static_cast<double>(n) *
                                           static_cast<double>(std::max<std::size_t>(cost.joints(), 1)));
  sel.params = {
      {"keys", static_cast<double>(nk)},
      {"position_mean_cm", total * per_cm},
  };
  // No start bound when no candidate held the pins within max_segment: nothing was pruned.
  if (ub < kInf) sel.params.emplace_back("upper_bound_cm", ub * per_cm);
  sel.params.emplace_back("posed_frames", static_cast<double>(posed));
  if (SlackBound::applies_to(options.reconstruct))
    sel.params.emplace_back("bounded_segments", static_cast<double>(found.bounded));
  sel.params.emplace_back("longest_segment", static_cast<double>(longest_segment(sel.keys)));
  if (options.max_segment != 0)
    sel.params.emplace_back("max_segment", static_cast<double>(options.max_segment));
  if (!pinned.empty()) sel.params.emplace_back("pinned", static_cast<double>(pinned.size()));
  return sel;
}

}  // namespace keypose
