// BVH writer (issue 2 point 5): write -> read gives the same skeleton and the values to the
// written precision; writes are atomic and never replace an input.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/io.h"
#include "test_support.h"

namespace keypose {
namespace {

namespace fs = std::filesystem;

// |a - b| within half a unit of the last written digit (plus the double rounding of the
// printed decimal itself); exact at kBvhExactDecimals.
void expect_close(double a, double b, int decimals, const char* what) {
  if (decimals >= kBvhExactDecimals) {
    ASSERT_EQ(a, b) << what;
    return;
  }
  const double tolerance =
      0.5 * std::pow(10.0, -decimals) + 4 * std::numeric_limits<double>::epsilon() * std::abs(a);
  ASSERT_LE(std::abs(a - b), tolerance) << what << ": " << a << " vs " << b;
}

void expect_same_motion(const Motion& a, const Motion& b, int decimals) {
  ASSERT_EQ(a.skeleton.joints.size(), b.skeleton.joints.size());
  for (std::size_t i = 0; i < a.skeleton.joints.size(); ++i) {
    const Joint& ja = a.skeleton.joints[i];
    const Joint& jb = b.skeleton.joints[i];
    SCOPED_TRACE(ja.name);
    ASSERT_EQ(ja.name, jb.name);
    ASSERT_EQ(ja.parent, jb.parent);
    ASSERT_EQ(ja.channels, jb.channels);
    ASSERT_EQ(ja.first_channel, jb.first_channel);
    expect_close(ja.offset.x, jb.offset.x, decimals, "offset x");
    expect_close(ja.offset.y, jb.offset.y, decimals, "offset y");
    expect_close(ja.offset.z, jb.offset.z, decimals, "offset z");
    ASSERT_EQ(ja.end_sites.size(), jb.end_sites.size());
    for (std::size_t e = 0; e < ja.end_sites.size(); ++e) {
      expect_close(ja.end_sites[e].x, jb.end_sites[e].x, decimals, "end site x");
      expect_close(ja.end_sites[e].y, jb.end_sites[e].y, decimals, "end site y");
      expect_close(ja.end_sites[e].z, jb.end_sites[e].z, decimals, "end site z");
    }
  }
  ASSERT_EQ(a.frames, b.frames);
  ASSERT_EQ(a.frame_time, b.frame_time);  // always written exactly
  ASSERT_EQ(a.values.size(), b.values.size());
  for (std::size_t i = 0; i < a.values.size(); ++i) expect_close(a.values[i], b.values[i], decimals, "value");
}

TEST(BvhWriter, RoundTripOfEveryDataFileAtDecimals2And6And17) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto rows = test::manifest_files(dir, ".bvh");
  ASSERT_GE(rows.size(), 40u);
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto original = read_bvh(dir / row.file);
    ASSERT_TRUE(original) << original.error().located_message();
    for (int decimals : {2, 6, 17}) {
      SCOPED_TRACE(decimals);
      const std::string text = format_bvh(*original, {decimals}).value();
      auto back = parse_bvh(text, "written.bvh");
      ASSERT_TRUE(back) << back.error().located_message();
      EXPECT_TRUE(back->warnings.empty());
      expect_same_motion(*original, *back, decimals);
    }
  }
}

