// The exact error budget: the fewest keys whose reconstruction keeps every joint of every frame
// within max_cm (position after forward kinematics) and/or max_deg (angle between the local
// rotations), and every promise beyond them (contact_promise.h: the contact promise, the promises
// per joint). Each joint gets one position and one angle bound, the tightest of max_cm / max_deg
// and its rules (infinite: none), the standing feet the contact promise's on their contact frames;
// every test below is per joint with its own bound, so the argument is the same as for one bound.
// docs/algorithms.md, "optimal --max-error", has the argument; in short:
//
// Every frame between keys a < b is rebuilt from those two keys only (reconstruct.h; cubic
// tangents come from the original motion), so a key set meets the bounds iff each of its segments
// does: segment (a, b) is feasible iff every frame strictly between meets them (b = a + 1 always
// is). The fewest keys are a shortest path from frame 0 to frame n - 1 over feasible segments:
// breadth-first layers, layer k = the frames whose fewest-key path has k + 1 keys. Every path of
// the fewest keys goes through layers 0, 1, 2, ... in order, so the least summed position error
// among them is a second dynamic program over the feasible segments between consecutive layers.
//
// Each layer k is extended in three phases; a segment (a, b) matters only for a in layer k and b in
// no earlier layer.
//   A. For each start a, in parallel: the exact cut-off, then a screen of what it leaves.
//      Cut-off: some channels are rebuilt linearly in the frame and bound an error from below: a
//      root joint's position channels are its world position (linear and slerp rebuild them
//      linearly), and under linear interpolation the middle Euler angle of a joint whose values
//      stay in [-90, 90] bounds its angle error (the angle between two rotations is at least the
//      difference of their middle angles). For such a channel x, frame i = a + s of (a, b) is
//      rebuilt as x_a + s v with v = (x_b - x_a) / (b - a), and is within the bound only if v lies
//      in [(x_i - x_a - eps) / s, (x_i - x_a + eps) / s]. The intersection of these intervals over
//      the frames between a and b only shrinks as b grows: once it is empty no b' >= b is feasible
//      and the scan from a stops; while it is not, a b whose v lies outside it is rejected without
//      rebuilding a frame. eps carries a margin of 1e-9, so rounding never rejects a feasible
//      segment. Screen: every segment left is rebuilt and judged at one frame (the last frame
//      that broke a bound from this a, the witness, when it lies inside, else the middle), four
//      segments posed in one forward_kinematics_lanes call; one frame that breaks a bound makes
//      the segment infeasible.
//   B. For each end b, in parallel: the starts in increasing order of their path cost. A start
//      whose cost is no less than the best path to b found so far cannot improve it (segment
//      costs are >= 0), and neither can the later ones; a segment is judged on all its frames
//      (witness first, then coarse to fine: offsets L/2, L/4, 3L/4, ..., four posed at a time),
//      and left as soon as a frame breaks a bound or its partial cost reaches the best so far.
//   C. Serially, in frame order: the ends reached form layer k + 1.
// Each task of A and B depends only on the layer before, so the keys (and the work counters) do
// not depend on the threads.

#include "exact_budget.h"

#include "metrics/contact_promise.h"

#include <fmt/format.h>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "core/thread_pool.h"
#include "keypose/kinematics.h"
#include "kinematics/fk_kernels.h"
#include "metrics/lane_distance.h"
#include "reconstruct/segment_interpolator.h"
#include "select/common/key_path.h"

namespace keypose::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kUnreached = std::numeric_limits<std::size_t>::max();
constexpr std::size_t L = kFkLanes;
// Relative and absolute margin on the cut-off's bounds: far above the rounding of the few
// operations between a channel value and the error it bounds, far below any real error.
constexpr double kMargin = 1e-9;

// A channel rebuilt linearly between two keys whose deviation from the original is a lower
// bound of an error that the budget bounds by eps (in the channel's unit).
struct LinearChannel {
  std::size_t column;
  double eps;
};

// Offsets 1 .. len - 1 of a segment, each once: `first` (when 0 < first < len), then coarse to
// fine (the odd multiples of h for h = top / 2, top / 4, ..., 1, top the power of two >= len).
class Offsets {
 public:
  Offsets(std::size_t len, std::size_t first) : len_(len), first_(first < len ? first : 0) {
    std::size_t top = 1;
    while (top < len) top *= 2;
    h_ = top / 2;
    o_ = h_;
  }
  bool next(std::size_t& out) {
    if (first_ != 0 && !first_done_) {
      first_done_ = true;
      out = first_;
      return true;
    }
    while (h_ >= 1) {
      if (o_ < len_) {
        const std::size_t o = o_;
        o_ += 2 * h_;
        if (o == first_) continue;
        out = o;
        return true;
      }
      h_ /= 2;
      o_ = h_;
    }
    return false;
  }

