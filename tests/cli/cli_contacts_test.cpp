// Foot contacts and the foot slide (keypose/contacts.h): a synthetic stepping figure whose
// contacts are known to the frame, the shared walks and runs, and the refusals.
// Its command-line cases, moved here from tests/metrics/contacts_test.cpp so that only tests/cli links the
// CLI (they run it in-process); the library cases stay there.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "brute_force.h"
#include "budget/error_budget.h"
#include "keypose/contacts.h"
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

TEST(ContactsCli, JsonListsContactsInFileFramesAndTextHasALine) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/09_01.bvh").string();
  auto json = test::run_cli({"extract", file, "--method", "uniform", "--keys", "10", "--json"});
  ASSERT_EQ(json.code, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  ASSERT_TRUE(j["contacts"].is_array());
  ASSERT_FALSE(j["contacts"].empty());
  // File frames: frame 0 (the T-pose) is skipped, so no contact starts before first_frame.
  for (const auto& c : j["contacts"]) {
    EXPECT_GE(c["first"].get<std::size_t>(), j["first_frame"].get<std::size_t>());
    EXPECT_LE(c["first"].get<std::size_t>(), c["last"].get<std::size_t>());
    EXPECT_LT(c["last"].get<std::size_t>(), j["frames_in_file"].get<std::size_t>());
  }
  const auto& slide = j["error"]["foot_slide"];
  EXPECT_GT(slide["source_cm_per_s"].get<double>(), 0.0);
  EXPECT_GT(slide["reconstruction_cm_per_s"].get<double>(), 0.0);
  EXPECT_GT(slide["max_contact_error_cm"].get<double>(), 0.0);
  EXPECT_EQ(j["contact_rule"]["feet"],
            (nlohmann::json{"LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"}));
  auto text = test::run_cli({"extract", file, "--method", "uniform", "--keys", "10"});
  ASSERT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("contacts:     "), std::string::npos);
  EXPECT_NE(text.out.find("foot slide:   "), std::string::npos);
  // Stricter thresholds: fewer contact frames.
  auto strict = test::run_cli({"extract", file, "--method", "uniform", "--keys", "10", "--json",
                               "--contact-height", "2", "--contact-speed", "10"});
  ASSERT_EQ(strict.code, 0) << strict.err;
  const auto s = nlohmann::json::parse(strict.out);
  EXPECT_LT(s["contact_rule"]["contact_frames"].get<std::size_t>(),
            j["contact_rule"]["contact_frames"].get<std::size_t>());
  // Negative and NaN thresholds are usage errors.
  for (const char* bad : {"-1", "nan"}) {
    EXPECT_EQ(test::run_cli({"extract", file, "--contact-height", bad}).code, 1);
    EXPECT_EQ(test::run_cli({"extract", file, "--contact-speed", bad}).code, 1);
  }
}

TEST(ContactPromiseCli, AloneWithMaxErrorAndRefusals) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/09_02.bvh").string();
  auto r = test::run_cli(
      {"extract", file, "--method", "optimal", "--max-contact-error", "0.5", "--max-error", "5", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LE(j["error"]["foot_slide"]["max_contact_error_cm"].get<double>(), 0.5);
  EXPECT_LE(j["error"]["position_max_cm"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(j["params"]["max_contact_error_cm"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["params"]["measured_max_contact_cm"].get<double>(),
                   j["error"]["foot_slide"]["max_contact_error_cm"].get<double>());
  // Without feet: bad input naming what was looked for.
  auto nofeet = test::run_cli({"extract", (dir / "other/full_precision_frame_time.bvh").string(), "--method",
                               "greedy", "--max-contact-error", "1"});
  EXPECT_EQ(nofeet.code, 2);
  EXPECT_NE(nofeet.err.find("no feet found"), std::string::npos) << nofeet.err;
  for (const char* bad : {"0", "-1", "nan"})
    EXPECT_EQ(test::run_cli({"extract", file, "--max-contact-error", bad}).code, 1) << bad;
  EXPECT_EQ(test::run_cli({"extract", file, "--max-contact-error", "1", "--keys", "5"}).code, 1);
}

}  // namespace
}  // namespace keypose
