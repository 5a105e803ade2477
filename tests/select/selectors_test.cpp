// The selectors beyond the paper (curve, kmeans, greedy, optimal, tsne): budgets, invariants on
// real data, and recovery of known keys on a synthetic motion built by interpolating key poses.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/select.h"
#include "keypose/select_extra.h"
#include "keypose/selectors.h"
#include "keypose/tpose.h"
#include "keypose/tsne.h"
#include "select/common/segment_cost.h"
#include "select/select_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::expect_valid;
using test::linear_E;

// Features of a motion built here: every channel except the root position (no joints dropped).
FeatureMatrix all_rotations(const Motion& m) {
  FeatureMatrix f;
  f.rows = m.frames;
  const std::size_t c = m.channels();
  f.dims = c - 3;
  for (std::size_t r = 0; r < m.frames; ++r) {
    for (std::size_t d = 3; d < c; ++d) f.values.push_back(m.values[r * c + d]);
    f.source_frames.push_back(r);
  }
  return f;
}

struct Analysed {
  Motion motion;
  FeatureMatrix features;
};

// The analysed frames of a real file (T-pose dropped) and their paper features.
Analysed analysed(const std::filesystem::path& path) {
  auto loaded = load_motion(path);
  EXPECT_TRUE(loaded.has_value()) << path;
  Motion full = std::move(loaded->motion);
  const std::size_t first = detect_tpose(full).value() ? 1 : 0;
  Analysed a;
  a.motion.skeleton = full.skeleton;
  a.motion.frame_time = full.frame_time;
  a.motion.format = full.format;
  a.motion.frames = full.frames - first;
  a.motion.values.assign(full.values.begin() + static_cast<std::ptrdiff_t>(first * full.channels()),
                         full.values.end());
  std::vector<std::size_t> rows(a.motion.frames);
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = r;
  auto f = extract_features(a.motion, rows);
  EXPECT_TRUE(f.has_value());
  a.features = std::move(*f);
  return a;
}

const std::vector<std::size_t> kTrueKeys = {0, 9, 23, 41, 52, 70, 99};

TEST(SegmentCost, PrefixSumsEqualDirectSum) {
  const Motion m = test::keyed_motion({0, 30, 61}, 3, 7);
  // Perturb so costs are not zero.
  Motion p = m;
  for (std::size_t i = 0; i < p.values.size(); ++i) p.values[i] += std::sin(static_cast<double>(i)) * 3.0;
  const std::vector<std::size_t> two = {0, 61};
  auto opt = select_optimal(p, 2);
  ASSERT_TRUE(opt.has_value());
  const double direct = detail::linear_segment_cost(p, 0, 61) / static_cast<double>(p.frames);
  EXPECT_GT(direct, 1.0);
  ASSERT_EQ(opt->params[1].first, "E");
  EXPECT_NEAR(opt->params[1].second, direct, 1e-9 * direct);
}

TEST(Optimal, MatchesBruteForceOnSmallMotion) {
  Motion m = test::keyed_motion({0, 5, 13}, 3, 3);
  std::mt19937_64 rng(11);
  for (double& v : m.values) v += static_cast<double>(rng() % 1000) / 50.0;
  const std::size_t n = m.frames;  // 14
  for (std::size_t count = 2; count <= 5; ++count) {
    // Every subset of interior frames of size count - 2.
    double best = 1e300;
    std::vector<std::size_t> pick(n - 2, 0);
    std::fill(pick.begin(), pick.begin() + static_cast<std::ptrdiff_t>(count - 2), 1);
    std::sort(pick.begin(), pick.end());
    do {
      std::vector<std::size_t> keys = {0};
      for (std::size_t i = 0; i < pick.size(); ++i)
        if (pick[i] != 0) keys.push_back(i + 1);
      keys.push_back(n - 1);
      best = std::min(best, linear_E(m, keys));
    } while (std::next_permutation(pick.begin(), pick.end()));
    auto opt = select_optimal(m, count);
    ASSERT_TRUE(opt.has_value());
    expect_valid(opt->keys, n, count);
    EXPECT_NEAR(linear_E(m, opt->keys), best, 1e-9 * (1 + best)) << count;
  }
}

