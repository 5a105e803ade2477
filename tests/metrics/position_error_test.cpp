// Position error after forward kinematics (cm), angular error, and the --max-error budget.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "budget/error_budget.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select_extra.h"
#include "keypose/selectors.h"
#include "metrics/kth_smallest.h"
#include "metrics/max_position_error.h"
#include "test_support.h"

namespace keypose {
namespace {

using C = ChannelType;

// Root (6 channels) with a chain of three joints, 10 units apart along y, all channels 0.
Motion chain(std::size_t frames) {
  Motion m = test::chain_skeleton(3);
  m.frames = frames;
  m.values.assign(frames * m.skeleton.channel_count(), 0.0);
  return m;
}

// Frames interpolated linearly between random key poses at the given frames.
Motion keyed(const std::vector<std::size_t>& keys, std::uint64_t seed) {
  return test::keyed_motion(keys, 3, seed);
}

// kth_smallest is exactly the k-th value of the sorted input, for every k, on inputs that put
// many values in one bucket (duplicates, zeros, values a hair apart) and on signed values.
TEST(KthSmallest, EqualsSortedOrder) {
  std::mt19937_64 rng(5);
  std::vector<std::vector<double>> inputs;
  std::exponential_distribution<double> cm(0.5);
  std::vector<double> v(5000);
  for (double& x : v) x = cm(rng);
  inputs.push_back(v);
  std::normal_distribution<double> signed_values(0.0, 100.0);
  for (double& x : v) x = signed_values(rng);
  inputs.push_back(v);
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = i % 3 == 0 ? 0.0 : 1.0 + static_cast<double>(i % 7) * 1e-12;
  inputs.push_back(v);
  inputs.push_back({42.0});
  inputs.push_back({-0.0, 0.0, -1e-300, 1e300, -1e300, 5e-324});
  for (const auto& input : inputs) {
    std::vector<double> sorted = input;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t step = std::max<std::size_t>(1, input.size() / 97);
    for (std::size_t k = 0; k < input.size(); k += step) {
      std::vector<double> work = input;
      ASSERT_EQ(detail::kth_smallest(work, k), sorted[k]) << "k " << k << " of " << input.size();
    }
    std::vector<double> work = input;
    EXPECT_EQ(detail::kth_smallest(work, input.size() - 1), sorted.back());
  }
}

TEST(PositionError, IdenticalMotionsHaveNoError) {
  const Motion m = keyed({0, 4, 9}, 2);
  auto e = position_error(m, m);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->max_cm, 0.0);
  EXPECT_EQ(e->mean_cm, 0.0);
  EXPECT_NEAR(e->angle_max_deg, 0.0, 1e-4);  // acos near 1 is ill-conditioned
  EXPECT_EQ(e->frame_mean_cm.size(), 10u);
}

TEST(PositionError, RootShiftMovesEveryJointByTheShiftInCentimetres) {
  const Motion a = chain(5);
  Motion b = a;
  for (std::size_t f = 0; f < 5; ++f) b.frame(f)[0] += 1.0;  // one CMU unit along x
  auto e = position_error(a, b);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->mean_cm, 2.54 / 0.45, 1e-12);
  EXPECT_NEAR(e->max_cm, 5.644444444444, 1e-9);
  EXPECT_NEAR(e->rms_cm, e->mean_cm, 1e-12);
  EXPECT_NEAR(e->p95_cm, e->mean_cm, 1e-12);
  EXPECT_NEAR(e->angle_max_deg, 0.0, 1e-9);
  auto in_cm = position_error(a, b, {.unit_cm = 1.0});
  EXPECT_NEAR(in_cm->max_cm, 1.0, 1e-12);
}