 private:
  std::size_t len_;
  std::size_t first_;
  bool first_done_ = false;
  std::size_t h_ = 0;
  std::size_t o_ = 0;
};

// The motion, its poses and the bounds; shared read-only by the workers.
class Budget {
 public:
  Budget(const Motion& motion, const ExactBudgetOptions& options)
      : m_(motion),
        o_(options),
        n_(motion.frames),
        nj_(motion.skeleton.joints.size()),
        channels_(motion.channels()),
        pin_after_(pin_after_rows(motion.frames, options.pinned)) {
    // The original poses, kFkLanes frames at a time from frame 0, as position_error poses them.
    const std::size_t block = nj_ * 3 * L;
    orig_pose_.assign(((n_ + L - 1) / L) * block, 0.0);
    std::vector<double> scratch(fk_lanes_scratch_size(m_.skeleton));
    std::array<const double*, L> rows{};
    for (std::size_t f0 = 0; f0 < n_; f0 += L) {
      const std::size_t lanes = std::min(L, n_ - f0);
      for (std::size_t l = 0; l < lanes; ++l) rows[l] = m_.frame(f0 + l).data();
      forward_kinematics_lanes(m_.skeleton, std::span(rows.data(), lanes),
                               std::span(orig_pose_).subspan((f0 / L) * block, block), scratch);
    }
    // The bound of every joint: max_cm / max_deg for all, tightened by the promises per joint
    // (the tightest wins); infinity where nothing binds it.
    pos_bound_.assign(nj_, o_.max_cm > 0.0 ? o_.max_cm : kInf);
    deg_bound_.assign(nj_, o_.max_deg > 0.0 ? o_.max_deg : kInf);
    contact_ = o_.contact != nullptr && o_.contact->active() ? o_.contact : nullptr;
    if (contact_ != nullptr && contact_->has_joint_rules()) {
      for (std::size_t j = 0; j < nj_; ++j) {
        if (contact_->joint_cm[j] > 0.0) pos_bound_[j] = std::min(pos_bound_[j], contact_->joint_cm[j]);
        if (contact_->joint_deg[j] > 0.0) deg_bound_[j] = std::min(deg_bound_[j], contact_->joint_deg[j]);
      }
    }
    for (std::size_t j = 0; j < nj_; ++j) {
      const Joint& joint = m_.skeleton.joints[j];
      const bool rotates = std::any_of(joint.channels.begin(), joint.channels.end(),
                                       [](ChannelType c) { return is_rotation(c); });
      if (rotates && deg_bound_[j] < kInf) angle_joints_.push_back(j);
    }
    check_positions_ = std::any_of(pos_bound_.begin(), pos_bound_.end(), [](double b) { return b < kInf; }) ||
                       (contact_ != nullptr && contact_->has_contact());
    if (!angle_joints_.empty()) {
      orig_rot_.resize(n_ * nj_);
      for (std::size_t f = 0; f < n_; ++f) {
        for (const std::size_t j : angle_joints_)
          orig_rot_[f * nj_ + j] = joint_rotation(m_.skeleton.joints[j], m_.frame(f));
      }
    }
    find_linear_channels();
    if (o_.reconstruct.interpolation == Interpolation::kCubic) {
      // Cubic rebuilds a root's position channels by Hermite: no cut-off, but a cheap test.
      for (std::size_t j = 0; j < nj_; ++j) {
        const Joint& joint = m_.skeleton.joints[j];
        if (joint.parent >= 0 || !(pos_bound_[j] < kInf)) continue;
        for (std::size_t k = 0; k < joint.channels.size(); ++k) {
          if (is_rotation(joint.channels[k])) continue;
          hermite_cols_.push_back(joint.first_channel + k);
          hermite_eps_.push_back(position_eps(j));
        }
      }
      hermite_tangent_.resize(n_ * hermite_cols_.size());
      for (std::size_t f = 0; f < n_; ++f) {
        for (std::size_t c = 0; c < hermite_cols_.size(); ++c)
          hermite_tangent_[f * hermite_cols_.size() + c] = detail::channel_tangent(m_, hermite_cols_[c], f);
      }
    }
  }

