// The quirks real BVH files have (issue 2 point 3), each as a tiny inline fixture, with the
// parsed names, channel layout and values asserted.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "io/io_support.h"
#include "keypose/bvh.h"

namespace keypose {
namespace {

using test::kTwoJointBvh;

using enum ChannelType;

// Replaces every "\n" of an LF fixture by eol.
std::string with_eol(const std::string& lf, const std::string& eol) {
  std::string out;
  for (char c : lf) {
    if (c == '\n') {
      out += eol;
    } else {
      out += c;
    }
  }
  return out;
}

Motion parse_ok(const std::string& text) {
  auto m = parse_bvh(text, "quirk.bvh");
  EXPECT_TRUE(m) << (m ? "" : m.error().located_message());
  return m ? std::move(*m) : Motion{};
}

void expect_two_joints(const Motion& m) {
  ASSERT_EQ(m.skeleton.joints.size(), 2u);
  EXPECT_EQ(m.skeleton.joints[0].name, "Hips");
  EXPECT_EQ(m.skeleton.joints[1].name, "Head");
  EXPECT_EQ(m.skeleton.joints[1].parent, 0);
  EXPECT_EQ(m.skeleton.joints[1].offset, (Vec3{0, 12, 0}));
  ASSERT_EQ(m.skeleton.joints[1].end_sites.size(), 1u);
  EXPECT_EQ(m.skeleton.joints[1].end_sites[0], (Vec3{0, 3, 0}));
  EXPECT_EQ(m.skeleton.joints[1].first_channel, 6u);
  EXPECT_EQ(m.frames, 2u);
  EXPECT_EQ(m.frame_time, 0.0083333);
  ASSERT_EQ(m.values.size(), 18u);
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(m.values[i], static_cast<double>(i + 1));
    EXPECT_EQ(m.values[9 + i], -static_cast<double>(i + 1));
  }
}

TEST(BvhQuirks, LfLineEndings) { expect_two_joints(parse_ok(kTwoJointBvh)); }

TEST(BvhQuirks, CrlfLineEndings) { expect_two_joints(parse_ok(with_eol(kTwoJointBvh, "\r\n"))); }

// The cgspeed originals: CRLF except a few rewritten lines, which end in LF.
TEST(BvhQuirks, MixedLineEndings) {
  std::string text = with_eol(kTwoJointBvh, "\r\n");
  // "ROOT Hips", "Frames:" and the first frame end in LF only.
  for (const char* line : {"ROOT Hips\r\n", "Frames: 2\r\n", "1 2 3 4 5 6 7 8 9\r\n"}) {
    const auto at = text.find(line);
    ASSERT_NE(at, std::string::npos);
    text.erase(at + std::string(line).size() - 2, 1);
  }
  expect_two_joints(parse_ok(text));
}

TEST(BvhQuirks, MixedLineEndingsKeepLineNumbersRight) {
  // CRLF everywhere: the error on the last line must be reported on line 20, column 19.
  std::string text = with_eol(kTwoJointBvh, "\r\n");
  text.replace(text.find("-7 -8 -9"), 2, "x7");
  auto m = parse_bvh(text, "mixed.bvh");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kBadNumber);
  EXPECT_EQ(m.error().line, 20u);
  EXPECT_EQ(m.error().column, 19u);
}

TEST(BvhQuirks, SpacesInsteadOfTabs) {
  std::string text;
  for (char c : kTwoJointBvh) {
    if (c == '\t') {
      text += "    ";
    } else {
      text += c;
    }
  }
  expect_two_joints(parse_ok(text));
}

