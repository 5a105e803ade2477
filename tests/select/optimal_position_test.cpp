// The optimal selector with the position objective (--objective position): exact against brute
// force over every key set, recovery of known keys, never worse than any other selector on the
// position error at the same key count, and the CLI flag.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "keypose/select_extra.h"
#include "reconstruct/segment_interpolator.h"
#include "select/common/slack_bound.h"
#include "selection_params.h"
#include "test_support.h"

namespace keypose {
namespace {

// A random walk in channel space with large steps, so that angles cross +-180 and linear,
// unwrapped and slerp reconstructions all differ.
Motion random_walk_motion(std::size_t frames, int chain, std::uint64_t seed) {
  Motion m = test::chain_skeleton(chain);
  const std::size_t c = m.skeleton.channel_count();
  m.frames = frames;
  m.values.assign(frames * c, 0.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> step(-70.0, 70.0);
  for (std::size_t f = 1; f < frames; ++f) {
    for (std::size_t d = 0; d < c; ++d) {
      double v = m.values[(f - 1) * c + d] + (d < 3 ? step(rng) / 10.0 : step(rng));
      if (d >= 3) v -= 360.0 * std::round(v / 360.0);  // stored in [-180, 180], as files do
      m.values[f * c + d] = v;
    }
  }
  return m;
}

double mean_cm(const Motion& m, const std::vector<std::size_t>& keys, const ReconstructOptions& r) {
  auto e = position_error(m, reconstruct(m, keys, r).value());
  EXPECT_TRUE(e.has_value());
  return e ? e->mean_cm : -1.0;
}

// Brute force: the least mean_cm (reconstruction r) over every key set of `count` keys that holds
// frames 0 and n - 1 and has no segment longer than max_segment frames (0: no bound); infinity
// when no key set qualifies.
double brute_force_best_cm(const Motion& m, std::size_t count, const ReconstructOptions& r,
                           std::size_t max_segment = 0) {
  const std::size_t n = m.frames;
  double best = std::numeric_limits<double>::infinity();
  std::vector<char> pick(n - 2, 0);  // 1: an interior key
  std::fill(pick.begin(), pick.begin() + static_cast<std::ptrdiff_t>(count - 2), char{1});
  do {
    std::vector<std::size_t> keys{0};
    for (std::size_t i = 0; i < n - 2; ++i)
      if (pick[i]) keys.push_back(i + 1);
    keys.push_back(n - 1);
    bool within = true;
    for (std::size_t k = 0; k + 1 < keys.size(); ++k)
      within = within && (max_segment == 0 || keys[k + 1] - keys[k] <= max_segment);
    if (within) best = std::min(best, mean_cm(m, keys, r));
  } while (std::prev_permutation(pick.begin(), pick.end()));
  return best;
}

using test::param;

const ReconstructOptions kLinear{};
const ReconstructOptions kUnwrap{Interpolation::kLinear, true};
const ReconstructOptions kSlerp{Interpolation::kSlerp, false};

// select_optimal_position of count keys with reconstruction r, the other options as default.
Result<KeySelection> optimal_with(const Motion& m, std::size_t count, const ReconstructOptions& r) {
  OptimalPositionOptions o;
  o.reconstruct = r;
  return select_optimal_position(m, count, o);
}

TEST(OptimalPosition, MatchesBruteForceOverEveryKeySet) {
  const std::size_t n = 13;
  const Motion m = random_walk_motion(n, 4, 7);
  for (const ReconstructOptions& r : {kLinear, kUnwrap, kSlerp}) {
    for (std::size_t count = 2; count <= 6; ++count) {
      // Every set of count - 2 interior keys, judged by the library's own position_error.
      const double best = brute_force_best_cm(m, count, r);
      auto sel = optimal_with(m, count, r);
      ASSERT_TRUE(sel.has_value());
      ASSERT_EQ(sel->keys.size(), count);
      EXPECT_EQ(sel->keys.front(), 0u);
      EXPECT_EQ(sel->keys.back(), n - 1);
      const double got = mean_cm(m, sel->keys, r);
      EXPECT_NEAR(got, best, 1e-9 * best + 1e-12)
          << "count " << count << " interp " << static_cast<int>(r.interpolation) << " unwrap "
          << r.unwrap_angles;
      EXPECT_NEAR(param(*sel, "position_mean_cm"), got, 1e-9 * got + 1e-12);
      EXPECT_GE(param(*sel, "upper_bound_cm"), got * (1 - 1e-12));
      // The objective function agrees with position_error (sum over frames and joints, units).
      const double objective = position_objective(m, sel->keys, r).value();
      EXPECT_NEAR(objective * kCmuUnitCm / static_cast<double>(n * m.skeleton.joints.size()), got,
                  1e-9 * got + 1e-12);
    }
  }
  // The objectives differ on this motion, so the three runs above checked three problems.
  EXPECT_NE(mean_cm(m, {0, 6, 12}, kLinear), mean_cm(m, {0, 6, 12}, kUnwrap));
  EXPECT_NE(mean_cm(m, {0, 6, 12}, kLinear), mean_cm(m, {0, 6, 12}, kSlerp));
}

// A smooth motion (a slow sine per channel, random amplitudes and phases) on a chain of 4 joints;
// with child_positions the second joint carries position channels too (its bone then varies
// around the OFFSET), the case where the slack bound must bound a bone by its largest values.
Motion smooth_motion(std::size_t frames, std::uint64_t seed, bool child_positions) {
  Motion m = test::chain_skeleton(4);
  if (child_positions) {
    using C = ChannelType;
    Joint& j1 = m.skeleton.joints[2];
    j1.channels.insert(j1.channels.begin(), {C::kXposition, C::kYposition, C::kZposition});
    for (std::size_t j = 3; j < m.skeleton.joints.size(); ++j) m.skeleton.joints[j].first_channel += 3;
  }
  const std::size_t c = m.skeleton.channel_count();
  m.frames = frames;
  m.values.assign(frames * c, 0.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> amplitude(5.0, 60.0);
  std::uniform_real_distribution<double> phase(0.0, 6.28);
  std::vector<double> amp(c);
  std::vector<double> ph(c);
  for (std::size_t d = 0; d < c; ++d) {
    amp[d] = amplitude(rng);
    ph[d] = phase(rng);
  }
  const std::size_t j1_first = m.skeleton.joints[2].first_channel;
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t d = 0; d < c; ++d) {
      double v = amp[d] * std::sin(0.15 * static_cast<double>(f) + ph[d]);
      if (d < 3) v /= 10.0;  // root position
      if (child_positions && d >= j1_first && d < j1_first + 3)
        v = (d == j1_first + 1 ? 10.0 : 0.0) + v / 20.0;
      m.values[f * c + d] = v;
    }
  }
  return m;
}

// Summed distance of the joints (End Sites left out) of two frames after forward kinematics.
double frame_cost(const Motion& m, std::span<const double> frame, std::span<const double> original) {
  const Pose p = forward_kinematics(m.skeleton, frame).value();
  const Pose q = forward_kinematics(m.skeleton, original).value();
  double sum = 0.0;
  for (std::size_t j = 0; j < p.joints.size(); ++j) {
    const double dx = p.joints[j].x - q.joints[j].x;
    const double dy = p.joints[j].y - q.joints[j].y;
    const double dz = p.joints[j].z - q.joints[j].z;
    sum += std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return sum;
}

// The bound itself (src/select/common/slack_bound.h), on every triple of frames a < r < b of smooth and
// rough motions, with and without position channels on a child joint, linear and unwrapped: every
// frame's cost in segment (a, b) is at least the bound from its cost in (a, r). Most bounds of
// nearby segments are positive, so the check is not met by bounds of zero.
TEST(OptimalPosition, SlackBoundHoldsForEveryFrame) {
  const std::size_t n = 24;
  std::size_t frames = 0;
  std::size_t positive = 0;
  // Variant 4: one bone turned by an accelerating root rotation, where the bound is nearly tight
  // from the farther segment to the nearer (every rebuilt angle overshoots the original, the more
  // the longer the segment, so the costs differ by about the bone length times the angle between
  // the two rebuilt frames): a rate even 10 % too small fails there.
  Motion turning = test::chain_skeleton(1);
  turning.frames = n;
  turning.values.assign(n * turning.skeleton.channel_count(), 0.0);
  for (std::size_t f = 0; f < n; ++f)
    turning.values[f * turning.skeleton.channel_count() + 3] = 0.05 * double(f * f);
  for (int variant = 0; variant < 5; ++variant) {
    const Motion m = variant < 3    ? smooth_motion(n, 10 + variant, variant != 0)
                     : variant == 3 ? random_walk_motion(n, 4, 9)
                                    : turning;
    for (const ReconstructOptions& r : {kLinear, kUnwrap}) {
      const detail::SlackBound slack(m, r);
      ASSERT_TRUE(slack.applies());
      detail::SegmentInterpolator near_segment(m, r);
      detail::SegmentInterpolator far_segment(m, r);
      std::vector<double> near_slopes(m.channels());
      std::vector<double> far_slopes(m.channels());
      std::vector<double> near_frame(m.channels());
      std::vector<double> far_frame(m.channels());
      for (std::size_t a = 0; a + 3 < n; ++a) {
        for (std::size_t e = a + 2; e + 1 < n; ++e) {
          near_segment.set_segment(a, e);
          ASSERT_TRUE(near_segment.linear_slopes(near_slopes));
          for (std::size_t b = e + 1; b < n; ++b) {
            far_segment.set_segment(a, b);
            ASSERT_TRUE(far_segment.linear_slopes(far_slopes));
            const double rate = slack.rate(far_slopes, near_slopes);
            EXPECT_NEAR(slack.rate(near_slopes, far_slopes), rate, 1e-12 * rate);
            for (std::size_t o = 1; a + o < e; ++o) {
              near_segment.frame(o, near_frame);
              far_segment.frame(o, far_frame);
              const double near_cost = frame_cost(m, near_frame, m.frame(a + o));
              const double far_cost = frame_cost(m, far_frame, m.frame(a + o));
              const double bound = slack.frame_lower_bound(near_cost, o, rate);
              ASSERT_GE(far_cost, bound)
                  << "variant " << variant << " a " << a << " r " << e << " b " << b << " offset " << o;
              // And the other way round: the rate is symmetric.
              ASSERT_GE(near_cost, slack.frame_lower_bound(far_cost, o, rate))
                  << "variant " << variant << " a " << a << " r " << e << " b " << b << " offset " << o;
              ++frames;
              if (b == e + 1 && bound > 0.0) ++positive;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(frames, 10000u);
  EXPECT_GT(positive, 1000u);
  // Slerp and cubic rebuild channels that are not linear in the offset.
  EXPECT_FALSE(detail::SlackBound::applies_to(kSlerp));
  EXPECT_FALSE(detail::SlackBound::applies_to(ReconstructOptions{Interpolation::kCubic, false}));
}

// Segments dropped without posing them (params.bounded_segments, from the frame costs of an
// earlier segment with the same start key) leave the optimum as brute force finds it, with and
// without position channels on a child joint, wrapped or unwrapped.
TEST(OptimalPosition, SegmentsDroppedUnposedKeepTheOptimum) {
  const std::size_t n = 18;
  double bounded = 0;
  for (const bool child_positions : {false, true}) {
    for (const std::uint64_t seed : {1u, 2u}) {
      const Motion m = smooth_motion(n, seed, child_positions);
      for (const ReconstructOptions& r : {kLinear, kUnwrap}) {
        for (std::size_t count = 3; count <= 6; ++count) {
          const double best = brute_force_best_cm(m, count, r);
          auto sel = optimal_with(m, count, r);
          ASSERT_TRUE(sel.has_value());
          EXPECT_NEAR(mean_cm(m, sel->keys, r), best, 1e-9 * best + 1e-12)
              << "count " << count << " seed " << seed << " child positions " << child_positions;
          bounded += param(*sel, "bounded_segments");
        }
      }
    }
  }
  EXPECT_GT(bounded, 100.0);  // the bound did drop segments, so the runs above tested it
  // Slerp rebuilds channels that are not linear in the offset: no segment is dropped that way.
  EXPECT_FALSE(test::has_param(*optimal_with(smooth_motion(n, 1, false), 4, kSlerp), "bounded_segments"));
}

TEST(OptimalPosition, SegmentBoundGivesTheBestKeySetWithinIt) {
  const std::size_t n = 13;
  const Motion m = random_walk_motion(n, 3, 5);
  for (std::size_t cap : {3u, 4u, 6u}) {
    for (std::size_t count = 4; count <= 6; ++count) {
      const double best = brute_force_best_cm(m, count, kLinear, cap);
      OptimalPositionOptions o;
      o.max_segment = cap;
      auto sel = select_optimal_position(m, count, o);
      if ((count - 1) * cap < n - 1) {
        ASSERT_FALSE(sel.has_value()) << cap << " " << count;
        EXPECT_EQ(sel.error().code, ErrorCode::kInvalidArgument);
        continue;
      }
      ASSERT_TRUE(sel.has_value()) << cap << " " << count;
      EXPECT_LE(param(*sel, "longest_segment"), static_cast<double>(cap));
      EXPECT_EQ(param(*sel, "max_segment"), static_cast<double>(cap));
      EXPECT_NEAR(mean_cm(m, sel->keys, kLinear), best, 1e-9 * best) << cap << " " << count;
    }
  }
  // A bound that cannot bind changes nothing.
  OptimalPositionOptions loose;
  loose.max_segment = n;
  EXPECT_EQ(select_optimal_position(m, 4, loose)->keys, select_optimal_position(m, 4)->keys);
}

TEST(OptimalPosition, FindsTheKnownKeysAtZeroError) {
  const std::vector<std::size_t> truth = {0, 3, 7, 8, 13};
  const Motion m = test::keyed_motion(truth, 3, 11);
  auto sel = select_optimal_position(m, truth.size());
  ASSERT_TRUE(sel.has_value());
  EXPECT_EQ(sel->keys, truth);
  EXPECT_LT(param(*sel, "position_mean_cm"), 1e-9);
  EXPECT_LT(mean_cm(m, sel->keys, kLinear), 1e-9);
  // One key fewer cannot reach zero.
  auto fewer = select_optimal_position(m, truth.size() - 1);
  ASSERT_TRUE(fewer.has_value());
  EXPECT_GT(mean_cm(m, fewer->keys, kLinear), 1e-3);
}

// Both ways the start bound can go with threads: on the first motion the E-optimal keys start
// lowest (the speculative refinement of the others is stopped), on the second greedy's or
// uniform's do (their speculative refinement is kept).
TEST(OptimalPosition, ThreadsDoNotChangeTheResult) {
  const std::pair<Motion, std::size_t> cases[] = {{random_walk_motion(90, 4, 3), 12},
                                                  {random_walk_motion(60, 3, 1), 4}};
  for (const auto& [m, count] : cases) {
    OptimalPositionOptions one;
    one.threads = 1;
    OptimalPositionOptions three;
    three.threads = 3;
    auto a = select_optimal_position(m, count, one);
    auto b = select_optimal_position(m, count, three);
    ASSERT_TRUE(a.has_value());
    ASSERT_TRUE(b.has_value());
    EXPECT_EQ(a->keys, b->keys);
    EXPECT_EQ(a->params, b->params);  // the optimum and the count of posed frames, bit for bit
  }
}

TEST(OptimalPosition, RejectsBadBudgets) {
  const Motion m = random_walk_motion(10, 2, 1);
  EXPECT_EQ(select_optimal_position(m, 1).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(select_optimal_position(m, 11).error().code, ErrorCode::kInvalidArgument);
  OptimalPositionOptions bad;
  bad.unit_cm = 0.0;
  EXPECT_EQ(select_optimal_position(m, 3, bad).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(select_optimal_position(m, 10)->keys.size(), 10u);  // every frame: zero error
  EXPECT_EQ(param(*select_optimal_position(m, 10), "position_mean_cm"), 0.0);
}

// On a real run: at the cosine method's key count no selector rebuilds joint positions better.
TEST(OptimalPosition, NeverWorseThanAnySelectorOnARealRun) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion(dir / "cmu/09_02.bvh");
  ASSERT_TRUE(loaded.has_value());
  for (const ReconstructOptions& r : {kLinear, kSlerp}) {
    ExtractOptions cosine;
    cosine.reconstruct = r;
    auto base = extract_keys(loaded->motion, cosine);
    ASSERT_TRUE(base.has_value());
    const std::size_t count = base->selection.keys.size();
    ExtractOptions opt = cosine;
    opt.method = "optimal";
    opt.budget = KeyBudget::keys(count);
    opt.selector.optimal.objective = OptimalControls::Objective::kPosition;
    auto best = extract_keys(loaded->motion, opt);
    ASSERT_TRUE(best.has_value());
    ASSERT_EQ(best->selection.keys.size(), count);
    const double best_cm = position_error(best->analysed, best->reconstructed)->mean_cm;
    // The selector poses with forward_kinematics_lanes, position_error with its own pass: equal
    // to rounding of the sines (seen: 5e-8 relative with slerp's angles beyond +-180).
    EXPECT_NEAR(param(best->selection, "position_mean_cm"), best_cm, 1e-6 * best_cm);
    EXPECT_GT(best_cm, 0.0);
    std::vector<std::pair<std::string, double>> others;
    others.emplace_back("cosine", position_error(base->analysed, base->reconstructed)->mean_cm);
    for (const char* method : {"uniform", "curve", "kmeans", "tsne", "greedy", "optimal"}) {
      ExtractOptions o = cosine;
      o.method = method;
      o.budget = KeyBudget::keys(count);
      auto ex = extract_keys(loaded->motion, o);
      ASSERT_TRUE(ex.has_value()) << method;
      ASSERT_EQ(ex->selection.keys.size(), count) << method;
      others.emplace_back(method, position_error(ex->analysed, ex->reconstructed)->mean_cm);
    }
    for (const auto& [method, cm] : others) EXPECT_LE(best_cm, cm * (1 + 1e-6)) << method;
    // The E-optimal keys are not the position-optimal ones here: the objectives differ.
    EXPECT_LT(best_cm, others.back().second);
  }
}

}  // namespace
}  // namespace keypose
