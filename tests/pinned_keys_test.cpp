// Pinned keys (SelectorOptions::pinned, ExtractOptions::pinned_frames, `--pin`): the selectors
// that keep them (cosine, greedy, optimal's E objective, the greedy error budget), brute force
// for the optimum among the key sets that hold them, the refusals, and the CLI.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/metrics.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "keypose/select_extra.h"
#include "keypose/selectors.h"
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
  // Refusals: a frame outside the analysed ones (frame 0 is the skipped T-pose), the selectors
  // that cannot keep pins, the position objective, the exact budget, selector.pinned set directly.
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
  ExtractOptions position;
  position.method = "optimal";
  position.selector.optimal.objective = OptimalControls::Objective::kPosition;
  position.budget = KeyBudget::keys(10);
  position.pinned_frames = {61};
  EXPECT_FALSE(extract_keys(*loaded, position));
  ExtractOptions exact;
  exact.method = "optimal";
  exact.budget = KeyBudget::max_error(3.0);
  exact.pinned_frames = {61};
  auto exact_refused = extract_keys(*loaded, exact);
  ASSERT_FALSE(exact_refused);
  EXPECT_NE(exact_refused.error().message.find("optimal's exact budget does not take them"),
            std::string::npos);
  ExtractOptions direct;
  direct.selector.pinned = {60};
  auto direct_refused = extract_keys(*loaded, direct);
  ASSERT_FALSE(direct_refused);
  EXPECT_NE(direct_refused.error().message.find("selector.pinned is filled from pinned_frames"),
            std::string::npos);
}

TEST(PinnedKeys, CliPinIsAUsageErrorOutsideTheAnalysedFrames) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string walk = (dir / "cmu/02_01.bvh").string();
  auto ok = test::run_cli({"extract", walk, "--pin", "61,151", "--json"});
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  const auto keys = j["keys"].get<std::vector<std::size_t>>();
  EXPECT_TRUE(holds(keys, {61, 151}));
  EXPECT_EQ(j["params"]["pinned"], 2);
  auto tpose = test::run_cli({"extract", walk, "--pin", "0"});
  EXPECT_EQ(tpose.code, 1);
  EXPECT_NE(
      tpose.err.find("--pin 0: not one of the analysed frames 1..343 (leading synthetic frames are skipped"),
      std::string::npos)
      << tpose.err;
  EXPECT_EQ(test::run_cli({"extract", walk, "--pin", "0", "--keep-tpose"}).code, 0);
  EXPECT_EQ(test::run_cli({"extract", walk, "--pin", "344"}).code, 1);
  auto kmeans = test::run_cli({"extract", walk, "--pin", "61", "--method", "kmeans"});
  EXPECT_EQ(kmeans.code, 1);
  EXPECT_NE(kmeans.err.find("--pin"), std::string::npos) << kmeans.err;
  auto batch = test::run_cli({"batch", walk, "-o", test::scratch_dir("pin_batch").string(), "--pin", "61"});
  EXPECT_EQ(batch.code, 1);
  EXPECT_NE(batch.err.find("--pin names frames of one motion"), std::string::npos) << batch.err;
}

}  // namespace
}  // namespace keypose