TEST(BvhQuirks, TabsBetweenWordsAndNoIndentation) {
  // cgspeed 3dsMax files put some OFFSET/CHANNELS lines at column 0; values may be tab-separated.
  const std::string text =
      "HIERARCHY\nROOT\tHips\n{\nOFFSET\t0\t0\t0\nCHANNELS\t6\tXposition\tYposition\tZposition\t"
      "Zrotation\tYrotation\tXrotation \n\tJOINT Head\n\t{\nOFFSET 0 12 0\nCHANNELS 3 Zrotation "
      "Yrotation Xrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 3 0\n\t\t}\n\t}\n}\nMOTION\n"
      "Frames:\t2\nFrame Time:\t0.0083333\n1\t2\t3\t4\t5\t6\t7\t8\t9\n-1 -2 -3 -4 -5 -6 -7 -8 -9\t\n";
  expect_two_joints(parse_ok(text));
}

std::string with_motion_header(const std::string& frames_line, const std::string& time_line) {
  std::string text = kTwoJointBvh;
  text.replace(text.find("Frames: 2\n"), 10, frames_line);
  text.replace(text.find("Frame Time: 0.0083333\n"), 22, time_line);
  return text;
}

TEST(BvhQuirks, FrameTimeWithoutLeadingZero) {
  const Motion m = parse_ok(with_motion_header("Frames: 2\n", "Frame Time: .0083333\n"));
  EXPECT_EQ(m.frame_time, 0.0083333);
}

TEST(BvhQuirks, SeveralSpacesOrATabAfterFrames) {
  for (const char* header : {"Frames:    2\n", "Frames:\t2\n", "Frames: \t 2\n", "Frames : 2\n"}) {
    SCOPED_TRACE(header);
    const Motion m = parse_ok(with_motion_header(header, "Frame Time:    0.010000\n"));
    EXPECT_EQ(m.frames, 2u);
    EXPECT_EQ(m.frame_time, 0.01);
  }
}

TEST(BvhQuirks, FullPrecisionFrameTimeIsKeptExactly) {
  const Motion m = parse_ok(with_motion_header("Frames: 2\n", "Frame Time: 0.0417083750417\n"));
  EXPECT_EQ(m.frame_time, 0.0417083750417);
  EXPECT_EQ(m.frame_time, 417083750417.0 / 1e13);
}

TEST(BvhQuirks, ScientificNotationAndLeadingPlus) {
  std::string text = kTwoJointBvh;
  text.replace(text.find("1 2 3 4 5 6 7 8 9"), 17, "1e0 +2 3.0E+00 4E0 +5e-0 6.00e0 70e-1 +.8e1 9");
  text.replace(text.find("OFFSET 0 12 0"), 13, "OFFSET +0 1.2e1 -0e0");
  text.replace(text.find("Frame Time: 0.0083333"), 21, "Frame Time: 8.3333e-3");
  expect_two_joints(parse_ok(text));
}

TEST(BvhQuirks, FrameWrappedOverSeveralLines) {
  std::string text = kTwoJointBvh;
  text.replace(text.find("1 2 3 4 5 6 7 8 9\n"), 18, "1 2 3\n4 5 6\r\n\n7\n8 9\n");
  expect_two_joints(parse_ok(text));
}

TEST(BvhQuirks, AllFramesOnOneLine) {
  std::string text = kTwoJointBvh;
  text.replace(text.find("1 2 3 4 5 6 7 8 9\n"), 18, "1 2 3 4 5 6 7 8 9 ");
  expect_two_joints(parse_ok(text));
}

TEST(BvhQuirks, LowercaseEndSiteAndKeywords) {
  const std::string text =
      "hierarchy\nroot Hips\n{\n offset 0 0 0\n channels 6 xposition YPOSITION Zposition zrotation "
      "Yrotation XROTATION\n joint Head\n {\n  Offset 0 12 0\n  Channels 3 Zrotation Yrotation "
      "Xrotation\n  End site\n  {\n   OFFSET 0 3 0\n  }\n }\n}\nmotion\nframes: 2\nframe time: "
      "0.0083333\n1 2 3 4 5 6 7 8 9\n-1 -2 -3 -4 -5 -6 -7 -8 -9\n";
  const Motion m = parse_ok(text);
  expect_two_joints(m);
  EXPECT_EQ(m.skeleton.joints[0].channels[1], kYposition);
  EXPECT_EQ(m.skeleton.joints[0].channels[5], kXrotation);
}