// Values the data files do not have: small magnitudes with all 17 significant digits, -0,
// the extremes of double, and names with spaces, several roots and several end sites.
TEST(BvhWriter, ExactRoundTripOfHardValues) {
  Motion m;
  m.frame_time = 0.0417083750417;
  Joint root;
  root.name = "mixamorig:Hips";
  root.offset = {1.0 / 3.0, -0.0, 1e-300};
  root.channels = {ChannelType::kZrotation, ChannelType::kXposition};
  root.first_channel = 0;
  Joint child;
  child.name = "Left Up.Leg";
  child.parent = 0;
  child.offset = {0.1, 0.2, 0.3};
  child.channels = {ChannelType::kYrotation};
  child.first_channel = 2;
  child.end_sites = {{0, 1, 0}, {0, 2, 0}};
  Joint second_root;
  second_root.name = "Prop";
  second_root.channels = {ChannelType::kXposition};
  second_root.first_channel = 3;
  second_root.end_sites = {{1, 0, 0}};
  m.skeleton.joints = {root, child, second_root};
  m.frames = 2;
  m.values = {1.2345678901234567e-3,
              -0.0,
              1.7976931348623157e308,
              4.9406564584124654e-324,
              123456789.123456789,
              -1e-5,
              2.0 / 3.0,
              0.1 + 0.2};
  const std::string text = format_bvh(m, {kBvhExactDecimals}).value();
  auto back = parse_bvh(text, "hard.bvh");
  ASSERT_TRUE(back) << back.error().located_message() << "\n" << text;
  expect_same_motion(m, *back, kBvhExactDecimals);
  EXPECT_TRUE(std::signbit(back->values[1]));
  // Fixed decimals round: 2 decimals of 2/3 is 0.67.
  auto two = parse_bvh(format_bvh(m, {2}).value(), "two.bvh");
  ASSERT_TRUE(two);
  EXPECT_EQ(two->values[6], 0.67);
  expect_same_motion(m, *two, 2);
}

TEST(BvhWriter, LayoutIsTabsLfAndOneFramePerLine) {
  Motion m;
  m.frame_time = 0.0083333;
  Joint root;
  root.name = "Hips";
  root.channels = {ChannelType::kXposition, ChannelType::kZrotation};
  root.end_sites = {{0, 1, 0}};
  m.skeleton.joints = {root};
  m.frames = 2;
  m.values = {1, 2, 3, 4.5};
  EXPECT_EQ(format_bvh(m, {2}).value(),
            "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0.00 0.00 0.00\n\tCHANNELS 2 Xposition Zrotation\n"
            "\tEnd Site\n\t{\n\t\tOFFSET 0.00 1.00 0.00\n\t}\n}\nMOTION\nFrames: 2\n"
            "Frame Time: 0.0083333\n1.00 2.00\n3.00 4.50\n");
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename());
  return out;
}

Motion tiny_motion() {
  auto m = parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n5\n",
      "tiny.bvh");
  EXPECT_TRUE(m);
  return m ? *m : Motion{};
}

TEST(BvhWriter, WriteIsAtomicAndLeavesNoTemporary) {
  const auto dir = test::scratch_dir("bvh_writer_atomic");
  const Motion m = tiny_motion();
  const fs::path out = dir / "out.bvh";
  ASSERT_TRUE(write_bvh(m, out));
  EXPECT_EQ(files_in(dir), std::vector<fs::path>{"out.bvh"});
  // Replacing an existing output: the new content, still one file.
  std::ofstream(out) << "old content";
  ASSERT_TRUE(write_bvh(m, out, {3}));
  EXPECT_EQ(files_in(dir), std::vector<fs::path>{"out.bvh"});
  auto back = read_bvh(out);
  ASSERT_TRUE(back) << back.error().located_message();
  EXPECT_EQ(back->values, std::vector<double>{5});
}

TEST(BvhWriter, WriteToAMissingFolderIsAnIoErrorAndLeavesNothing) {
  const auto dir = test::scratch_dir("bvh_writer_missing");
  const fs::path out = dir / "no" / "such" / "folder" / "out.bvh";
  auto r = write_bvh(tiny_motion(), out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  EXPECT_EQ(r.error().file, out.string());
  EXPECT_TRUE(files_in(dir).empty());
  EXPECT_FALSE(fs::exists(dir / "no"));
}

TEST(BvhWriter, WriteOverADirectoryFailsAndKeepsIt) {
  const auto dir = test::scratch_dir("bvh_writer_dir");
  fs::create_directory(dir / "taken.bvh");
  auto r = write_bvh(tiny_motion(), dir / "taken.bvh");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  EXPECT_TRUE(fs::is_directory(dir / "taken.bvh"));
  EXPECT_EQ(files_in(dir), std::vector<fs::path>{"taken.bvh"}) << "the temporary was removed";
}

}  // namespace
}  // namespace keypose
