// keypose convert: AMC (and BVH) to BVH, checked by reading the output back with our reader and
// with assimp's command-line tool (assimp-utils), when it is installed.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "cli/cli_support.h"
#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/io.h"
#include "keypose/kinematics.h"
#include "test_support.h"

namespace keypose {
namespace {

double worst_position_difference(const Motion& a, const Motion& b) {
  const std::vector<Vec3> pa = world_positions(a).value();
  const std::vector<Vec3> pb = world_positions(b).value();
  EXPECT_EQ(pa.size(), pb.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(pa.size(), pb.size()); ++i) {
    worst = std::max(worst, std::hypot(pa[i].x - pb[i].x, pa[i].y - pb[i].y, pa[i].z - pb[i].z));
  }
  return worst;
}

// Runs a shell command and returns what it printed (stdout and stderr).
std::string run_command(const std::string& command) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

// The integer after "label" in assimp's report, or -1.
long assimp_count(const std::string& report, const std::string& label) {
  const auto at = report.find(label);
  if (at == std::string::npos) return -1;
  std::istringstream in(report.substr(at + label.size()));
  long v = -1;
  in >> v;
  return v;
}

TEST(CliConvert, AmcToBvhReadsBackWithTheSamePositions) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto out_dir = test::scratch_dir("convert_amc");
  const auto out = out_dir / "02_01.bvh";
  const auto r = test::run_cli({"convert", (dir / "cmu-asf/02_01.amc").string(), out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("343 frames, 31 joints, 96 channels, 120 fps (default"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("02.asf"), std::string::npos) << r.out;
  auto back = read_bvh(out);
  ASSERT_TRUE(back) << back.error().located_message();
  auto original = read_asf_amc(dir / "cmu-asf/02.asf", dir / "cmu-asf/02_01.amc");
  ASSERT_TRUE(original);
  EXPECT_EQ(back->frames, 343u);
  EXPECT_EQ(back->skeleton.joints.size(), 31u);
  EXPECT_EQ(back->channels(), 96u);
  EXPECT_EQ(back->skeleton.end_site_count(), 7u);
  EXPECT_DOUBLE_EQ(back->frame_time, 1.0 / 120.0);
  for (std::size_t j = 0; j < 31; ++j)
    EXPECT_EQ(back->skeleton.joints[j].name, original->skeleton.joints[j].name);
  // 6 decimals: each value is rounded by at most 5e-7 (units or degrees); over the ~20 units of
  // a chain and its ~15 angles that stays below 1e-5 units.
  EXPECT_LT(worst_position_difference(*original, *back), 1e-5);
}

TEST(CliConvert, DecimalsAndFpsOptions) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto out = test::scratch_dir("convert_opts") / "o.bvh";
  const auto r = test::run_cli({"convert", (dir / "cmu-asf/35_01.amc").string(), out.string(), "--skeleton",
                                (dir / "cmu-asf/35.asf").string(), "--fps", "60", "--decimals", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("60 fps"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("default"), std::string::npos) << r.out;
  auto back = read_bvh(out);
  ASSERT_TRUE(back) << back.error().located_message();
  EXPECT_EQ(back->frames, 358u);
  EXPECT_DOUBLE_EQ(back->frame_time, 1.0 / 60.0);
  auto text = read_file(out);
  ASSERT_TRUE(text);
  EXPECT_NE(text->find("CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation"),
            std::string::npos);
  const auto motion_at = text->find("Frame Time:");
  const std::string first_frame = text->substr(text->find('\n', motion_at) + 1, 40);
  EXPECT_EQ(first_frame.substr(0, first_frame.find(' ')).size() - first_frame.find('.'), 3u) << first_frame;
  // 2 decimals still lands within a few hundredths of a unit (about 1 mm).
  auto original = read_asf_amc(dir / "cmu-asf/35.asf", dir / "cmu-asf/35_01.amc", 60.0);
  ASSERT_TRUE(original);
  EXPECT_LT(worst_position_difference(*original, *back), 0.05);
}

TEST(CliConvert, BvhToBvhRewrites) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto out = test::scratch_dir("convert_bvh") / "rewritten.bvh";
  const auto r = test::run_cli({"convert", (dir / "cmu/02_01.bvh").string(), out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("default"), std::string::npos) << r.out;
  auto a = read_bvh(dir / "cmu/02_01.bvh");
  auto b = read_bvh(out);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->frames, b->frames);
  ASSERT_EQ(a->values.size(), b->values.size());
  double worst = 0;
  for (std::size_t i = 0; i < a->values.size(); ++i)
    worst = std::max(worst, std::fabs(a->values[i] - b->values[i]));
  EXPECT_LT(worst, 1e-9);  // the input has 4 decimals, the output 6
  EXPECT_DOUBLE_EQ(a->frame_time, b->frame_time);
}

TEST(CliConvert, RefusesToOverwriteAnInputAndBadOptions) {
  const auto dir = test::scratch_dir("convert_refuse");
  const std::string bvh =
      "HIERARCHY\nROOT r\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n"
      "\tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n1 2 3\n";
  { std::ofstream(dir / "in.bvh") << bvh; }
  const auto same = test::run_cli({"convert", (dir / "in.bvh").string(), (dir / "in.bvh").string()});
  EXPECT_EQ(same.code, 1);  // a usage error, as in every command (docs/cli.md)
  EXPECT_NE(same.err.find("keypose: error:"), std::string::npos);
  auto text = read_file(dir / "in.bvh");
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, bvh);
  // Through another spelling of the same path.
  const auto dotted = test::run_cli({"convert", (dir / "in.bvh").string(), (dir / "." / "in.bvh").string()});
  EXPECT_EQ(dotted.code, 1);
  EXPECT_EQ(test::run_cli({"convert", (dir / "in.bvh").string(), (dir / "o.txt").string()}).code, 1);
  EXPECT_EQ(
      test::run_cli({"convert", (dir / "in.bvh").string(), (dir / "o.bvh").string(), "--fps", "30"}).code, 2);
  EXPECT_EQ(
      test::run_cli({"convert", (dir / "in.bvh").string(), (dir / "o.bvh").string(), "--decimals", "18"})
          .code,
      1);
  EXPECT_EQ(test::run_cli({"convert", (dir / "in.bvh").string()}).code, 1);
  // Unreadable input: 2; unwritable output: 3.
  EXPECT_EQ(test::run_cli({"convert", (dir / "missing.amc").string(), (dir / "o.bvh").string()}).code, 2);
  const auto unwritable =
      test::run_cli({"convert", (dir / "in.bvh").string(), (dir / "no/such/dir/o.bvh").string()});
  EXPECT_EQ(unwritable.code, 3) << unwritable.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.bvh"));
}

TEST(CliConvert, AmcWithoutItsSkeletonIsAClearError) {
  const auto dir = test::scratch_dir("convert_noasf");
  { std::ofstream(dir / "09_01.amc") << "1\nroot 0 0 0 0 0 0\n"; }
  const auto r = test::run_cli({"convert", (dir / "09_01.amc").string(), (dir / "o.bvh").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find((dir / "09.asf").string()), std::string::npos) << r.err;
}

// assimp reads the converted file: 31 joints + 7 end sites = 38 nodes, one animation with a
// channel per joint.
TEST(CliConvert, AssimpReadsTheConvertedFile) {
  KEYPOSE_REQUIRE_DATA(dir);
  if (!std::filesystem::exists("/usr/bin/assimp"))
    GTEST_SKIP() << "assimp command (Debian assimp-utils) not installed";
  const auto out = test::scratch_dir("convert_assimp") / "02_01.bvh";
  const auto r = test::run_cli({"convert", (dir / "cmu-asf/02_01.amc").string(), out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string report = run_command("/usr/bin/assimp info '" + out.string() + "'");
  EXPECT_EQ(assimp_count(report, "Nodes:"), 38) << report;
  EXPECT_EQ(assimp_count(report, "Animations:"), 1) << report;
  EXPECT_EQ(assimp_count(report, "Animation Channels:"), 31) << report;
  EXPECT_NE(report.find("lfemur"), std::string::npos);
}

}  // namespace
}  // namespace keypose