TEST(BvhQuirks, OpeningBraceOnTheJointLine) {
  const std::string text =
      "HIERARCHY\nROOT Hips {\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Yrotation Xrotation\n\tJOINT Head{\n\t\tOFFSET 0 12 0\n\t\tCHANNELS 3 Zrotation "
      "Yrotation Xrotation\n\t\tEnd Site {\n\t\t\tOFFSET 0 3 0\n\t\t}\n\t}\n}\nMOTION\nFrames: 2\n"
      "Frame Time: 0.0083333\n1 2 3 4 5 6 7 8 9\n-1 -2 -3 -4 -5 -6 -7 -8 -9\n";
  expect_two_joints(parse_ok(text));
}

TEST(BvhQuirks, WholeJointOnOneLine) {
  const std::string text =
      "HIERARCHY ROOT Hips { OFFSET 0 0 0 CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Yrotation Xrotation\nJOINT Head { OFFSET 0 12 0 CHANNELS 3 Zrotation Yrotation Xrotation "
      "End Site { OFFSET 0 3 0 } } }\nMOTION Frames: 2 Frame Time: 0.0083333\n"
      "1 2 3 4 5 6 7 8 9\n-1 -2 -3 -4 -5 -6 -7 -8 -9\n";
  expect_two_joints(parse_ok(text));
}

TEST(BvhQuirks, JointNamesWithColonDotAndSpaces) {
  const std::string text =
      "HIERARCHY\nROOT mixamorig:Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition "
      "Zposition\n\tJOINT Left Up.Leg \t\n\t{\n\t\tOFFSET 1 0 0\n\t\tCHANNELS 1 Xrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -1 0\n\t\t}\n\t}\n\tJOINT a:b.c d{\n\t\tOFFSET -1 0 0\n"
      "\t\tCHANNELS 1 Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -1 0\n\t\t}\n\t}\n}\nMOTION\n"
      "Frames: 1\nFrame Time: 0.04\n0 1 2 3 4\n";
  const Motion m = parse_ok(text);
  ASSERT_EQ(m.skeleton.joints.size(), 3u);
  EXPECT_EQ(m.skeleton.joints[0].name, "mixamorig:Hips");
  EXPECT_EQ(m.skeleton.joints[1].name, "Left Up.Leg");
  EXPECT_EQ(m.skeleton.joints[2].name, "a:b.c d");
  EXPECT_EQ(m.skeleton.joints[2].parent, 0);
  EXPECT_EQ(m.skeleton.find("Left Up.Leg"), 1u);
  EXPECT_EQ(m.values, (std::vector<double>{0, 1, 2, 3, 4}));
}

// Every one of the six rotation orders on its own joint, so two (here six) orders in one file.
TEST(BvhQuirks, EveryRotationOrderPerJoint) {
  const std::vector<std::string> orders = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  std::string text = "HIERARCHY\nROOT Root\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n";
  for (const auto& o : orders) {
    text += "\tJOINT J" + o + "\n\t{\n\t\tOFFSET 0 1 0\n\t\tCHANNELS 3";
    for (char axis : o) text += std::string(" ") + axis + "rotation";
    text += "\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n";
  }
  text += "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n";
  for (int i = 0; i < 21; ++i) text += std::to_string(i) + " ";
  text += "\n";
  const Motion m = parse_ok(text);
  ASSERT_EQ(m.skeleton.joints.size(), 7u);
  for (std::size_t j = 0; j < orders.size(); ++j) {
    const Joint& joint = m.skeleton.joints[j + 1];
    EXPECT_EQ(joint.name, "J" + orders[j]);
    ASSERT_EQ(joint.channels.size(), 3u);
    for (std::size_t c = 0; c < 3; ++c) {
      EXPECT_TRUE(is_rotation(joint.channels[c]));
      EXPECT_EQ(channel_axis(joint.channels[c]), orders[j][c] - 'X');
    }
    EXPECT_EQ(joint.first_channel, 3 + 3 * j);
    EXPECT_EQ(m.values[joint.first_channel], static_cast<double>(3 + 3 * j));
  }
}