  // Per-worker buffers, so that a scan allocates nothing.
  struct Scratch {
    std::optional<SegmentInterpolator> segment;
    std::array<std::optional<SegmentInterpolator>, L> lane_segments;  // phase A: one per lane
    std::array<std::size_t, L> pending{};                             // phase A: ends waiting to be screened
    std::size_t pending_count = 0;
    std::vector<double> frames;  // kFkLanes rows of channels
    std::array<const double*, L> rows{};
    std::array<std::size_t, L> offsets{};
    std::vector<double> out;       // forward_kinematics_lanes output
    std::vector<double> fk;        // its scratch
    std::vector<double> frame_cm;  // per offset: the frame's summed position error, cm
    std::vector<double> lo, hi;    // per linear channel: the cut-off interval of v
    double limit = kInf;           // feasible(): the summed error beyond which a segment is of no use
    double partial = 0.0;          // pose_frames(): the summed error so far
    std::size_t witness = 0;       // frame that broke the bound last (0: none)
    std::size_t witness_joint = 0;
    std::size_t tested = 0;    // segments whose frames were rebuilt
    std::size_t posed = 0;     // frames rebuilt and checked
    std::size_t screened = 0;  // phase A: segments screened at one frame
  };

  [[nodiscard]] Scratch make_scratch() const {
    Scratch s;
    s.segment.emplace(m_, o_.reconstruct);
    for (auto& segment : s.lane_segments) segment.emplace(m_, o_.reconstruct);
    s.frames.assign(L * channels_, 0.0);
    for (std::size_t l = 0; l < L; ++l) s.rows[l] = s.frames.data() + l * channels_;
    s.out.assign(nj_ * 3 * L, 0.0);
    s.fk.assign(fk_lanes_scratch_size(m_.skeleton), 0.0);
    s.frame_cm.assign(n_, 0.0);
    s.lo.assign(linear_.size(), 0.0);
    s.hi.assign(linear_.size(), 0.0);
    return s;
  }

  // Phase A of a layer, for a start a: ok[b - a] for a < b < the returned end, whether (a, b)
  // can still be feasible and b was not reached in a layer before a's (reached[b] > layer). The
  // end is the b at which the cut-off interval became empty (no segment from a reaches it or
  // beyond), else one past the next pinned row (n without pins). The ends the cut-off leaves are screened at
  // one frame each (screen()).
  std::size_t scan_cutoff(std::size_t a, std::size_t layer, const std::vector<std::size_t>& reached,
                          Scratch& s, std::vector<char>& ok) const {
    const auto xa = m_.frame(a);
    std::fill(s.lo.begin(), s.lo.end(), -kInf);
    std::fill(s.hi.begin(), s.hi.end(), kInf);
    s.witness = 0;
    s.witness_joint = angle_joints_.empty() ? 0 : angle_joints_.front();
    s.pending_count = 0;
    ok.assign(1, 0);
    // No segment from a reaches past the next pinned row (or the last frame).
    const std::size_t last = pin_after_[a];
    std::size_t end = last + 1;
    for (std::size_t b = a + 1; b <= last; ++b) {
      if (b >= a + 2) {
        // Frame b - 1 is now strictly inside every segment (a, b' >= b).
        const auto xi = m_.frame(b - 1);
        const auto steps = static_cast<double>(b - 1 - a);
        bool empty = false;
        for (std::size_t c = 0; c < linear_.size() && !empty; ++c) {
          const double e = xi[linear_[c].column] - xa[linear_[c].column];
          s.lo[c] = std::max(s.lo[c], (e - linear_[c].eps) / steps);
          s.hi[c] = std::min(s.hi[c], (e + linear_[c].eps) / steps);
          empty = s.lo[c] > s.hi[c];
        }
        if (empty) {
          end = b;
          break;
        }
      }
      const bool candidate = reached[b] > layer && within_cutoff(a, b, s) && hermite_within(a, b, s);
      ok.push_back(candidate ? 1 : 0);
      if (!candidate || b == a + 1) continue;
      s.pending[s.pending_count++] = b;
      if (s.pending_count == L) screen(a, s, ok);
    }
    if (s.pending_count > 0) screen(a, s, ok);
    return end;
  }

