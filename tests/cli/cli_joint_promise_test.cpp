// Promises per joint (keypose/joint_promise.h, KeyBudget::joints): the glob patterns and the
// tightest rule, the exact budget against brute force and a plain dynamic program, the promise
// kept on shared CMU files for every interpolation (measured here, independently), the refusals.
// Its command-line cases, moved here from tests/metrics/joint_promise_test.cpp so that only tests/cli links
// the CLI (they run it in-process); the library cases stay there.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "brute_force.h"
#include "budget/error_budget.h"
#include "keypose/features.h"
#include "keypose/joint_promise.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "metrics/contact_promise.h"

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

TEST(JointPromiseCli, JsonTextAndRefusals) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/09_02.bvh").string();
  auto r = test::run_cli({"extract", file, "--method", "greedy", "--max-error", "4", "--joint-error",
                          "*Hand*=1", "--joint-angle", "*Leg=3", "--joint-error", "LeftHand=0.5", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& rules = j["promises"]["joints"];
  ASSERT_EQ(rules.size(), 3U);
  EXPECT_EQ(rules[0]["pattern"], "*Hand*");
  EXPECT_DOUBLE_EQ(rules[0]["max_error_cm"].get<double>(), 1.0);
  EXPECT_TRUE(rules[0]["max_angle_deg"].is_null());
  EXPECT_LE(rules[0]["measured_max_cm"].get<double>(), 1.0);
  EXPECT_TRUE(rules[0]["met"].get<bool>());
  EXPECT_EQ(rules[1]["pattern"], "LeftHand");  // --joint-error rules first, then --joint-angle
  EXPECT_LE(rules[1]["measured_max_cm"].get<double>(), 0.5);
  EXPECT_EQ(rules[1]["joints"], nlohmann::json::array({"LeftHand"}));
  EXPECT_EQ(rules[2]["pattern"], "*Leg");
  EXPECT_LE(rules[2]["measured_max_deg"].get<double>(), 3.0);
  EXPECT_TRUE(j["promises"]["contact"].is_null());
  EXPECT_LE(j["error"]["position_max_cm"].get<double>(), 4.0);
  auto text = test::run_cli({"extract", file, "--method", "optimal", "--joint-error", "*Hand*=1"});
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("promises:     *Hand* (4 joints) <= 1 cm: "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("(met)"), std::string::npos) << text.out;
  // Bad syntax and bad bounds: usage errors naming the option.
  for (const char* bad : {"foo", "=3", "x=", "x=-1", "x=nan", "x=inf", "x=0", "x=1cm"}) {
    auto b = test::run_cli({"extract", file, "--joint-error", bad});
    EXPECT_EQ(b.code, 1) << bad;
    EXPECT_NE(b.err.find(std::string("--joint-error ") + bad), std::string::npos) << b.err;
  }
  auto angle = test::run_cli({"extract", file, "--joint-angle", "x=-5"});
  EXPECT_EQ(angle.code, 1);
  EXPECT_NE(angle.err.find("--joint-angle x=-5"), std::string::npos) << angle.err;
  EXPECT_EQ(test::run_cli({"extract", file, "--joint-error", "x=1", "--keys", "5"}).code, 1);
  // A pattern that matches nothing: bad input, naming the pattern and joints.
  auto none = test::run_cli({"extract", file, "--method", "greedy", "--joint-error", "*hand*=1"});
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("\"*hand*\" matches no joint"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("Hips"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace keypose