TEST(Optimal, FindsTheKnownKeysOfAnInterpolatedMotion) {
  const Motion m = test::keyed_motion(kTrueKeys, 3, 5);
  auto opt = select_optimal(m, kTrueKeys.size());
  ASSERT_TRUE(opt.has_value());
  EXPECT_EQ(opt->keys, kTrueKeys);
  EXPECT_LT(linear_E(m, opt->keys), 1e-9);
}

TEST(Greedy, FindsTheKnownKeysOfAnInterpolatedMotion) {
  const Motion m = test::keyed_motion(kTrueKeys, 3, 6);
  auto g = select_greedy(m, kTrueKeys.size());
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->keys, kTrueKeys);
  EXPECT_LT(linear_E(m, g->keys), 1e-9);
}

TEST(Curve, FindsTheCornersOfAPiecewiseLinearFeatureCurve) {
  const Motion m = test::keyed_motion(kTrueKeys, 3, 8);
  auto c = select_curve(all_rotations(m), kTrueKeys.size());
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->keys, kTrueKeys);
  EXPECT_EQ(c->method, "curve");
}

TEST(Kmeans, DistinctPosesGetOneClusterEach) {
  // Three constant blocks of poses: 2 clusters + last frame; the first frame of each block.
  FeatureMatrix f;
  f.dims = 2;
  for (std::size_t r = 0; r < 30; ++r) {
    const double v = r < 10 ? 0.0 : (r < 20 ? 5.0 : 10.0);
    f.values.push_back(v);
    f.values.push_back(-v);
  }
  f.rows = 30;
  auto k = select_kmeans(f, {.key_count = 4, .seed = 3, .max_iterations = 100});
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->keys, (std::vector<std::size_t>{0, 10, 20, 29}));
}

// Equal frames: k-means++ can only repeat one centre, Lloyd's empty-cluster rule hands clusters 1
// and 2 the first two frames in every pass and never settles (max_iterations), and the first
// frame of each cluster is a key: 0, 1, 2 and the last frame, whatever the seed.
TEST(Kmeans, EqualFramesStillGiveEveryClusterAKey) {
  FeatureMatrix f;
  f.dims = 3;
  f.rows = 10;
  for (std::size_t r = 0; r < f.rows; ++r) f.values.insert(f.values.end(), {1.0, 2.0, 3.0});
  for (std::uint64_t seed : {1u, 2u, 99u}) {
    auto k = select_kmeans(f, {.key_count = 4, .seed = seed, .max_iterations = 100});
    ASSERT_TRUE(k.has_value());
    EXPECT_EQ(k->keys, (std::vector<std::size_t>{0, 1, 2, 9})) << "seed " << seed;
    EXPECT_EQ(k->params.at(3).first, "iterations");
    EXPECT_EQ(k->params.at(3).second, 100.0) << "seed " << seed;
  }
}

// A pin of seeded k-means on a small curve (a figure of eight, 24 frames, 2-D): the keys and
// Lloyd's iteration count of seed 7 at 5 keys, as the code gave them when kmeans and afsa came
// to share one Lloyd loop (src/select/common/lloyd.cpp), before and after. A change to the seeding, the
// iterations or the empty-cluster rule shows here.
TEST(Kmeans, PinnedKeysOnAFigureOfEight) {
  FeatureMatrix f;
  f.dims = 2;
  f.rows = 24;
  for (std::size_t r = 0; r < f.rows; ++r) {
    const double t = 2.0 * std::numbers::pi * static_cast<double>(r) / 24.0;
    f.values.push_back(std::cos(t) + 0.01 * static_cast<double>(r % 5));
    f.values.push_back(std::sin(2.0 * t));
  }
  auto k = select_kmeans(f, {.key_count = 5, .seed = 7, .max_iterations = 100});
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->keys, (std::vector<std::size_t>{0, 1, 6, 13, 23}));
  EXPECT_EQ(k->params.at(3).first, "iterations");
  EXPECT_EQ(k->params.at(3).second, 2.0);
}

