// Key selection by the paper's Steps 1-5, the key budget search, and the uniform baseline.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "keypose/select.h"
#include "keypose/selectors.h"

namespace keypose {
namespace {

// rows x 2 features: a vector turning by step_deg per row (so neighbours have cos(step)).
FeatureMatrix turning(std::size_t rows, double step_deg) {
  FeatureMatrix fm;
  fm.rows = rows;
  fm.dims = 2;
  for (std::size_t r = 0; r < rows; ++r) {
    const double a = static_cast<double>(r) * step_deg * 3.14159265358979323846 / 180.0;
    fm.values.push_back(std::cos(a));
    fm.values.push_back(std::sin(a));
  }
  return fm;
}

TEST(SelectCosine, StepsOneToFive) {
  // Rows at 0, 10, 20, ... degrees. cos(25 deg) = 0.906: alpha 0.9 makes a key whenever the angle
  // to the current key reaches 30 degrees: rows 0, 3, 6, 9; row 10 is added as the last.
  auto sel = select_cosine(turning(11, 10.0), {0.9});
  ASSERT_TRUE(sel);
  EXPECT_EQ(sel->keys, (std::vector<std::size_t>{0, 3, 6, 9, 10}));
  EXPECT_TRUE(sel->last_key_added);
  EXPECT_EQ(sel->method, "cosine");
  ASSERT_EQ(sel->params.size(), 1u);
  EXPECT_EQ(sel->params[0].first, "alpha");
  EXPECT_EQ(sel->params[0].second, 0.9);
  // With 10 rows (0..90 deg) row 9 is a key by the steps themselves.
  auto sel2 = select_cosine(turning(10, 10.0), {0.9});
  ASSERT_TRUE(sel2);
  EXPECT_EQ(sel2->keys, (std::vector<std::size_t>{0, 3, 6, 9}));
  EXPECT_FALSE(sel2->last_key_added);
}

TEST(SelectCosine, AlphaNearOneKeepsEveryFrame) {
  auto sel = select_cosine(turning(50, 1.0), {0.999999});
  ASSERT_TRUE(sel);
  ASSERT_EQ(sel->keys.size(), 50u);
  for (std::size_t i = 0; i < 50; ++i) EXPECT_EQ(sel->keys[i], i);
}

TEST(SelectCosine, AlphaNearMinusOneKeepsFirstAndLast) {
  auto sel = select_cosine(turning(50, 3.0), {-0.999999});
  ASSERT_TRUE(sel);
  EXPECT_EQ(sel->keys, (std::vector<std::size_t>{0, 49}));
  EXPECT_TRUE(sel->last_key_added);
}

TEST(SelectCosine, KeysStrictlyIncreasing) {
  for (double alpha : {-0.5, 0.0, 0.5, 0.9, 0.99, 0.9999}) {
    auto sel = select_cosine(turning(200, 0.7), {alpha});
    ASSERT_TRUE(sel);
    EXPECT_EQ(sel->keys.front(), 0u);
    EXPECT_EQ(sel->keys.back(), 199u);
    for (std::size_t i = 1; i < sel->keys.size(); ++i) EXPECT_LT(sel->keys[i - 1], sel->keys[i]);
  }
}

TEST(SelectCosine, ZeroVectorsGiveNoNaN) {
  FeatureMatrix fm;
  fm.rows = 4;
  fm.dims = 2;
  fm.values = {0, 0, 0, 0, 1, 0, 0, 0};
  auto sel = select_cosine(fm, {0.5});
  ASSERT_TRUE(sel);
  // 0 vs 0 -> 1 (no key); 0 vs (1,0) -> 0 < 0.5 (key 2); (1,0) vs 0 -> 0 (key 3).
  EXPECT_EQ(sel->keys, (std::vector<std::size_t>{0, 2, 3}));
}

TEST(SelectCosine, BadArguments) {
  for (double alpha : {-1.0, 1.0, 1.5, -2.0, std::nan("")}) {
    auto sel = select_cosine(turning(10, 1.0), {alpha});
    ASSERT_FALSE(sel) << alpha;
    EXPECT_EQ(sel.error().code, ErrorCode::kInvalidArgument);
  }
  auto one = select_cosine(turning(1, 1.0), {0.9});
  ASSERT_FALSE(one);
  EXPECT_EQ(one.error().code, ErrorCode::kInvalidArgument);
}

TEST(SelectCosineCount, FindsAlphaForExactCount) {
  const FeatureMatrix fm = turning(101, 1.0);
  for (std::size_t n : {2u, 5u, 11u, 26u, 101u}) {
    auto sel = select_cosine_count(fm, n);
    ASSERT_TRUE(sel) << n;
    EXPECT_EQ(sel->keys.size(), n);
    // The reported alpha reproduces the selection.
    auto again = select_cosine(fm, {sel->params[0].second});
    ASSERT_TRUE(again);
    EXPECT_EQ(again->keys, sel->keys);
    EXPECT_EQ(sel->params[1].first, "requested_keys");
    EXPECT_EQ(sel->params[1].second, static_cast<double>(n));
  }
  EXPECT_FALSE(select_cosine_count(fm, 1));
  EXPECT_FALSE(select_cosine_count(fm, 102));
}

TEST(SelectUniform, EvenlySpaced) {
  auto sel = select_uniform(11, 3);
  ASSERT_TRUE(sel);
  EXPECT_EQ(sel->keys, (std::vector<std::size_t>{0, 5, 10}));
  auto sel2 = select_uniform(10, 4);
  ASSERT_TRUE(sel2);
  EXPECT_EQ(sel2->keys, (std::vector<std::size_t>{0, 3, 6, 9}));
  auto all = select_uniform(7, 7);
  ASSERT_TRUE(all);
  EXPECT_EQ(all->keys, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_FALSE(select_uniform(10, 1));
  EXPECT_FALSE(select_uniform(10, 11));
  EXPECT_EQ(default_uniform_count(343), 17u);
  EXPECT_EQ(default_uniform_count(10), 2u);
}

TEST(Registry, CosineAndUniformAreRegistered) {
  ASSERT_NE(find_selector("cosine"), nullptr);
  ASSERT_NE(find_selector("uniform"), nullptr);
  EXPECT_EQ(find_selector("no-such-method"), nullptr);
  const FeatureMatrix fm = turning(11, 10.0);
  Motion dummy;
  Motion dummy_frames;  // the selectors read the features; the motion only needs the frame count
  dummy_frames.frames = fm.rows;
  SelectorOptions opts;
  opts.cosine.alpha = 0.9;
  auto sel = select_keys("cosine", SelectorInput{dummy_frames, fm}, std::nullopt, opts);
  ASSERT_TRUE(sel);
  EXPECT_EQ(sel->keys, (std::vector<std::size_t>{0, 3, 6, 9, 10}));
  auto budget = select_keys("uniform", SelectorInput{dummy_frames, fm}, 6, opts);
  EXPECT_FALSE(select_keys("uniform", SelectorInput{dummy, fm}, 6, opts)) << "features and motion disagree";
  EXPECT_FALSE(select_keys("no-such-method", SelectorInput{dummy_frames, fm}, 6, opts));
  ASSERT_TRUE(budget);
  EXPECT_EQ(budget->keys, (std::vector<std::size_t>{0, 2, 4, 6, 8, 10}));
}

}  // namespace
}  // namespace keypose
