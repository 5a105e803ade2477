// Every .bvh under the data folder reads, and its frames, channels and joints equal the manifest.

#include <gtest/gtest.h>

#include <charconv>

#include "keypose/bvh.h"
#include "keypose/tpose.h"
#include "test_support.h"

namespace keypose {
namespace {

TEST(BvhData, EveryFileMatchesTheManifest) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto rows = test::manifest_files(dir, ".bvh");
  ASSERT_GE(rows.size(), 40u) << "manifest lists fewer BVH files than expected";
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto m = read_bvh(dir / row.file);
    ASSERT_TRUE(m) << m.error().located_message();
    ASSERT_TRUE(row.frames && row.channels && row.joints);
    EXPECT_EQ(m->frames, static_cast<std::size_t>(*row.frames));
    EXPECT_EQ(m->channels(), static_cast<std::size_t>(*row.channels));
    EXPECT_EQ(m->skeleton.joints.size(), static_cast<std::size_t>(*row.joints));
    EXPECT_EQ(m->values.size(), m->frames * m->channels());
    // The frame time exactly as the manifest spells it (".0083333", "0.0417083750417").
    double manifest_time = 0;
    const char* ft = row.frame_time.data();
    ASSERT_EQ(std::from_chars(ft, ft + row.frame_time.size(), manifest_time).ec, std::errc{});
    EXPECT_EQ(m->frame_time, manifest_time);
    // Only Boxing_Toes.bvh has something to warn about (its surplus frame).
    EXPECT_EQ(m->warnings.size(), row.file == "other/Boxing_Toes.bvh" ? 1u : 0u);
    for (const Joint& j : m->skeleton.joints) {
      EXPECT_FALSE(j.name.empty());
      EXPECT_LT(j.parent, static_cast<int>(&j - m->skeleton.joints.data())) << "parent before child";
    }
  }
}

// The cgspeed conversions (cmu/, daz/, pirouette) put a T-pose at frame 0; the others have none.
TEST(BvhData, TposeFrameIsDetectedExactlyOnTheCgspeedFiles) {
  KEYPOSE_REQUIRE_DATA(dir);
  for (const auto& row : test::manifest_files(dir, ".bvh")) {
    SCOPED_TRACE(row.file);
    auto m = read_bvh(dir / row.file);
    ASSERT_TRUE(m) << m.error().located_message();
    const bool expect_tpose = row.file.starts_with("cmu/") || row.file.starts_with("cmu-variants/daz/") ||
                              row.file == "other/pirouette.bvh";
    const auto tpose = detect_tpose(*m).value();
    if (expect_tpose) {
      ASSERT_TRUE(tpose.has_value());
      EXPECT_EQ(*tpose, 0u);
    } else {
      EXPECT_FALSE(tpose.has_value());
    }
  }
}

TEST(BvhData, BoxingToesSurplusFrameIsReportedNotSilentlyDropped) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto m = read_bvh(dir / "other/Boxing_Toes.bvh");
  ASSERT_TRUE(m) << m.error().located_message();
  EXPECT_EQ(m->frames, 3069u);
  ASSERT_EQ(m->warnings.size(), 1u);
  EXPECT_EQ(m->warnings[0].line, 3199u);
  BvhReadOptions strict;
  strict.allow_surplus_frames = false;
  auto s = read_bvh(dir / "other/Boxing_Toes.bvh", strict);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kFrameCount);
  EXPECT_EQ(s.error().line, 3199u);
  EXPECT_EQ(s.error().column, 1u);
}

TEST(BvhData, FirstValuesOfTheWalkAreExact) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto m = read_bvh(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(m) << m.error().located_message();
  // Frame 1 (the first captured frame) as printed in the file.
  const auto f = m->frame(1);
  EXPECT_DOUBLE_EQ(f[0], 10.4194);
  EXPECT_DOUBLE_EQ(f[3], -3.0091);
  EXPECT_DOUBLE_EQ(f[9], -18.0446);
  EXPECT_EQ(m->skeleton.joints[5].name, "LeftToeBase");
  EXPECT_EQ(m->skeleton.joints[5].end_sites.size(), 1u);
  EXPECT_EQ(m->skeleton.joints[0].channels.size(), 6u);
  EXPECT_EQ(m->skeleton.joints[0].channels[3], ChannelType::kZrotation);
}

}  // namespace
}  // namespace keypose