  // Phase A: the pending segments (a, b) tested at one frame each, the witness when it lies
  // inside, else the middle: positions of all of them posed together (kFkLanes segments in one
  // forward_kinematics_lanes call), then angles. A segment that breaks a bound there is not
  // feasible (ok = 0); its frame becomes the witness for the next ones.
  void screen(std::size_t a, Scratch& s, std::vector<char>& ok) const {
    const std::size_t count = s.pending_count;
    s.pending_count = 0;
    std::array<std::size_t, L> frame{};
    for (std::size_t q = 0; q < count; ++q) {
      const std::size_t b = s.pending[q];
      frame[q] = s.witness > a && s.witness < b ? s.witness : a + (b - a) / 2;
      s.lane_segments[q]->set_segment(a, b);
      s.lane_segments[q]->frame(frame[q] - a, std::span<double>(s.frames.data() + q * channels_, channels_));
    }
    s.screened += count;
    std::size_t witness = s.witness;
    if (check_positions_) {
      forward_kinematics_lanes(m_.skeleton, std::span<const double* const>(s.rows.data(), count), s.out,
                               s.fk);
      const std::size_t block = nj_ * 3 * L;
      for (std::size_t q = 0; q < count; ++q) {
        const std::size_t f = frame[q];
        const std::span<const double> orig(orig_pose_.data() + (f / L) * block, block);
        if (!positions_within(f, orig, q, s)) {
          ok[s.pending[q] - a] = 0;
          witness = f;
        }
      }
    }
    if (!angle_joints_.empty()) {
      for (std::size_t q = 0; q < count; ++q) {
        if (ok[s.pending[q] - a] == 0) continue;
        const std::span<const double> row(s.frames.data() + q * channels_, channels_);
        const std::size_t f = frame[q];
        if (!angles_within(f, row, s)) {
          ok[s.pending[q] - a] = 0;
          witness = f;
        }
      }
    }
    s.witness = witness;
  }

  // The angle bound on frame f rebuilt as row, the witness joint first (a joint that breaks it
  // becomes the witness joint).
  bool angles_within(std::size_t f, std::span<const double> row, Scratch& s) const {
    if (angle_joints_.empty()) return true;
    const auto within = [&](std::size_t j) {
      return !(angle_between_deg(orig_rot_[f * nj_ + j], joint_rotation(m_.skeleton.joints[j], row)) >
               deg_bound_[j]);
    };
    if (!within(s.witness_joint)) return false;
    for (const std::size_t j : angle_joints_) {
      if (j == s.witness_joint || within(j)) continue;
      s.witness_joint = j;
      return false;
    }
    return true;
  }

  // Phase B of a layer, for an end b: the best segment into b from the starts of the layer,
  // taken in increasing order of their path cost (`order`: indices into starts). A start whose
  // cost is no less than the best found so far cannot improve it (segment costs are >= 0), so it
  // and every later one are skipped; a segment whose partial cost already reaches the best is
  // left early. best: cost of the path to b (kInf: b is not reached from this layer), from: its
  // start.
  void best_edge(std::size_t b, std::span<const std::size_t> order, std::span<const std::size_t> starts,
                 std::span<const double> cost, std::span<const std::size_t> ends,
                 std::span<const std::vector<char>> ok, Scratch& s, double& best, std::size_t& from) const {
    best = kInf;
    s.witness = 0;
    s.witness_joint = angle_joints_.empty() ? 0 : angle_joints_.front();
    for (const std::size_t i : order) {
      const std::size_t a = starts[i];
      if (!(cost[a] < best)) break;
      if (a >= b || b >= ends[i] || ok[i][b - a] == 0) continue;
      if (b == a + 1) {
        best = cost[a];
        from = a;
        continue;
      }
      double c = 0.0;
      if (feasible(a, b, best - cost[a], s, c) && cost[a] + c < best) {
        best = cost[a] + c;
        from = a;
      }
    }
  }

 private:
  [[nodiscard]] double position_eps(std::size_t joint) const {
    // Per coordinate: |dx| <= distance, and distance * unit_cm > the joint's bound breaks it.
    return pos_bound_[joint] / o_.unit_cm * (1.0 + kMargin);
  }

  // Every joint of frame f, posed in lane `lane` of s.out, within its bound (the contact promise
  // tightening the standing feet's): the position check of the screen and of pose_lanes.
  bool positions_within(std::size_t f, std::span<const double> orig, std::size_t lane,
                        const Scratch& s) const {
    for (std::size_t j = 0; j < nj_; ++j) {
      if (lane_distance(orig, f % L, s.out, lane, j) * o_.unit_cm > pos_bound_[j]) return false;
    }
    return standing_within(f, orig, lane, s);
  }

