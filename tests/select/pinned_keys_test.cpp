// Pinned keys (SelectorOptions::pinned, ExtractOptions::pinned_frames, `--pin`): the selectors
// that keep them (cosine, greedy, optimal's E and position objectives, the greedy and the exact
// error budget), brute force for the optimum among the key sets that hold them, the refusals,
// and the CLI.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "budget/exact_budget.h"
#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/metrics.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "keypose/select_extra.h"
#include "keypose/selectors.h"
#include "select/common/key_path.h"
#include "selection_params.h"
#include "test_support.h"

namespace keypose {
namespace {

// A chain of two joints whose every channel is random on every frame (seeded): no key set is
// special, so the optimum has to be found, not recognised.
Motion random_motion(std::size_t frames, std::uint64_t seed) {
  Motion m = test::chain_skeleton(2);
  const std::size_t c = m.skeleton.channel_count();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> value(-40.0, 40.0);
  m.frames = frames;
  m.values.resize(frames * c);
  for (double& v : m.values) v = value(rng);
  return m;
}

bool holds(const std::vector<std::size_t>& keys, const std::vector<std::size_t>& pinned) {
  return std::all_of(pinned.begin(), pinned.end(),
                     [&](std::size_t p) { return std::binary_search(keys.begin(), keys.end(), p); });
}

double paper_E_of(const Motion& m, const std::vector<std::size_t>& keys) {
  return *paper_error(m, *reconstruct(m, keys, {}));
}

// Every key set of an n-frame motion (first and last frame always keys) that holds the pins.
std::vector<std::vector<std::size_t>> key_sets_holding(std::size_t n,
                                                       const std::vector<std::size_t>& pinned) {
  std::vector<std::vector<std::size_t>> sets;
  for (std::uint32_t mask = 0; mask < (1u << (n - 2)); ++mask) {
    std::vector<std::size_t> keys{0};
    for (std::size_t r = 1; r + 1 < n; ++r)
      if (mask & (1u << (r - 1))) keys.push_back(r);
    keys.push_back(n - 1);
    if (holds(keys, pinned)) sets.push_back(std::move(keys));
  }
  return sets;
}

std::size_t longest_gap(const std::vector<std::size_t>& keys) {
  std::size_t longest = 0;
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) longest = std::max(longest, keys[k + 1] - keys[k]);
  return longest;
}

using test::param;

TEST(PinnedKeys, CheckPinned) {
  EXPECT_TRUE(check_pinned(10, std::vector<std::size_t>{2, 5}, 4));
  EXPECT_EQ(pinned_key_floor(10, std::vector<std::size_t>{0, 2, 5, 9}), 4u);
  EXPECT_EQ(pinned_key_floor(10, std::vector<std::size_t>{}), 2u);
  auto unsorted = check_pinned(10, std::vector<std::size_t>{5, 2});
  ASSERT_FALSE(unsorted);
  EXPECT_EQ(unsorted.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(unsorted.error().message.find("sorted and unique: 2 after 5"), std::string::npos);
  auto twice = check_pinned(10, std::vector<std::size_t>{3, 3});
  ASSERT_FALSE(twice);
  auto past = check_pinned(10, std::vector<std::size_t>{10});
  ASSERT_FALSE(past);
  EXPECT_NE(past.error().message.find("pinned row 10 is past the 10 analysed frames"), std::string::npos);
  auto few = check_pinned(10, std::vector<std::size_t>{2, 5}, 3);
  ASSERT_FALSE(few);
  EXPECT_NE(few.error().message.find("3 keys cannot hold the 2 pinned frames"), std::string::npos);
}

// The optimum among the key sets that hold the pins, against every such key set.
TEST(PinnedKeys, OptimalIsTheBestKeySetHoldingThePins) {
  const std::size_t n = 11;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Motion m = random_motion(n, seed);
    for (const std::vector<std::size_t>& pinned :
         {std::vector<std::size_t>{4}, std::vector<std::size_t>{1, 7}, std::vector<std::size_t>{0, 5, 10}}) {
      for (std::size_t count = pinned_key_floor(n, pinned); count <= 6; ++count) {
        double brute = std::numeric_limits<double>::infinity();
        for (std::uint32_t mask = 0; mask < (1u << (n - 2)); ++mask) {
          std::vector<std::size_t> keys{0};
          for (std::size_t r = 1; r + 1 < n; ++r)
            if (mask & (1u << (r - 1))) keys.push_back(r);
          keys.push_back(n - 1);
          if (keys.size() != count || !holds(keys, pinned)) continue;
          brute = std::min(brute, paper_E_of(m, keys));
        }
        auto sel = select_optimal(m, count, pinned);
        ASSERT_TRUE(sel) << sel.error().message;
        EXPECT_EQ(sel->keys.size(), count);
        EXPECT_TRUE(holds(sel->keys, pinned));
        EXPECT_NEAR(paper_E_of(m, sel->keys), brute, 1e-9 * (1 + brute)) << "seed " << seed << ", " << count;
      }
    }
  }
}

// The E-optimal path with a segment bound (the optimal position search's start keys): the least
// E among the key sets that hold the pins and have no segment longer than the bound, or none
// when no such key set exists; with no bound it is select_optimal's.
TEST(PinnedKeys, BoundedEPathIsTheBestKeySetWithinTheBound) {
  const std::size_t n = 11;
  std::size_t infeasible = 0;
  for (std::uint64_t seed : {4u, 5u}) {
    const Motion m = random_motion(n, seed);
    for (const std::vector<std::size_t>& pinned :
         {std::vector<std::size_t>{}, std::vector<std::size_t>{1, 7}}) {
      for (std::size_t count = std::max<std::size_t>(2, pinned_key_floor(n, pinned)); count <= 6; ++count) {
        for (const std::size_t bound : {0u, 2u, 3u, 5u}) {
          double brute = std::numeric_limits<double>::infinity();
          for (const auto& keys : key_sets_holding(n, pinned)) {
            if (keys.size() != count || (bound != 0 && longest_gap(keys) > bound)) continue;
            brute = std::min(brute, paper_E_of(m, keys));
          }
          const auto path = detail::e_optimal_path(m, count, pinned, bound);
          const std::string where = "seed " + std::to_string(seed) + ", " + std::to_string(count) +
                                    " keys, bound " + std::to_string(bound);
          if (brute == std::numeric_limits<double>::infinity()) {
            EXPECT_FALSE(path.has_value()) << where;
            ++infeasible;
            continue;
          }
          ASSERT_TRUE(path.has_value()) << where;
          EXPECT_EQ(path->keys.size(), count) << where;
          EXPECT_TRUE(holds(path->keys, pinned)) << where;
          if (bound != 0) {
            EXPECT_LE(longest_gap(path->keys), bound) << where;
          }
          EXPECT_NEAR(paper_E_of(m, path->keys), brute, 1e-9 * (1 + brute)) << where;
          EXPECT_NEAR(path->total / static_cast<double>(n), brute, 1e-9 * (1 + brute)) << where;
          if (bound == 0) {
            EXPECT_EQ(path->keys, select_optimal(m, count, pinned)->keys) << where;
          }
        }
      }
    }
  }
  EXPECT_GT(infeasible, 0u);  // the bound leaves some counts without a key set
}

// The position objective: the least summed joint distance among the key sets that hold the pins
// (and, with max_segment, have no longer segment), against every such key set.
TEST(PinnedKeys, PositionObjectiveIsTheBestKeySetHoldingThePins) {
  const std::size_t n = 11;
  const ReconstructOptions slerp{Interpolation::kSlerp, false};
  for (std::uint64_t seed : {1u, 2u}) {
    const Motion m = random_motion(n, seed);
    for (const ReconstructOptions& r : {ReconstructOptions{}, slerp}) {
      for (const std::vector<std::size_t>& pinned :
           {std::vector<std::size_t>{4}, std::vector<std::size_t>{1, 7}}) {
        const auto sets = key_sets_holding(n, pinned);
        for (const std::size_t max_segment : {std::size_t{0}, std::size_t{4}}) {
          for (std::size_t count = pinned_key_floor(n, pinned); count <= 6; ++count) {
            double brute = std::numeric_limits<double>::infinity();
            for (const auto& keys : sets) {
              if (keys.size() != count || (max_segment != 0 && longest_gap(keys) > max_segment)) continue;
              brute = std::min(brute, *position_objective(m, keys, r));
            }
            OptimalPositionOptions o;
            o.reconstruct = r;
            o.max_segment = max_segment;
            o.pinned = pinned;
            auto sel = select_optimal_position(m, count, o);
            const std::string where = "seed " + std::to_string(seed) + ", " + std::to_string(count) +
                                      " keys, max_segment " + std::to_string(max_segment);
            if (brute == std::numeric_limits<double>::infinity()) {  // no key set fits the bound
              ASSERT_FALSE(sel) << where;
              EXPECT_NE(sel.error().message.find("and the pinned frames as keys"), std::string::npos)
                  << sel.error().message;
              continue;
            }
            ASSERT_TRUE(sel) << where << ": " << sel.error().message;
            EXPECT_EQ(sel->keys.size(), count) << where;
            EXPECT_TRUE(holds(sel->keys, pinned)) << where;
            EXPECT_NEAR(*position_objective(m, sel->keys, r), brute, 1e-9 * (1 + brute)) << where;
            EXPECT_EQ(param(*sel, "pinned"), static_cast<double>(pinned.size()));
          }
        }
      }
    }
  }
}

// The exact error budget: the fewest keys that hold the pins and meet the bound, the least mean
// cm among those, against every key set holding the pins.
TEST(PinnedKeys, ExactBudgetIsTheFewestKeysHoldingThePins) {
  const std::size_t n = 11;
  std::size_t more_than_free = 0;  // cases where the pins cost keys
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Motion m = random_motion(n, seed);
    struct Measured {
      std::vector<std::size_t> keys;
      double max_cm;
      double mean_cm;
    };
    std::vector<Measured> all;
    for (const auto& keys : key_sets_holding(n, {})) {
      const auto e = *position_error(m, *reconstruct(m, keys, {}), {.unit_cm = 1.0, .angles = false});
      all.push_back({keys, e.max_cm, e.mean_cm});
    }
    std::vector<double> maxima;
    for (const auto& k : all) maxima.push_back(k.max_cm);
    std::sort(maxima.begin(), maxima.end());
    for (const double q : {0.2, 0.5}) {
      const double bound = maxima[static_cast<std::size_t>(q * static_cast<double>(maxima.size() - 1))];
      const auto fewest_within = [&](const std::vector<std::size_t>& pinned, double& best_mean) {
        std::size_t fewest = n + 1;
        for (const auto& k : all) {
          if (k.max_cm > bound || !holds(k.keys, pinned)) continue;
          if (k.keys.size() < fewest || (k.keys.size() == fewest && k.mean_cm < best_mean)) {
            fewest = k.keys.size();
            best_mean = k.mean_cm;
          }
        }
        return fewest;
      };
      double free_mean = std::numeric_limits<double>::infinity();
      const std::size_t free_count = fewest_within({}, free_mean);
      for (const std::vector<std::size_t>& pinned :
           {std::vector<std::size_t>{5}, std::vector<std::size_t>{2, 3}, std::vector<std::size_t>{1, 6, 8}}) {
        double best_mean = std::numeric_limits<double>::infinity();
        const std::size_t fewest = fewest_within(pinned, best_mean);
        detail::ExactBudgetOptions o;
        o.max_cm = bound;
        o.unit_cm = 1.0;
        o.pinned = pinned;
        auto sel = detail::select_fewest_keys_within(m, o);
        ASSERT_TRUE(sel) << sel.error().message;
        const std::string where = "seed " + std::to_string(seed) + " q " + std::to_string(q);
        EXPECT_EQ(sel->keys.size(), fewest) << where;
        EXPECT_TRUE(holds(sel->keys, pinned)) << where;
        EXPECT_LE(param(*sel, "measured_max_cm"), bound) << where;
        EXPECT_NEAR(param(*sel, "position_mean_cm"), best_mean, 1e-12 * best_mean) << where;
        EXPECT_EQ(param(*sel, "pinned"), static_cast<double>(pinned.size()));
        if (fewest > free_count) ++more_than_free;
      }
    }
  }
  EXPECT_GE(more_than_free, 6u);  // the pins were not free: the test saw them change the answer
  // Bad pins are refused.
  detail::ExactBudgetOptions bad;
  bad.max_cm = 1.0;
  bad.pinned = {5, 5};
  EXPECT_FALSE(detail::select_fewest_keys_within(random_motion(n, 1), bad));
}

