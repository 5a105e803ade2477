// The optimal selector with the position objective (--objective position): exact against brute
// force over every key set, recovery of known keys, never worse than any other selector on the
// position error at the same key count, and the CLI flag.
// Its command-line cases, moved here from tests/select/optimal_position_test.cpp so that only tests/cli links
// the CLI (they run it in-process); the library cases stay there.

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

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

TEST(OptimalPosition, CliObjectiveFlag) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/09_02.bvh").string();
  auto r = test::run_cli(
      {"extract", file, "--method", "optimal", "--objective", "position", "--keys", "12", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["key_count"], 12);
  ASSERT_TRUE(j["params"].contains("position_mean_cm"));
  EXPECT_NEAR(j["params"]["position_mean_cm"].get<double>(), j["error"]["position_mean_cm"].get<double>(),
              1e-9 * j["error"]["position_mean_cm"].get<double>());
  // The E objective (default and explicit) reports E instead.
  auto e =
      test::run_cli({"extract", file, "--method", "optimal", "--objective", "e", "--keys", "12", "--json"});
  ASSERT_EQ(e.code, 0) << e.err;
  const auto je = nlohmann::json::parse(e.out);
  EXPECT_TRUE(je["params"].contains("E"));
  EXPECT_LE(j["error"]["position_mean_cm"].get<double>(),
            je["error"]["position_mean_cm"].get<double>() * (1 + 1e-9));
  EXPECT_GE(j["error"]["paper_E"].get<double>(), je["error"]["paper_E"].get<double>() * (1 - 1e-9));
  // Another method with --objective is a usage error; so is an unknown objective.
  auto bad = test::run_cli({"extract", file, "--method", "greedy", "--objective", "position"});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--objective applies to --method optimal only"), std::string::npos) << bad.err;
  EXPECT_EQ(test::run_cli({"extract", file, "--method", "optimal", "--objective", "cm"}).code, 1);
  EXPECT_EQ(test::run_cli({"extract", file, "--method", "optimal", "--max-segment", "20"}).code, 1);
  auto capped = test::run_cli({"extract", file, "--method", "optimal", "--objective", "position", "--keys",
                               "12", "--max-segment", "15", "--json"});
  ASSERT_EQ(capped.code, 0) << capped.err;
  const auto jc = nlohmann::json::parse(capped.out);
  EXPECT_EQ(jc["params"]["max_segment"], 15.0);
  EXPECT_LE(jc["params"]["longest_segment"].get<double>(), 15.0);
  EXPECT_GE(jc["error"]["position_mean_cm"].get<double>(),
            j["error"]["position_mean_cm"].get<double>() * (1 - 1e-9));
}

}  // namespace
}  // namespace keypose
