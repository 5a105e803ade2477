// ASF/AMC reader: what each part of the formats means, on tiny inline fixtures, and the real
// CMU pairs in ../shared/data/cmu-asf. The Motion built from them is checked against the Acclaim
// definition of a pose, computed here independently of the reader (see acclaim_pose below).
// Its command-line cases, moved here from tests/io/asf_amc_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "keypose/asf_amc.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

TEST(AsfAmcData, InfoCommandSaysWhichSkeletonAndFpsWereUsed) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto r = test::run_cli({"info", (dir / "cmu-asf/35_01.amc").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "asf/amc");
  EXPECT_EQ(j["frames"], 358);
  EXPECT_EQ(j["skeleton_file"], (dir / "cmu-asf/35.asf").string());
  EXPECT_EQ(j["fps_defaulted"], true);
  EXPECT_EQ(j["fps"], 120.0);
  const auto t = test::run_cli({"info", (dir / "cmu-asf/35_01.amc").string(), "--skeleton",
                                (dir / "cmu-asf/35.asf").string(), "--fps", "60"});
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("35.asf"), std::string::npos);
  EXPECT_NE(t.out.find("60 fps"), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find("default"), std::string::npos) << t.out;
}

}  // namespace
}  // namespace keypose
