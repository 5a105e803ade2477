// The cited methods (keypose/select_cited.h): saliency, afsa, qpso. Synthetic motions whose right
// keys are known (a piecewise-linear feature curve with known corners, blocks of distinct poses,
// a motion interpolated from known key poses), determinism per seed, errors, the CLI options,
// and invariants on the real walk.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/position_error.h"
#include "keypose/select.h"
#include "keypose/select_cited.h"
#include "keypose/select_extra.h"
#include "keypose/selectors.h"
#include "select/common/segment_cost.h"
#include "select/select_support.h"
#include "selection_params.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::expect_valid;
using test::linear_E;
using test::param;

// A dims-D feature curve through random corner poses at the frames `corners` (first 0, last the
// end), straight between them.
FeatureMatrix polyline(const std::vector<std::size_t>& corners, std::size_t dims, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> poses(corners.size(), std::vector<double>(dims));
  for (auto& p : poses)
    for (double& v : p) v = static_cast<double>(rng() % 12001) / 100.0 - 60.0;
  FeatureMatrix f;
  f.rows = corners.back() + 1;
  f.dims = dims;
  f.values.resize(f.rows * dims);
  for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
    for (std::size_t t = corners[k]; t <= corners[k + 1]; ++t) {
      const double w = static_cast<double>(t - corners[k]) / static_cast<double>(corners[k + 1] - corners[k]);
      for (std::size_t d = 0; d < dims; ++d)
        f.values[t * dims + d] = (1 - w) * poses[k][d] + w * poses[k + 1][d];
    }
  }
  for (std::size_t r = 0; r < f.rows; ++r) f.source_frames.push_back(r);
  return f;
}

const std::vector<std::size_t> kCorners = {0, 70, 150, 220, 300, 370, 450};

// ---------------------------------------------------------------- saliency

TEST(Saliency, FindsTheCornersOfAPiecewiseLinearCurveWithABudget) {
  const FeatureMatrix f = polyline(kCorners, 4, 5);
  SaliencyOptions o;
  o.fps = 120;  // epsilon = 1 frame
  auto s = select_saliency(f, kCorners.size(), o);
  ASSERT_TRUE(s.has_value()) << s.error().message;
  EXPECT_EQ(s->keys, kCorners);
  EXPECT_EQ(s->method, "saliency");
  EXPECT_EQ(param(*s, "filled"), 0.0);
  EXPECT_EQ(param(*s, "epsilon_frames"), 1.0);
}

TEST(Saliency, WithoutABudgetTheThresholdDecides) {
  const FeatureMatrix f = polyline(kCorners, 4, 5);
  SaliencyOptions o;
  o.fps = 120;
  auto s = select_saliency(f, std::nullopt, o);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->keys, kCorners);  // the five corners are the only groups of salient frames
  std::size_t previous = f.rows;
  for (double threshold : {0.0, 1.0, 2.0, 4.0, 8.0, 1e9}) {
    o.threshold = threshold;
    auto t = select_saliency(f, std::nullopt, o);
    ASSERT_TRUE(t.has_value());
    EXPECT_LE(t->keys.size(), previous) << threshold;  // a higher threshold never adds keys
    previous = t->keys.size();
  }
  EXPECT_EQ(previous, 2u);  // nothing is that salient: the first and last row only
}

TEST(Saliency, AWrappingEulerChannelIsNotSalient) {
  // A straight ramp in one channel that crosses +180 and is written wrapped to -180.
  FeatureMatrix f;
  f.rows = 120;
  f.dims = 2;
  for (std::size_t r = 0; r < f.rows; ++r) {
    const double a = 120.0 + static_cast<double>(r);
    f.values.push_back(a >= 180.0 ? a - 360.0 : a);
    f.values.push_back(0.5 * static_cast<double>(r));
  }
  auto s = select_saliency(f, std::nullopt, {});
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->keys, (std::vector<std::size_t>{0, 119}));
}

TEST(Saliency, ExactBudgetsUpToEveryFrameAndErrors) {
  const FeatureMatrix f = polyline(kCorners, 3, 2);
  for (std::size_t count : {std::size_t{2}, std::size_t{3}, std::size_t{30}, std::size_t{200}, f.rows}) {
    auto s = select_saliency(f, count, {});
    ASSERT_TRUE(s.has_value());
    expect_valid(s->keys, f.rows, count);
  }
  auto again = select_saliency(f, 30, {});
  EXPECT_EQ(again->keys, select_saliency(f, 30, {})->keys);
  EXPECT_FALSE(select_saliency(f, 1, {}).has_value());
  EXPECT_FALSE(select_saliency(f, f.rows + 1, {}).has_value());
  SaliencyOptions bad;
  bad.threshold = -1;
  auto e = select_saliency(f, 10, bad);
  ASSERT_FALSE(e.has_value());
  EXPECT_NE(e.error().message.find("threshold -1"), std::string::npos) << e.error().message;
  FeatureMatrix one;
  one.rows = 1;
  one.dims = 1;
  one.values = {0.0};
  EXPECT_FALSE(select_saliency(one, std::nullopt, {}).has_value());
}

// ---------------------------------------------------------------- afsa

