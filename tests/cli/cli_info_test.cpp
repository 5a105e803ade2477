// `keypose info` (issue 2 point 8): the JSON fields of docs/cli.md with the right values, an array
// for several files, and the text form.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

TEST(CliInfo, JsonOfTheWalkHasTheContractFields) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_01.bvh").string();
  const auto r = test::run_cli({"info", "--json", file});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("file"), file);
  EXPECT_EQ(j.at("format"), "bvh");
  EXPECT_EQ(j.at("frames"), 344);
  EXPECT_EQ(j.at("frame_time").get<double>(), 0.0083333);
  EXPECT_EQ(j.at("channels"), 96);
  EXPECT_EQ(j.at("joints"), 31);
  ASSERT_EQ(j.at("joint_names").size(), 31u);
  EXPECT_EQ(j.at("joint_names")[0], "Hips");
  EXPECT_EQ(j.at("joint_names")[30], "RThumb");
  EXPECT_EQ(j.at("tpose_frame"), 0);
  // The frame time is printed as the file wrote it, not rounded or padded.
  EXPECT_NE(r.out.find("\"frame_time\": 0.0083333,"), std::string::npos) << r.out;
}

TEST(CliInfo, SeveralFilesGiveAnArrayInOrder) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string walk = (dir / "cmu/02_01.bvh").string();
  const std::string dance = (dir / "cmu-variants/max/94_01.bvh").string();
  const auto r = test::run_cli({"info", walk, dance, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].at("file"), walk);
  EXPECT_EQ(j[0].at("tpose_frame"), 0);
  EXPECT_EQ(j[1].at("file"), dance);
  EXPECT_EQ(j[1].at("frames"), 3602);
  EXPECT_EQ(j[1].at("channels"), 96);
  EXPECT_EQ(j[1].at("joints"), 31);
  EXPECT_TRUE(j[1].at("tpose_frame").is_null());
}

TEST(CliInfo, NoTposeIsNullForTheMaxFile) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto r = test::run_cli({"info", "--json", (dir / "cmu-variants/max/94_01.bvh").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("tpose_frame"));
  EXPECT_TRUE(j.at("tpose_frame").is_null());
  EXPECT_EQ(j.at("joint_names")[0], "Hips");
}

// A DirectX .x file states no unit: the JSON says null and the text "no unit", never "1 unit = 0 cm".
TEST(CliInfo, AFormatWithoutAUnitSaysSo) {
  const std::string file = "/usr/share/assimp/models/X/anim_test.x";
  if (!std::filesystem::is_regular_file(file)) GTEST_SKIP() << "assimp-testmodels not installed: " << file;
  const auto json_run = test::run_cli({"info", "--json", file});
  ASSERT_EQ(json_run.code, 0) << json_run.err;
  const auto j = nlohmann::json::parse(json_run.out);
  EXPECT_TRUE(j.at("declared_cm_per_unit").is_null());
  EXPECT_EQ(j.at("declared_unit"), "DirectX .x: the format states no unit");
  const auto text = test::run_cli({"info", file});
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("declared:     no unit (DirectX .x: the format states no unit), up +Y\n"),
            std::string::npos)
      << text.out;
  EXPECT_EQ(text.out.find("1 unit = 0 cm"), std::string::npos) << text.out;
}

TEST(CliInfo, TextOutput) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto r = test::run_cli({"info", (dir / "cmu/02_01.bvh").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("tpose_frame:  0\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames:       344\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("channels:     96\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("format:       bvh\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duration:     2.858 s (frame 0 to frame 343)\n"), std::string::npos)
      << r.out;  // 343 x 1/120 s
  EXPECT_NE(r.out.find("joints:       31 (and 7 end sites)\n"), std::string::npos) << r.out;
  const auto max = test::run_cli({"info", (dir / "cmu-variants/max/94_01.bvh").string()});
  ASSERT_EQ(max.code, 0) << max.err;
  EXPECT_NE(max.out.find("tpose_frame:  null\n"), std::string::npos) << max.out;
}

// The duration runs from the first frame to the last, (frames - 1) x frame time, as players show
// it; the end sites read as a count ("and 1 end site"). The fixture: 9 frames of 0.0083333 s,
// one End Site.
TEST(CliInfo, DurationFromFirstToLastFrameAndEndSites) {
  const std::string fixture = std::string(KEYPOSE_SOURCE_DIR) + "/tests/fixtures/bvh/canonical.bvh";
  auto r = test::run_cli({"info", "--json", fixture});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("frames"), 9);
  EXPECT_DOUBLE_EQ(j.at("duration_s").get<double>(), 8 * 0.0083333);
  r = test::run_cli({"info", fixture});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("duration:     0.067 s (frame 0 to frame 8)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("joints:       3 (and 1 end site)\n"), std::string::npos) << r.out;
}

TEST(CliInfo, SurplusFrameWarningIsShown) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto r = test::run_cli({"info", "--json", (dir / "other/Boxing_Toes.bvh").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("frames"), 3069);
  ASSERT_EQ(j.at("warnings").size(), 1u);
  EXPECT_NE(j.at("warnings")[0].get<std::string>().find(":3199:1: 1 whole frame after Frames: 3069 ignored"),
            std::string::npos)
      << j.at("warnings")[0];
}

TEST(CliInfo, MissingFileIsAnErrorLine) {
  const auto dir = test::scratch_dir("cli_info_missing");
  const std::string path = (dir / "missing.bvh").string();
  const auto r = test::run_cli({"info", path});
  EXPECT_EQ(r.code, 2);  // an input that cannot be read is bad input (docs/cli.md); 3 is for outputs
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("keypose: error: " + path + ": cannot open: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.back(), '\n');
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line";
}

}  // namespace
}  // namespace keypose