  // The contact promise on frame f: the feet standing on it within its bound.
  bool standing_within(std::size_t f, std::span<const double> orig, std::size_t lane,
                       const Scratch& s) const {
    if (contact_ == nullptr || !contact_->has_contact()) return true;
    for (const std::size_t j : contact_->standing[f]) {
      if (lane_distance(orig, f % L, s.out, lane, j) * o_.unit_cm > contact_->max_cm) return false;
    }
    return true;
  }

  // Root position channels (position bound; linear and slerp rebuild them linearly) and middle
  // Euler angles that stay in [-90, 90] (angle bound; linear interpolation only).
  void find_linear_channels() {
    const auto largest = [&](std::size_t column) {
      double lo = kInf;
      double hi = -kInf;
      for (std::size_t f = 0; f < n_; ++f) {
        lo = std::min(lo, m_.frame(f)[column]);
        hi = std::max(hi, m_.frame(f)[column]);
      }
      return std::pair{lo, hi};
    };
    const bool linear_positions = o_.reconstruct.interpolation != Interpolation::kCubic;
    if (linear_positions) {
      for (std::size_t j = 0; j < nj_; ++j) {
        const Joint& joint = m_.skeleton.joints[j];
        // A root with a bound: its position channels are its world position.
        if (joint.parent >= 0 || !(pos_bound_[j] < kInf)) continue;
        for (std::size_t k = 0; k < joint.channels.size(); ++k) {
          if (is_rotation(joint.channels[k])) continue;
          const std::size_t column = joint.first_channel + k;
          const auto [lo, hi] = largest(column);
          if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
          linear_.push_back(
              {column, position_eps(j) + kMargin * (1.0 + std::max(std::abs(lo), std::abs(hi)))});
        }
      }
    }
    if (o_.reconstruct.interpolation == Interpolation::kLinear) {
      for (const std::size_t j : angle_joints_) {
        const Joint& joint = m_.skeleton.joints[j];
        std::vector<std::size_t> columns;
        for (std::size_t k = 0; k < joint.channels.size(); ++k) {
          if (is_rotation(joint.channels[k])) columns.push_back(joint.first_channel + k);
        }
        // One channel: the angle itself; three distinct axes: the middle one bounds it.
        std::size_t column = 0;
        if (columns.size() == 1) {
          column = columns[0];
        } else if (columns.size() == 3 && euler_order_of(joint)) {
          column = columns[1];
        } else {
          continue;
        }
        // In [-90, 90] with a range below 180: unwrapping leaves the channel as it is, and the
        // middle angle is its own asin(sin) (docs/algorithms.md).
        const auto [lo, hi] = largest(column);
        if (!(lo >= -90.0 && hi <= 90.0 && hi - lo < 180.0)) continue;
        linear_.push_back({column, deg_bound_[j] * (1.0 + kMargin) + kMargin * 90.0});
      }
    }
  }

  // v of (a, b) inside the cut-off interval of every linear channel: the necessary condition the
  // scan keeps.
  bool within_cutoff(std::size_t a, std::size_t b, const Scratch& s) const {
    const auto xa = m_.frame(a);
    const auto xb = m_.frame(b);
    const auto len = static_cast<double>(b - a);
    for (std::size_t c = 0; c < linear_.size(); ++c) {
      const double v = (xb[linear_[c].column] - xa[linear_[c].column]) / len;
      if (v < s.lo[c] || v > s.hi[c]) return false;
    }
    return true;
  }

  // Cubic: the Hermite curve of each root position channel at the witness and a few coarse
  // offsets. A coordinate off by more than the bound (with a margin) breaks it; a test only, the
  // frames are judged by feasible().
  bool hermite_within(std::size_t a, std::size_t b, Scratch& s) const {
    if (hermite_cols_.empty()) return true;
    const std::size_t len = b - a;
    const auto span = static_cast<double>(len);
    const std::size_t nc = hermite_cols_.size();
    const auto xa = m_.frame(a);
    const auto xb = m_.frame(b);
    Offsets offsets(len, s.witness > a ? s.witness - a : 0);
    std::size_t o = 0;
    for (int tries = 0; tries < 8 && offsets.next(o); ++tries) {
      const double t = static_cast<double>(o) / span;
      const double t2 = t * t;
      const double t3 = t2 * t;
      const double h00 = 2 * t3 - 3 * t2 + 1;
      const double h10 = t3 - 2 * t2 + t;
      const double h01 = -2 * t3 + 3 * t2;
      const double h11 = t3 - t2;
      const auto xi = m_.frame(a + o);
      for (std::size_t c = 0; c < nc; ++c) {
        const std::size_t col = hermite_cols_[c];
        const double r = h00 * xa[col] + h10 * span * hermite_tangent_[a * nc + c] + h01 * xb[col] +
                         h11 * span * hermite_tangent_[b * nc + c];
        const double scale =
            1.0 + std::abs(xa[col]) + std::abs(xb[col]) + std::abs(xi[col]) +
            span * (std::abs(hermite_tangent_[a * nc + c]) + std::abs(hermite_tangent_[b * nc + c]));
        if (std::abs(xi[col] - r) > hermite_eps_[c] + kMargin * scale) {
          s.witness = a + o;
          return false;
        }
      }
    }
    return true;
  }