TEST(BvhQuirks, RotationChannelsBeforePositionChannels) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Zrotation Xrotation Yrotation "
      "Xposition Yposition Zposition\n\tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\nMOTION\nFrames: 1\n"
      "Frame Time: 0.04\n10 20 30 1 2 3\n";
  const Motion m = parse_ok(text);
  ASSERT_EQ(m.skeleton.joints.size(), 1u);
  EXPECT_EQ(m.skeleton.joints[0].channels, (std::vector<ChannelType>{kZrotation, kXrotation, kYrotation,
                                                                     kXposition, kYposition, kZposition}));
  EXPECT_EQ(m.values, (std::vector<double>{10, 20, 30, 1, 2, 3}));
}

TEST(BvhQuirks, SixChannelsOnEveryJoint) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition "
      "Yrotation Xrotation Zrotation\n\tJOINT Spine\n\t{\n\t\tOFFSET 0 1 0\n\t\tCHANNELS 6 "
      "Xposition Yposition Zposition Yrotation Xrotation Zrotation\n\t\tJOINT Head\n\t\t{\n"
      "\t\t\tOFFSET 0 1 0\n\t\t\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation "
      "Zrotation\n\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 1 0\n\t\t\t}\n\t\t}\n\t}\n}\nMOTION\n"
      "Frames: 2\nFrame Time: 0.0333333\n";
  std::string frames;
  for (int i = 0; i < 36; ++i) frames += std::to_string(i) + (i % 18 == 17 ? "\n" : " ");
  const Motion m = parse_ok(text + frames);
  ASSERT_EQ(m.skeleton.joints.size(), 3u);
  EXPECT_EQ(m.channels(), 18u);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(m.skeleton.joints[j].channels.size(), 6u);
    EXPECT_EQ(m.skeleton.joints[j].first_channel, 6 * j);
    EXPECT_EQ(m.skeleton.joints[j].parent, static_cast<int>(j) - 1);
  }
  EXPECT_EQ(m.frame(1)[17], 35.0);
  EXPECT_EQ(m.frame_time, 0.0333333);
}

TEST(BvhQuirks, JointWithoutChannelsAndSeveralEndSites) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n"
      "\tJOINT Fixed\n\t{\n\t\tOFFSET 1 2 3\n\t\tCHANNELS 0\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n"
      "\t\t}\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 2 0\n\t\t}\n\t}\n}\nMOTION\nFrames: 1\n"
      "Frame Time: 0.04\n7 8 9\n";
  const Motion m = parse_ok(text);
  ASSERT_EQ(m.skeleton.joints.size(), 2u);
  EXPECT_TRUE(m.skeleton.joints[1].channels.empty());
  ASSERT_EQ(m.skeleton.joints[1].end_sites.size(), 2u);
  EXPECT_EQ(m.skeleton.joints[1].end_sites[1], (Vec3{0, 2, 0}));
  EXPECT_EQ(m.values, (std::vector<double>{7, 8, 9}));
}

TEST(BvhQuirks, NegativeZeroAndManyDigitsReadExactly) {
  std::string text = kTwoJointBvh;
  text.replace(text.find("-1 -2 -3 -4 -5 -6 -7 -8 -9"), 26,
               "-0.0000 -2 -3 -4 -5 -6 -7 -8 0.12345678901234567890123");
  const Motion m = parse_ok(text);
  EXPECT_EQ(m.values[9], 0.0);
  EXPECT_TRUE(std::signbit(m.values[9]));
  EXPECT_EQ(m.values[17], 0.12345678901234567890123);
}

TEST(BvhQuirks, ZeroFrames) {
  std::string text = kTwoJointBvh;
  text = text.substr(0, text.find("Frames:")) + "Frames: 0\nFrame Time: 0.01\n";
  const Motion m = parse_ok(text);
  EXPECT_EQ(m.frames, 0u);
  EXPECT_TRUE(m.values.empty());
}

}  // namespace
}  // namespace keypose