// Five distinct poses held 20 frames each, with a little noise: five clusters, one per block.
FeatureMatrix pose_blocks(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  FeatureMatrix f;
  f.dims = 6;
  f.rows = 100;
  for (std::size_t r = 0; r < f.rows; ++r) {
    const double block = static_cast<double>(r / 20);
    for (std::size_t d = 0; d < f.dims; ++d) {
      const double noise = static_cast<double>(rng() % 1000) / 1000.0 - 0.5;
      f.values.push_back(40.0 * block * (d % 2 == 0 ? 1.0 : -1.0) +
                         25.0 * std::sin(block * static_cast<double>(d)) + noise);
    }
  }
  return f;
}

TEST(Afsa, ClustersOfPosesGetOneKeyEach) {
  const FeatureMatrix f = pose_blocks(9);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    AfsaOptions o;
    o.seed = seed;
    auto s = select_afsa(f, 7, o);  // 5 clusters + the first and last row
    ASSERT_TRUE(s.has_value()) << s.error().message;
    expect_valid(s->keys, f.rows, 7);
    std::vector<int> per_block(5, 0);
    for (std::size_t i = 1; i + 1 < s->keys.size(); ++i) ++per_block[s->keys[i] / 20];
    EXPECT_EQ(per_block, (std::vector<int>(5, 1))) << "seed " << seed;
    EXPECT_LE(param(*s, "J_swarm"), param(*s, "J_start"));  // the bulletin board only improves
    EXPECT_LT(param(*s, "J"), 100 * 0.25 * 6);  // every frame within its block's noise of the centre
    EXPECT_GE(param(*s, "order_inversions"), 0.0);
    EXPECT_LE(param(*s, "order_inversions"), param(*s, "order_pairs"));
    EXPECT_EQ(param(*s, "order_pairs"), 10.0);
  }
}

TEST(Afsa, DeterministicForASeedAndExactBudgets) {
  const FeatureMatrix f = polyline(kCorners, 5, 4);
  AfsaOptions o;
  o.seed = 42;
  o.iterations = 10;
  auto a = select_afsa(f, 12, o);
  auto b = select_afsa(f, 12, o);
  ASSERT_TRUE(a.has_value() && b.has_value());
  EXPECT_EQ(a->keys, b->keys);
  EXPECT_EQ(a->params, b->params);
  for (std::size_t count : {std::size_t{2}, std::size_t{3}, f.rows - 1, f.rows}) {
    auto s = select_afsa(f, count, o);
    ASSERT_TRUE(s.has_value());
    expect_valid(s->keys, f.rows, count);
  }
  EXPECT_FALSE(select_afsa(f, 1, o).has_value());
  AfsaOptions bad;
  bad.crowd_factor = 0;
  EXPECT_FALSE(select_afsa(f, 10, bad).has_value());
}

// ---------------------------------------------------------------- qpso

TEST(Qpso, FindsTheKnownKeysOfAnInterpolatedMotion) {
  const std::vector<std::size_t> keys = {0, 9, 23, 41, 52, 70, 99};
  const Motion m = test::keyed_motion(keys, 3, 5);
  auto s = select_qpso(m, keys.size(), {});
  ASSERT_TRUE(s.has_value()) << s.error().message;
  expect_valid(s->keys, m.frames, keys.size());
  // A stochastic search need not land on the exact optimum (E = 0): every key within a frame of
  // the true one, and far better than its random start and than evenly spaced keys.
  for (std::size_t i = 0; i < keys.size(); ++i)
    EXPECT_LE(std::max(s->keys[i], keys[i]) - std::min(s->keys[i], keys[i]), 1u) << i;
  const double uniform = linear_E(m, select_uniform(m.frames, keys.size())->keys);
  EXPECT_LT(param(*s, "E"), uniform / 10);
  EXPECT_LT(param(*s, "E"), param(*s, "E_start") / 10);
}

TEST(Qpso, ReportsTheEOfItsKeysAndIsDeterministic) {
  Motion m = test::keyed_motion({0, 20, 45, 80, 119}, 3, 8);
  std::mt19937_64 rng(3);
  for (double& v : m.values) v += static_cast<double>(rng() % 1000) / 100.0;
  QpsoOptions o;
  o.seed = 7;
  o.iterations = 60;
  auto a = select_qpso(m, 10, o);
  ASSERT_TRUE(a.has_value());
  expect_valid(a->keys, m.frames, 10);
  EXPECT_NEAR(param(*a, "E"), linear_E(m, a->keys), 1e-9 * linear_E(m, a->keys));
  EXPECT_LE(param(*a, "E"), param(*a, "E_start"));
  auto optimal = select_optimal(m, 10);
  EXPECT_GE(param(*a, "E"), linear_E(m, optimal->keys) * (1 - 1e-12));  // never below the exact optimum
  auto b = select_qpso(m, 10, o);
  EXPECT_EQ(a->keys, b->keys);
  for (std::size_t count : {std::size_t{2}, std::size_t{3}, m.frames - 1, m.frames}) {
    auto s = select_qpso(m, count, o);
    ASSERT_TRUE(s.has_value());
    expect_valid(s->keys, m.frames, count);
  }
  EXPECT_FALSE(select_qpso(m, m.frames + 1, o).has_value());
  QpsoOptions bad;
  bad.swarm_size = 0;
  EXPECT_FALSE(select_qpso(m, 10, bad).has_value());
}

// ---------------------------------------------------------------- real data, table, CLI

}  // namespace
}  // namespace keypose