  // Whether every frame strictly inside (a, b), b >= a + 2, meets the bounds and their summed
  // position error (cm, added in frame order: a function of (a, b) only) stays below limit; if
  // so, cost is that sum. Posing stops early once a partial sum exceeds limit (with a margin, so
  // that rounding in the order of the additions never decides).
  bool feasible(std::size_t a, std::size_t b, double limit, Scratch& s, double& cost) const {
    ++s.tested;
    const std::size_t len = b - a;
    s.segment->set_segment(a, b);
    s.limit = limit * (1.0 + 1e-12);
    // Every promise on every frame: the positions (max_cm, the rules per joint, the contact
    // promise) as the frames are posed, then the angles (max_deg, the rules per joint). The
    // cheaper test first: posing kFkLanes frames costs less than one frame's rotations.
    if (check_positions_ && !pose_frames(a, len, true, s)) return false;
    if (!angle_joints_.empty() && !angle_frames(a, len, s)) return false;
    if (!check_positions_ && !pose_frames(a, len, false, s)) return false;  // the costs only
    double sum = 0.0;
    for (std::size_t o = 1; o < len; ++o) sum += s.frame_cm[o];
    cost = sum;
    return sum < limit;
  }

  // Poses the frames of the current segment and fills s.frame_cm; false at the first frame with
  // a joint beyond max_cm when checking (it becomes the witness), or once the partial sum
  // exceeds s.limit.
  bool pose_frames(std::size_t a, std::size_t len, bool check, Scratch& s) const {
    Offsets offsets(len, s.witness > a ? s.witness - a : 0);
    s.partial = 0.0;
    std::size_t lanes = 0;
    std::size_t o = 0;
    while (offsets.next(o)) {
      s.segment->frame(o, std::span<double>(s.frames.data() + lanes * channels_, channels_));
      s.offsets[lanes++] = o;
      if (lanes == L) {
        if (!pose_lanes(a, lanes, check, s)) return false;
        lanes = 0;
      }
    }
    return lanes == 0 || pose_lanes(a, lanes, check, s);
  }

  bool pose_lanes(std::size_t a, std::size_t lanes, bool check, Scratch& s) const {
    forward_kinematics_lanes(m_.skeleton, std::span<const double* const>(s.rows.data(), lanes), s.out, s.fk);
    s.posed += lanes;
    const std::size_t block = nj_ * 3 * L;
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::size_t f = a + s.offsets[l];
      const std::span<const double> orig(orig_pose_.data() + (f / L) * block, block);
      double sum = 0.0;
      for (std::size_t j = 0; j < nj_; ++j) {
        const double d = lane_distance(orig, f % L, s.out, l, j) * o_.unit_cm;
        if (check && d > pos_bound_[j]) {
          s.witness = f;
          return false;
        }
        sum += d;
      }
      if (check && !standing_within(f, orig, l, s)) {
        s.witness = f;
        return false;
      }
      s.frame_cm[s.offsets[l]] = sum;
      s.partial += sum;
    }
    return !(s.partial > s.limit);
  }

  // The angle bound on every frame of the current segment, the witness frame and joint first.
  bool angle_frames(std::size_t a, std::size_t len, Scratch& s) const {
    Offsets offsets(len, s.witness > a ? s.witness - a : 0);
    const std::span<double> row(s.frames.data(), channels_);
    std::size_t o = 0;
    while (offsets.next(o)) {
      s.segment->frame(o, row);
      if (!angles_within(a + o, row, s)) {
        s.witness = a + o;
        return false;
      }
    }
    return true;
  }

  const Motion& m_;
  ExactBudgetOptions o_;
  std::size_t n_;
  std::size_t nj_;
  std::size_t channels_;
  std::vector<double> orig_pose_;            // forward_kinematics_lanes blocks of frames 4i .. 4i + 3
  std::vector<double> pos_bound_;            // per joint: its position bound, cm (kInf: none)
  std::vector<double> deg_bound_;            // per joint: its angle bound, degrees (kInf: none)
  std::vector<std::size_t> angle_joints_;    // joints with a rotation channel and an angle bound
  bool check_positions_ = false;             // some joint has a position bound, or the contact promise
  const ContactPromise* contact_ = nullptr;  // the promises beyond max_cm / max_deg (active), or null
  std::vector<Quat> orig_rot_;               // frame * joints + joint: joint_rotation of the original
  std::vector<LinearChannel> linear_;
  std::vector<std::size_t> hermite_cols_;  // cubic: root position channels
  std::vector<double> hermite_tangent_;    // cubic: their channel_tangent, frame * cols + col
  std::vector<double> hermite_eps_;        // cubic: per column, its root's bound in units
  std::vector<std::size_t> pin_after_;     // no segment (a, b) spans a pin: b <= pin_after_[a]
};