// Two well separated blobs of 60 points in 5-D: in the embedding every point's nearest neighbour
// is in its own blob, with the exact gradient and with Barnes-Hut.
TEST(Tsne, SeparatesTwoBlobsExactAndBarnesHut) {
  std::mt19937_64 rng(4);
  std::vector<double> pts;
  for (std::size_t i = 0; i < 120; ++i) {
    for (std::size_t d = 0; d < 5; ++d)
      pts.push_back((i < 60 ? 0.0 : 50.0) + static_cast<double>(rng() % 1000) / 1000.0);
  }
  for (std::size_t exact_max : {std::size_t{1000}, std::size_t{0}}) {
    TsneOptions o;
    o.perplexity = 10;
    o.iterations = 400;
    o.exact_max_rows = exact_max;
    auto e = tsne_embed(pts, 120, 5, o);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->barnes_hut, exact_max == 0);
    std::size_t same = 0;
    for (std::size_t i = 0; i < 120; ++i) {
      std::size_t best = i == 0 ? 1 : 0;
      double best_d = 1e300;
      for (std::size_t j = 0; j < 120; ++j) {
        if (j == i) continue;
        const double dx = e->xy[2 * i] - e->xy[2 * j];
        const double dy = e->xy[2 * i + 1] - e->xy[2 * j + 1];
        if (dx * dx + dy * dy < best_d) {
          best_d = dx * dx + dy * dy;
          best = j;
        }
      }
      same += (i < 60) == (best < 60) ? 1 : 0;
    }
    EXPECT_GE(same, 118u) << (exact_max == 0 ? "Barnes-Hut" : "exact");
    auto again = tsne_embed(pts, 120, 5, o);
    EXPECT_EQ(e->xy, again->xy);  // seeded: the same layout
  }
  EXPECT_FALSE(tsne_embed(pts, 120, 4, {}).has_value());
}

// Barnes-Hut shares the rows between threads: the embedding is the same, to the bit, for one
// thread and for several (600 points; a thread takes at least 256 rows, so 3 asked for run as 2).
TEST(Tsne, ThreadsDoNotChangeTheBarnesHutEmbedding) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<double> pts(600 * 4);
  for (double& v : pts) v = u(rng);
  TsneOptions o;
  o.iterations = 120;
  o.exaggeration_iterations = 40;
  o.exact_max_rows = 100;
  o.threads = 1;
  auto one = tsne_embed(pts, 600, 4, o);
  o.threads = 3;
  auto three = tsne_embed(pts, 600, 4, o);
  ASSERT_TRUE(one.has_value());
  ASSERT_TRUE(three.has_value());
  EXPECT_TRUE(one->barnes_hut);
  EXPECT_EQ(one->xy, three->xy);
}

TEST(Selectors, RejectBadBudgets) {
  const Motion m = test::keyed_motion({0, 5, 9}, 3, 1);
  const FeatureMatrix f = all_rotations(m);
  EXPECT_FALSE(select_optimal(m, 1).has_value());
  EXPECT_FALSE(select_optimal(m, 11).has_value());
  EXPECT_FALSE(select_greedy(m, 1).has_value());
  EXPECT_FALSE(select_curve(f, 11).has_value());
  EXPECT_FALSE(select_kmeans(f, {.key_count = 0}).has_value());
  EXPECT_EQ(select_optimal(m, 10)->keys.size(), 10u);  // every frame
}