TEST(PinnedKeys, GreedyNeverRemovesAPin) {
  const Motion m = random_motion(40, 7);
  const std::vector<std::size_t> pinned{3, 17, 18, 30};
  for (std::size_t count : {6u, 10u, 20u}) {
    auto sel = select_greedy(m, count, pinned);
    ASSERT_TRUE(sel) << sel.error().message;
    EXPECT_EQ(sel->keys.size(), count);
    EXPECT_TRUE(holds(sel->keys, pinned));
  }
  auto too_few = select_greedy(m, 5, pinned);  // 4 pins and the two ends
  ASSERT_FALSE(too_few);
  EXPECT_EQ(too_few.error().code, ErrorCode::kInvalidArgument);
}

// A pinned row becomes a key and the comparison goes on from it: after the pin, the keys are
// those of Steps 1-5 started from the pin.
TEST(PinnedKeys, CosineGoesOnFromThePin) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(loaded);
  auto motion = *slice_frames(loaded->motion, 1, loaded->motion.frames - 1);  // the T-pose skipped
  std::vector<std::size_t> rows(motion.frames);
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = r;
  auto features = extract_features(motion, rows, {});
  ASSERT_TRUE(features);
  auto free = select_cosine(*features, {});
  ASSERT_TRUE(free);
  const std::size_t pin = 60;  // not a key of the paper's run
  ASSERT_FALSE(std::binary_search(free->keys.begin(), free->keys.end(), pin));
  auto pinned = select_cosine(*features, {}, std::vector<std::size_t>{pin});
  ASSERT_TRUE(pinned) << pinned.error().message;
  // Before the pin: the paper's keys; at the pin: a key; after it: Steps 2-4 from the pin.
  std::vector<std::size_t> expected;
  for (std::size_t k : free->keys)
    if (k < pin) expected.push_back(k);
  expected.push_back(pin);
  std::size_t current = pin;
  for (std::size_t r = pin + 1; r < features->rows; ++r) {
    if (*cosine_similarity(features->row(current), features->row(r)) < 0.95) {
      expected.push_back(r);
      current = r;
    }
  }
  if (expected.back() != features->rows - 1) expected.push_back(features->rows - 1);
  EXPECT_EQ(pinned->keys, expected);
  // With a key budget the pins count towards it.
  auto counted = select_cosine_count(*features, 20, std::vector<std::size_t>{pin, 200});
  ASSERT_TRUE(counted);
  EXPECT_TRUE(holds(counted->keys, {pin, 200}));
  EXPECT_EQ(counted->keys.size(), 20u);
}