Result<void> check_options(const Motion& motion, const ExactBudgetOptions& o) {
  if (auto ok = check_motion(motion, "motion"); !ok) return ok;
  if (auto ok = check_frame_count(motion.frames); !ok) return ok;
  const auto bad = [](double v) { return !std::isfinite(v) || v < 0.0; };
  if (bad(o.max_cm)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("max_cm must be >= 0 cm (0: no bound), got {}", o.max_cm));
  }
  if (bad(o.max_deg)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("max_deg must be >= 0 degrees (0: no bound), got {}", o.max_deg));
  }
  const bool contact = o.contact != nullptr && o.contact->active();
  if (o.max_cm == 0.0 && o.max_deg == 0.0 && !contact) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                "an error budget needs max_cm > 0, max_deg > 0, a contact promise or a promise per joint");
  }
  if (contact && o.contact->standing.size() != motion.frames) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("the contact promise covers {} frames, the motion has {}",
                            o.contact->standing.size(), motion.frames));
  }
  if (contact && o.contact->has_joint_rules() &&
      (o.contact->joint_cm.size() != motion.skeleton.joints.size() ||
       o.contact->joint_deg.size() != motion.skeleton.joints.size())) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("the promises per joint hold {} bounds, the skeleton has {} joints",
                            o.contact->joint_cm.size(), motion.skeleton.joints.size()));
  }
  if (!(o.unit_cm > 0.0) || !std::isfinite(o.unit_cm)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, fmt::format("unit_cm must be > 0, got {}", o.unit_cm));
  }
  return check_pinned(motion.frames, o.pinned);
}

}  // namespace

