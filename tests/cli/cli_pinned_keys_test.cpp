// Pinned keys (SelectorOptions::pinned, ExtractOptions::pinned_frames, `--pin`): the selectors
// that keep them (cosine, greedy, optimal's E and position objectives, the greedy and the exact
// error budget), brute force for the optimum among the key sets that hold them, the refusals,
// and the CLI.
// Its command-line cases, moved here from tests/select/pinned_keys_test.cpp so that only tests/cli links the
// CLI (they run it in-process); the library cases stay there.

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

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

bool holds(const std::vector<std::size_t>& keys, const std::vector<std::size_t>& pinned) {
  return std::all_of(pinned.begin(), pinned.end(),
                     [&](std::size_t p) { return std::binary_search(keys.begin(), keys.end(), p); });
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
