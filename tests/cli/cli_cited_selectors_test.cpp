// The cited methods (keypose/select_cited.h): saliency, afsa, qpso. Synthetic motions whose right
// keys are known (a piecewise-linear feature curve with known corners, blocks of distinct poses,
// a motion interpolated from known key poses), determinism per seed, errors, the CLI options,
// and invariants on the real walk.
// Its command-line cases, moved here from tests/select/cited_selectors_test.cpp so that only tests/cli links
// the CLI (they run it in-process); the library cases stay there.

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

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

TEST(CitedSelectors, OnTheWalkAtTheBudgetAndInTheTable) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_01.bvh").string();
  for (const char* method : {"saliency", "afsa", "qpso"}) {
    ASSERT_NE(find_selector(method), nullptr) << method;
    auto r = test::run_cli({"extract", file, "--method", method, "--keys", "20", "--seed", "3", "--json"});
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto keys = j["keys"].get<std::vector<std::size_t>>();
    ASSERT_EQ(keys.size(), 20u) << method;
    EXPECT_EQ(keys.front(), 1u);  // the T-pose frame 0 is skipped
    EXPECT_EQ(keys.back(), 343u);
    EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
    auto again =
        test::run_cli({"extract", file, "--method", method, "--keys", "20", "--seed", "3", "--json"});
    EXPECT_EQ(nlohmann::json::parse(again.out)["keys"], j["keys"]) << method;
  }
  // Without a budget the swarms spend the cosine count; saliency's threshold decides its own.
  auto q = test::run_cli({"extract", file, "--method", "qpso", "--iterations", "20", "--json"});
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_EQ(nlohmann::json::parse(q.out)["key_count"], 20);
  EXPECT_EQ(nlohmann::json::parse(q.out)["params"]["iterations"], 20);
  auto lo = test::run_cli({"extract", file, "--method", "saliency", "--saliency-threshold", "0.5", "--json"});
  auto hi = test::run_cli({"extract", file, "--method", "saliency", "--saliency-threshold", "3", "--json"});
  ASSERT_EQ(lo.code, 0) << lo.err;
  ASSERT_EQ(hi.code, 0) << hi.err;
  EXPECT_GT(nlohmann::json::parse(lo.out)["key_count"].get<int>(),
            nlohmann::json::parse(hi.out)["key_count"].get<int>());
}

TEST(CitedSelectors, OptionsForTheWrongMethodAreUsageErrors) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_03.bvh").string();
  auto r = test::run_cli({"extract", file, "--method", "cosine", "--saliency-threshold", "2"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--saliency-threshold applies to --method saliency only"), std::string::npos) << r.err;
  r = test::run_cli({"extract", file, "--method", "saliency", "--swarm-size", "5"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--swarm-size applies to --method afsa or qpso only, not --method saliency"),
            std::string::npos)
      << r.err;
}

TEST(CitedSelectors, ErrorBudgetByBisectionOverTheKeyCount) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_03.bvh").string();
  for (const char* method : {"saliency", "afsa", "qpso"}) {
    auto r = test::run_cli(
        {"extract", file, "--method", method, "--max-error", "8", "--iterations", "20", "--json"});
    if (std::string(method) == "saliency")
      r = test::run_cli({"extract", file, "--method", method, "--max-error", "8", "--json"});
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_LE(j["params"]["measured_max_cm"].get<double>(), 8.0) << method;
    EXPECT_EQ(j["params"]["keys"], j["key_count"]) << method;
    EXPECT_LE(j["error"]["position_max_cm"].get<double>(), 8.0) << method;
  }
}

}  // namespace
}  // namespace keypose