Result<KeySelection> select_fewest_keys_within(const Motion& analysed, const ExactBudgetOptions& options) {
  if (auto ok = check_options(analysed, options); !ok) return std::unexpected(ok.error());
  const Budget budget(analysed, options);
  const std::size_t n = analysed.frames;

  // reached[b]: the layer of b (its fewest keys - 1); cost[b]: the least summed error of a path
  // with that many keys; from[b]: the key before b on it.
  std::vector<std::size_t> reached(n, kUnreached);
  std::vector<double> cost(n, kInf);
  std::vector<std::size_t> from(n, 0);
  reached[0] = 0;
  cost[0] = 0.0;
  std::size_t layer = 0;
  std::vector<std::size_t> starts{0};    // the frames of the layer, in frame order
  std::vector<std::size_t> order{0};     // indices into starts by increasing (cost, frame)
  std::vector<std::size_t> ends{n};      // per start: the cut-off's end (phase A)
  std::vector<std::vector<char>> ok(1);  // per start: ok[b - a] (phase A)
  std::vector<double> best(n, kInf);     // phase B, per end b
  std::vector<std::size_t> best_from(n, 0);
  std::size_t b_first = 1;  // phase B covers the ends b_first .. b_last - 1
  std::size_t b_last = n;

  // Tiny inputs get no threads (16 frames a worker).
  ThreadPool pool(
      std::clamp<std::size_t>(resolve_threads(options.threads), 1, std::max<std::size_t>(n / 16, 1)));
  std::vector<Budget::Scratch> scratch;
  for (std::size_t t = 0; t < pool.size(); ++t) scratch.push_back(budget.make_scratch());
  std::atomic<std::size_t> next_start{0};
  std::atomic<std::size_t> next_end{0};
  bool done = false;
  constexpr std::size_t kChunk = 8;  // ends per grab in phase B

  auto phase_a = [&](std::size_t worker) {
    for (std::size_t i = next_start.fetch_add(1); i < starts.size(); i = next_start.fetch_add(1))
      ends[i] = budget.scan_cutoff(starts[i], layer, reached, scratch[worker], ok[i]);
  };
  // After phase A (serial): the range of ends that any start can reach.
  auto prepare_b = [&] {
    b_first = starts.front() + 1;
    b_last = *std::max_element(ends.begin(), ends.end());
    next_end = b_first;
  };
  auto phase_b = [&](std::size_t worker) {
    for (std::size_t b0 = next_end.fetch_add(kChunk); b0 < b_last; b0 = next_end.fetch_add(kChunk)) {
      for (std::size_t b = b0; b < std::min(b0 + kChunk, b_last); ++b) {
        if (reached[b] <= layer) continue;
        budget.best_edge(b, order, starts, cost, ends, ok, scratch[worker], best[b], best_from[b]);
      }
    }
  };
  // Serial, in frame order: the next layer; the same for any thread count.
  auto next_layer = [&] {
    std::vector<std::size_t> found;
    for (std::size_t b = b_first; b < b_last; ++b) {
      if (reached[b] <= layer || best[b] == kInf) continue;
      reached[b] = layer + 1;
      cost[b] = best[b];
      from[b] = best_from[b];
      found.push_back(b);
    }
    starts = std::move(found);
    ++layer;
    done = reached[n - 1] != kUnreached;
    order.resize(starts.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return cost[starts[x]] < cost[starts[y]] || (cost[starts[x]] == cost[starts[y]] && x < y);
    });
    ends.assign(starts.size(), n);
    ok.resize(starts.size());
    next_start = 0;
  };

  // With one worker the syncs do nothing and worker 0 runs every phase in turn.
  pool.run([&](std::size_t worker) {
    for (;;) {
      phase_a(worker);
      pool.sync();
      if (worker == 0) prepare_b();
      pool.sync();
      phase_b(worker);
      pool.sync();
      if (worker == 0) next_layer();
      pool.sync();
      if (done) return;
    }
  });

  KeySelection sel;
  sel.method = "optimal";
  for (std::size_t f = n - 1;; f = from[f]) {
    sel.keys.push_back(f);
    if (f == 0) break;
  }
  std::reverse(sel.keys.begin(), sel.keys.end());

  // The bounds as position_error measures them on the whole reconstruction.
  auto rebuilt = reconstruct(analysed, sel.keys, options.reconstruct);
  if (!rebuilt) return std::unexpected(rebuilt.error());
  auto measured =
      position_error(analysed, *rebuilt, {.unit_cm = options.unit_cm, .angles = options.max_deg > 0.0});
  if (!measured) return std::unexpected(measured.error());
  std::size_t tested = 0;
  std::size_t posed = 0;
  std::size_t screened = 0;
  for (const auto& s : scratch) {
    tested += s.tested;
    posed += s.posed;
    screened += s.screened;
  }
  sel.params = {{"keys", static_cast<double>(sel.keys.size())}};
  if (options.max_cm > 0.0) sel.params.emplace_back("max_error_cm", options.max_cm);
  if (options.max_deg > 0.0) sel.params.emplace_back("max_angle_deg", options.max_deg);
  sel.params.emplace_back("measured_max_cm", measured->max_cm);
  if (options.max_deg > 0.0) sel.params.emplace_back("measured_max_deg", measured->angle_max_deg);
  sel.params.emplace_back("position_mean_cm", measured->mean_cm);
  sel.params.emplace_back("tested_segments", static_cast<double>(tested));
  sel.params.emplace_back("posed_frames", static_cast<double>(posed));
  sel.params.emplace_back("screened_segments", static_cast<double>(screened));
  if (!options.pinned.empty()) sel.params.emplace_back("pinned", static_cast<double>(options.pinned.size()));
  if (options.contact != nullptr && options.contact->has_contact()) {
    Pose pose;
    double worst = 0.0;
    for (std::size_t f = 0; f < n; ++f)
      worst = std::max(worst, options.contact->frame_error_cm(analysed.skeleton, f, rebuilt->frame(f), pose));
    sel.params.emplace_back("max_contact_error_cm", options.contact->max_cm);
    sel.params.emplace_back("measured_max_contact_cm", worst);
  }
  return sel;
}

}  // namespace keypose::detail
