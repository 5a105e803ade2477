// Feature vector (paper Sec. 2) and cosine similarity (Eq. 1).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/load.h"
#include "test_support.h"

namespace keypose {
namespace {

// Root with 6 channels, a spine, and a toe joint that the presets do not know.
constexpr const char* kTiny = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Spine
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT Toe
    {
      OFFSET 0 1 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      End Site
      {
        OFFSET 0 1 0
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.1
1 2 3 4 5 6 7 8 9 10 11 12
13 14 15 16 17 18 19 20 21 22 23 24
)";

std::vector<std::size_t> all_frames(const Motion& m) {
  std::vector<std::size_t> f(m.frames);
  std::iota(f.begin(), f.end(), std::size_t{0});
  return f;
}

TEST(Features, NoPresetFitsKeepsEveryJointButRootTranslation) {
  auto m = parse_bvh(kTiny, "tiny.bvh");
  ASSERT_TRUE(m) << m.error().located_message();
  auto fm = extract_features(*m, all_frames(*m));
  ASSERT_TRUE(fm);
  EXPECT_EQ(fm->preset, "none");
  EXPECT_EQ(fm->dims, 9u);
  EXPECT_EQ(fm->rows, 2u);
  // Row 0: root rotations 4 5 6, Spine 7 8 9, Toe 10 11 12.
  const std::vector<double> row0(fm->row(0).begin(), fm->row(0).end());
  EXPECT_EQ(row0, (std::vector<double>{4, 5, 6, 7, 8, 9, 10, 11, 12}));
  EXPECT_EQ(fm->columns[0].motion_column, 3u);
  EXPECT_EQ(fm->columns[0].channel, ChannelType::kZrotation);
}

TEST(Features, ExplicitExclusionAndRootTranslationOption) {
  auto m = parse_bvh(kTiny, "tiny.bvh");
  ASSERT_TRUE(m);
  FeatureOptions o;
  o.exclude_joints = {"Toe"};
  o.drop_root_translation = false;
  const std::vector<std::size_t> frames{1};
  auto fm = extract_features(*m, frames, o);
  ASSERT_TRUE(fm);
  EXPECT_EQ(fm->preset, "");
  EXPECT_EQ(fm->dims, 9u);
  const std::vector<double> row(fm->row(0).begin(), fm->row(0).end());
  EXPECT_EQ(row, (std::vector<double>{13, 14, 15, 16, 17, 18, 19, 20, 21}));
  EXPECT_EQ(fm->source_frames, (std::vector<std::size_t>{1}));
}

TEST(Features, UnknownExcludedJointIsAnError) {
  auto m = parse_bvh(kTiny, "tiny.bvh");
  ASSERT_TRUE(m);
  FeatureOptions o;
  o.exclude_joints = {"LeftThumb"};
  auto fm = extract_features(*m, all_frames(*m), o);
  ASSERT_FALSE(fm);
  EXPECT_EQ(fm.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(fm.error().message.find("LeftThumb"), std::string::npos);
}

TEST(Cosine, ValuesAndZeroVectors) {
  const std::vector<double> a{1, 0, 0};
  const std::vector<double> b{0, 2, 0};
  const std::vector<double> c{-3, 0, 0};
  const std::vector<double> d{2, 2, 0};
  const std::vector<double> zero{0, 0, 0};
  EXPECT_DOUBLE_EQ(cosine_similarity(a, a).value(), 1.0);
  EXPECT_DOUBLE_EQ(cosine_similarity(a, b).value(), 0.0);
  EXPECT_DOUBLE_EQ(cosine_similarity(a, c).value(), -1.0);
  EXPECT_NEAR(cosine_similarity(a, d).value(), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(cosine_similarity(zero, zero).value(), 1.0);
  EXPECT_EQ(cosine_similarity(zero, a).value(), 0.0);
  EXPECT_EQ(cosine_similarity(a, zero).value(), 0.0);
  EXPECT_FALSE(std::isnan(cosine_similarity(zero, zero).value()));
}

// The similarity matrix of frames in the order given: the cosines of their feature rows
// (rotations 4..12 and 16..24 of kTiny), 1 on the diagonal, symmetric; a frame past the motion is
// refused by name.
TEST(Features, SimilarityMatrixOfFramesInTheOrderGiven) {
  auto m = parse_bvh(kTiny, "tiny.bvh");
  ASSERT_TRUE(m) << m.error().located_message();
  const std::vector<std::size_t> frames{1, 0, 1};
  auto s = similarity_matrix(*m, frames);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->frames, frames);
  EXPECT_EQ(s->dims, 9u);
  EXPECT_EQ(s->preset, "none");
  ASSERT_EQ(s->values.size(), 9u);
  double dot = 0, n0 = 0, n1 = 0;
  for (int i = 0; i < 9; ++i) {
    dot += (4.0 + i) * (16.0 + i);
    n0 += (4.0 + i) * (4.0 + i);
    n1 += (16.0 + i) * (16.0 + i);
  }
  const double cos01 = dot / (std::sqrt(n0) * std::sqrt(n1));
  EXPECT_NEAR(s->at(0, 1), cos01, 1e-15);
  EXPECT_EQ(s->at(0, 1), s->at(1, 0));
  EXPECT_NEAR(s->at(0, 2), 1.0, 1e-15);  // the same frame twice
  for (std::size_t a = 0; a < 3; ++a) EXPECT_NEAR(s->at(a, a), 1.0, 1e-15) << a;
  const std::vector<std::size_t> past{0, 2};
  auto refused = similarity_matrix(*m, past);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().message, "frame 2 is beyond the last frame 1");
}

struct PresetCase {
  const char* file;
  const char* preset;
  std::size_t dims;
};

TEST(Features, PresetPickedFromJointNamesOnRealData) {
  KEYPOSE_REQUIRE_DATA(dir);
  const PresetCase cases[] = {
      {"cmu/02_01.bvh", "cgspeed-motionbuilder", 69},
      {"cmu-variants/max/131_01.bvh", "cgspeed-3dsmax", 69},
      {"cmu-variants/amc2bvh/16_01.bvh", "cmu-asf", 69},
      {"cmu-variants/daz/13_13.bvh", "cgspeed-daz", 63},
  };
  for (const PresetCase& c : cases) {
    auto loaded = load_motion(dir / c.file);
    ASSERT_TRUE(loaded) << loaded.error().located_message();
    const std::vector<std::size_t> frames{0, 1};
    auto fm = extract_features(loaded->motion, frames);
    ASSERT_TRUE(fm) << c.file;
    EXPECT_EQ(fm->preset, c.preset) << c.file;
    EXPECT_EQ(fm->dims, c.dims) << c.file;
    // No root position channel and no excluded joint among the columns.
    for (const FeatureColumn& col : fm->columns) {
      EXPECT_TRUE(is_rotation(col.channel)) << c.file;
      const std::string& name = loaded->motion.skeleton.joints[col.joint].name;
      EXPECT_EQ(std::count(fm->excluded_joints.begin(), fm->excluded_joints.end(), name), 0) << name;
    }
  }
}

}  // namespace
}  // namespace keypose

namespace keypose {
namespace {

// The README's first command runs on Debian's copy of CMU 01_01 (assimp-testmodels), the 2008
// release with LFingers/RFingers: it must get the paper's 69 dims, not the "none" preset.
TEST(Features, Cgspeed2008NamingOfDebiansSampleGets69Dims) {
  const std::filesystem::path sample = "/usr/share/assimp/models/BVH/01_01.bvh";
  if (!std::filesystem::exists(sample)) GTEST_SKIP() << "assimp-testmodels not installed: " << sample;
  auto loaded = load_motion(sample);
  ASSERT_TRUE(loaded) << loaded.error().located_message();
  const std::vector<std::size_t> frames{0, 1};
  auto fm = extract_features(loaded->motion, frames);
  ASSERT_TRUE(fm);
  EXPECT_EQ(fm->preset, "cgspeed-motionbuilder-2008");
  EXPECT_EQ(fm->dims, 69u);
}

}  // namespace
}  // namespace keypose