// The one argument check of every budgeted selector: both messages, and the bounds that pass.
TEST(Selectors, KeyBudgetCheck) {
  auto few = check_key_budget(1, 2);
  ASSERT_FALSE(few.has_value());
  EXPECT_EQ(few.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(few.error().message, "key frame selection needs at least 2 frames, got 1");
  EXPECT_EQ(check_frame_count(0).error().message, "key frame selection needs at least 2 frames, got 0");
  auto low = check_key_budget(10, 1);
  ASSERT_FALSE(low.has_value());
  EXPECT_EQ(low.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(low.error().message, "key count must be between 2 and the 10 analysed frames, got 1");
  EXPECT_EQ(check_key_budget(10, 11).error().message,
            "key count must be between 2 and the 10 analysed frames, got 11");
  EXPECT_TRUE(check_key_budget(2, 2).has_value());
  EXPECT_TRUE(check_key_budget(10, 10).has_value());
  EXPECT_TRUE(check_frame_count(2).has_value());
  // The selectors report it as it is.
  const Motion m = test::keyed_motion({0, 5, 9}, 3, 1);
  const FeatureMatrix f = all_rotations(m);
  const std::string too_many = "key count must be between 2 and the 10 analysed frames, got 11";
  EXPECT_EQ(select_optimal(m, 11).error().message, too_many);
  EXPECT_EQ(select_optimal_position(m, 11).error().message, too_many);
  EXPECT_EQ(select_greedy(m, 11).error().message, too_many);
  EXPECT_EQ(select_curve(f, 11).error().message, too_many);
  EXPECT_EQ(select_kmeans(f, {.key_count = 11}).error().message, too_many);
  EXPECT_EQ(select_tsne(f, 11).error().message, too_many);
  EXPECT_EQ(select_uniform(10, 11).error().message, too_many);
  EXPECT_EQ(select_cosine_count(f, 11).error().message, too_many);
  EXPECT_EQ(select_uniform(1, 2).error().message, "key frame selection needs at least 2 frames, got 1");
}

TEST(SelectorsRealData, ExactBudgetSortedEndsPresentDeterministic) {
  KEYPOSE_REQUIRE_DATA(dir);
  const Analysed a = analysed(dir / "cmu/02_01.bvh");
  ASSERT_EQ(a.motion.frames, 343u);
  const SelectorInput input{a.motion, a.features};
  for (const char* name : {"curve", "kmeans", "greedy", "optimal", "tsne"}) {
    const SelectorInfo* info = find_selector(name);
    ASSERT_NE(info, nullptr) << name;
    for (std::size_t count : {2u, 7u, 20u}) {
      SelectorOptions options;
      options.seed = 42;
      auto s1 = info->select(input, count, options);
      ASSERT_TRUE(s1.has_value()) << name;
      expect_valid(s1->keys, 343, count);
      auto s2 = info->select(input, count, options);
      EXPECT_EQ(s1->keys, s2->keys) << name << " is not deterministic";
    }
    // Without a budget: the cosine method's count at alpha 0.95 (20 on this walk).
    auto d = info->select(input, std::nullopt, SelectorOptions{});
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->keys.size(), select_cosine(a.features)->keys.size()) << name;
  }
}

TEST(SelectorsRealData, OptimalIsNeverWorseOnE) {
  KEYPOSE_REQUIRE_DATA(dir);
  for (const char* file : {"cmu/02_01.bvh", "cmu/02_03.bvh", "cmu/09_01.bvh"}) {
    const Analysed a = analysed(dir / file);
    const SelectorInput input{a.motion, a.features};
    for (std::size_t count : {5u, 12u, 25u}) {
      auto opt = select_optimal(a.motion, count);
      ASSERT_TRUE(opt.has_value());
      const double e_opt = linear_E(a.motion, opt->keys);
      EXPECT_NEAR(e_opt, opt->params[1].second, 1e-6 * (1 + e_opt));
      for (const SelectorInfo& info : selectors()) {
        auto s = info.select(input, count, SelectorOptions{});
        ASSERT_TRUE(s.has_value()) << info.name;
        if (s->keys.size() != count) continue;  // cosine may miss an exact count
        EXPECT_LE(e_opt, linear_E(a.motion, s->keys) * (1 + 1e-9) + 1e-9)
            << file << " " << info.name << " " << count;
      }
    }
  }
}

}  // namespace
}  // namespace keypose