TEST(PositionError, RotatedJointGivesWorstFrameJointAndAngle) {
  const Motion a = chain(6);
  Motion b = a;
  b.frame(3)[6 + 0] = 90.0;  // j0 Zrotation, frame 3: j1 and j2 swing about z
  auto e = position_error(a, b, {.unit_cm = 1.0});
  ASSERT_TRUE(e.has_value());
  // j2 sits 20 units above j0 on the chain: rotated 90 degrees it moves 20 * sqrt(2).
  EXPECT_NEAR(e->max_cm, 20.0 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(e->worst.frame, 3u);
  EXPECT_EQ(e->worst.joint_name, "j2");
  EXPECT_NEAR(e->joint_max_deg[1], 90.0, 1e-9);
  EXPECT_NEAR(e->joint_mean_deg[1], 15.0, 1e-9);
  EXPECT_NEAR(e->joint_max_deg[2], 0.0, 1e-9);
  EXPECT_NEAR(e->frame_max_cm[3], 20.0 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(e->frame_max_cm[2], 0.0);
  EXPECT_NEAR(e->frame_mean_cm[3], (10.0 * std::sqrt(2.0) + 20.0 * std::sqrt(2.0)) / 4.0, 1e-9);
}

TEST(PositionError, MismatchAndBadUnitAreErrors) {
  EXPECT_EQ(position_error(chain(4), chain(5)).error().code, ErrorCode::kMismatch);
  EXPECT_EQ(position_error(chain(4), chain(4), {.unit_cm = 0.0}).error().code, ErrorCode::kInvalidArgument);
}

const std::vector<std::size_t> kKeys = {0, 8, 21, 33, 50, 64};

TEST(MaxError, GreedyAndOptimalFindNoMoreThanTheKnownKeys) {
  const Motion m = keyed(kKeys, 9);
  FeatureMatrix f;  // features are not used by greedy and optimal
  f.rows = m.frames;
  f.dims = 1;
  f.values.assign(m.frames, 0.0);
  const SelectorInput input{m, f};
  detail::ErrorBudget budget;
  budget.max_cm = 0.01;
  for (const char* method : {"greedy", "optimal"}) {
    auto sel = detail::select_max_error(input, method, SelectorOptions{}, budget);
    ASSERT_TRUE(sel.has_value()) << method;
    EXPECT_LE(sel->keys.size(), kKeys.size()) << method;
    const Motion rebuilt = reconstruct(m, sel->keys).value();
    auto e = position_error(m, rebuilt);
    ASSERT_TRUE(e.has_value());
    EXPECT_LT(e->max_cm, 1e-6) << method;
  }
  EXPECT_EQ(detail::select_max_error(input, "greedy", SelectorOptions{}, budget)->keys, kKeys);
  budget.max_cm = 0.0;
  EXPECT_FALSE(detail::select_max_error(input, "greedy", SelectorOptions{}, budget).has_value());
  budget.max_cm = 1.0;
  EXPECT_FALSE(detail::select_max_error(input, "nonsense", SelectorOptions{}, budget).has_value());
}

// The budget's measure is position_error's maximum over the frame range, to the bit, whatever the
// range's length and start (it poses kFkLanes frames at a time from `first`); with an early stop
// it returns a value above the stop as soon as one frame block exceeds it.
TEST(MaxError, MaxOverARangeEqualsPositionErrorsFrameMaxima) {
  const Motion m = keyed({0, 7, 13, 22}, 5);
  const std::size_t keys[] = {0, 22};
  const Motion rebuilt = reconstruct(m, keys).value();
  auto e = position_error(m, rebuilt, {.unit_cm = 1.0});
  ASSERT_TRUE(e.has_value());
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t first = 0; first < m.frames; ++first) {
    for (std::size_t last = first; last < m.frames; ++last) {
      const double expected =
          *std::max_element(e->frame_max_cm.begin() + static_cast<std::ptrdiff_t>(first),
                            e->frame_max_cm.begin() + static_cast<std::ptrdiff_t>(last) + 1);
      ASSERT_EQ(detail::max_position_error_cm(m, rebuilt, first, last, 1.0, inf), expected)
          << first << ".." << last;
    }
  }
  ASSERT_GT(e->max_cm, 0.0);
  const double stopped = detail::max_position_error_cm(m, rebuilt, 0, m.frames - 1, 1.0, 0.5 * e->max_cm);
  EXPECT_GT(stopped, 0.5 * e->max_cm);
  EXPECT_LE(stopped, e->max_cm);
}

TEST(MaxError, RealWalkStaysUnderTheBound) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(loaded.has_value());
  auto ex = extract_keys(loaded->motion);
  ASSERT_TRUE(ex.has_value());
  const SelectorInput input{ex->analysed, ex->features};
  detail::ErrorBudget budget;
  budget.max_cm = 3.0;
  std::size_t greedy_keys = 0;
  for (const char* method : {"greedy", "optimal", "cosine"}) {
    auto sel = detail::select_max_error(input, method, SelectorOptions{}, budget);
    ASSERT_TRUE(sel.has_value()) << method;
    const Motion rebuilt = reconstruct(ex->analysed, sel->keys).value();
    auto e = position_error(ex->analysed, rebuilt);
    ASSERT_TRUE(e.has_value());
    EXPECT_LE(e->max_cm, 3.0) << method;
    EXPECT_LT(sel->keys.size(), ex->analysed.frames / 2) << method;
    if (std::string(method) == "greedy") greedy_keys = sel->keys.size();
    if (std::string(method) == "optimal") {
      // One key fewer than the bisection's answer breaks the bound.
      auto fewer = select_optimal(ex->analysed, sel->keys.size() - 1);
      const Motion r2 = reconstruct(ex->analysed, fewer->keys).value();
      EXPECT_GT(position_error(ex->analysed, r2)->max_cm, 3.0);
    }
  }
  EXPECT_GT(greedy_keys, 2u);
}

}  // namespace
}  // namespace keypose