TEST(PinnedKeys, ExtractKeysTakesFileFramesAndRefusesWhatItCannotKeep) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(loaded);
  ExtractOptions o;
  o.pinned_frames = {151, 61, 61};  // file frames, unsorted, one twice
  for (const char* method : {"cosine", "greedy", "optimal"}) {
    o.method = method;
    o.budget = std::string(method) == "cosine" ? KeyBudget::none() : KeyBudget::keys(20);
    auto ex = extract_keys(*loaded, o);
    ASSERT_TRUE(ex) << method << ": " << ex.error().message;
    const auto keys = ex->file_keys();
    EXPECT_TRUE(holds(keys, {61, 151})) << method;
    if (std::string(method) != "cosine") {
      EXPECT_EQ(keys.size(), 20u) << method;
    }
  }
  // The greedy error budget keeps the pins and the bound.
  o.method = "greedy";
  o.budget = KeyBudget::max_error(3.0);
  auto budgeted = extract_keys(*loaded, o);
  ASSERT_TRUE(budgeted) << budgeted.error().message;
  EXPECT_TRUE(holds(budgeted->file_keys(), {61, 151}));
  EXPECT_LE(budgeted->position->max_cm, 3.0 + 1e-9);
  // The exact budget keeps the pins and the bound, with no more keys than greedy's.
  o.method = "optimal";
  auto exact = extract_keys(*loaded, o);
  ASSERT_TRUE(exact) << exact.error().message;
  EXPECT_TRUE(holds(exact->file_keys(), {61, 151}));
  EXPECT_LE(exact->position->max_cm, 3.0 + 1e-9);
  EXPECT_LE(exact->selection.keys.size(), budgeted->selection.keys.size());
  // The position objective keeps them too.
  ExtractOptions position;
  position.method = "optimal";
  position.selector.optimal.objective = OptimalControls::Objective::kPosition;
  position.budget = KeyBudget::keys(10);
  position.pinned_frames = {61};
  auto positioned = extract_keys(*loaded, position);
  ASSERT_TRUE(positioned) << positioned.error().message;
  EXPECT_TRUE(holds(positioned->file_keys(), {61}));
  EXPECT_EQ(positioned->selection.keys.size(), 10u);
  // Refusals: a frame outside the analysed ones (frame 0 is the skipped T-pose), the selectors
  // that cannot keep pins, selector.pinned set directly.
  ExtractOptions bad;
  bad.pinned_frames = {0};
  auto tpose = extract_keys(*loaded, bad);
  ASSERT_FALSE(tpose);
  EXPECT_NE(tpose.error().message.find("pinned_frames: frame 0 is not one of the analysed frames 1..343"),
            std::string::npos);
  bad.pinned_frames = {344};
  EXPECT_FALSE(extract_keys(*loaded, bad));
  for (const char* method : {"uniform", "curve", "kmeans", "tsne", "saliency", "afsa", "qpso"}) {
    ExtractOptions m;
    m.method = method;
    m.pinned_frames = {61};
    auto refused = extract_keys(*loaded, m);
    ASSERT_FALSE(refused) << method;
    EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(refused.error().message.find(std::string("method ") + method + " cannot keep pinned frames"),
              std::string::npos)
        << refused.error().message;
  }
  ExtractOptions direct;
  direct.selector.pinned = {60};
  auto direct_refused = extract_keys(*loaded, direct);
  ASSERT_FALSE(direct_refused);
  EXPECT_NE(direct_refused.error().message.find("selector.pinned is filled from pinned_frames"),
            std::string::npos);
}

}  // namespace
}  // namespace keypose
