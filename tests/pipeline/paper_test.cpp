// The paper's numbers on the real data (Li et al., Table 2 walk row) and the pipeline around them.

#include <gtest/gtest.h>

#include <vector>

#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "test_support.h"

namespace keypose {
namespace {

Extraction run(const std::filesystem::path& file, const ExtractOptions& options = {}) {
  auto loaded = load_motion(file);
  EXPECT_TRUE(loaded) << loaded.error().located_message();
  auto ex = extract_keys(loaded->motion, options);
  EXPECT_TRUE(ex) << ex.error().located_message();
  return std::move(*ex);
}

TEST(Paper, WalkGivesTableTwoRow) {
  KEYPOSE_REQUIRE_DATA(dir);
  const Extraction ex = run(dir / "cmu/02_01.bvh");
  EXPECT_EQ(ex.frames_in_file, 344u);
  EXPECT_EQ(ex.skipped_frames, (std::vector<std::size_t>{0}));
  EXPECT_EQ(ex.first_frame, 1u);
  EXPECT_EQ(ex.analysed.frames, 343u);  // paper: 343
  EXPECT_EQ(ex.features.dims, 69u);
  EXPECT_EQ(ex.features.preset, "cgspeed-motionbuilder");
  // Paper: 20 key frames, 5.83 %. Steps 1-5 give 19; the last frame is the 20th.
  EXPECT_EQ(ex.file_keys(), (std::vector<std::size_t>{1,   22,  36,  54,  89,  101, 119, 157, 170, 186,
                                                      202, 220, 230, 244, 259, 289, 303, 319, 336, 343}));
  EXPECT_TRUE(ex.selection.last_key_added);
  EXPECT_NEAR(ex.compression_ratio_pct(), 5.8309037900874632, 1e-12);
  EXPECT_NEAR(ex.paper_E, 375.25082819755568, 1e-8);
  EXPECT_NEAR(ex.feature_E, 340.41465853005053, 1e-8);
  ASSERT_EQ(ex.reconstructed.frames, 343u);
  for (std::size_t k : ex.selection.keys) {
    for (std::size_t c = 0; c < ex.analysed.channels(); ++c)
      ASSERT_EQ(ex.reconstructed.frame(k)[c], ex.analysed.frame(k)[c]);
  }
}

TEST(Paper, KeepTposeAddsFrameZeroAsAKey) {
  KEYPOSE_REQUIRE_DATA(dir);
  ExtractOptions o;
  o.keep_tpose = true;
  const Extraction ex = run(dir / "cmu/02_01.bvh", o);
  EXPECT_TRUE(ex.skipped_frames.empty());
  EXPECT_EQ(ex.analysed.frames, 344u);
  const auto keys = ex.file_keys();
  ASSERT_EQ(keys.size(), 21u);
  EXPECT_EQ(keys[0], 0u);
  EXPECT_EQ(keys[1], 1u);  // the T-pose is far from the first captured pose
}

TEST(Paper, TableTwoOtherMotions) {
  KEYPOSE_REQUIRE_DATA(dir);
  struct Row {
    const char* file;
    std::size_t frames;
    std::size_t keys;
    double E;
  };
  const Row rows[] = {
      {"cmu/02_03.bvh", 173, 13, 379.51672665145929},
      {"cmu/02_04.bvh", 483, 19, 487.07117219616072},
      {"cmu-variants/daz/10_01.bvh", 801, 29, 865.88981924823008},
      {"cmu-variants/daz/13_13.bvh", 439, 29, 1276.0684116309976},
  };
  for (const Row& r : rows) {
    const Extraction ex = run(dir / r.file);
    EXPECT_EQ(ex.analysed.frames, r.frames) << r.file;
    EXPECT_EQ(ex.selection.keys.size(), r.keys) << r.file;
    EXPECT_NEAR(ex.paper_E, r.E, 1e-6 * r.E) << r.file;
  }
}

TEST(Paper, KeyBudgetAndRatio) {
  KEYPOSE_REQUIRE_DATA(dir);
  ExtractOptions o;
  o.budget = KeyBudget::keys(20);
  const Extraction ex = run(dir / "cmu/02_01.bvh", o);
  EXPECT_EQ(ex.selection.keys.size(), 20u);
  EXPECT_EQ(key_count_for_ratio(5.83, 343), 20u);
  EXPECT_EQ(key_count_for_ratio(0.1, 343), 2u);
  EXPECT_EQ(key_count_for_ratio(100, 343), 343u);
  ExtractOptions u;
  u.method = "uniform";
  u.budget = KeyBudget::ratio(10.0);
  const Extraction uni = run(dir / "cmu/02_01.bvh", u);
  EXPECT_EQ(uni.selection.keys.size(), 34u);
  EXPECT_EQ(uni.selection.method, "uniform");
}

// extract_keys(Motion&&) takes the frames over instead of copying them: the same extraction,
// bit for bit, with and without a T-pose to drop; the motion is left empty. Its checks leave the
// motion untouched when they fail.
TEST(Paper, MovedMotionGivesTheSameExtraction) {
  KEYPOSE_REQUIRE_DATA(dir);
  for (const bool keep_tpose : {false, true}) {
    auto loaded = load_motion(dir / "cmu/02_01.bvh");
    ASSERT_TRUE(loaded);
    ExtractOptions o;
    o.keep_tpose = keep_tpose;
    auto copied = extract_keys(loaded->motion, o);
    ASSERT_TRUE(copied);
    auto moved = extract_keys(std::move(loaded->motion), o);
    ASSERT_TRUE(moved);
    EXPECT_EQ(loaded->motion.frames, 0u);  // NOLINT(bugprone-use-after-move): left empty, documented
    EXPECT_TRUE(loaded->motion.values.empty());
    EXPECT_EQ(moved->first_frame, copied->first_frame);
    EXPECT_EQ(moved->analysed.frames, copied->analysed.frames);
    EXPECT_EQ(moved->analysed.values, copied->analysed.values);
    EXPECT_EQ(moved->analysed.format, copied->analysed.format);
    EXPECT_EQ(moved->analysed.frame_time, copied->analysed.frame_time);
    EXPECT_EQ(moved->selection.keys, copied->selection.keys);
    EXPECT_EQ(moved->reconstructed.values, copied->reconstructed.values);
    EXPECT_EQ(moved->paper_E, copied->paper_E);
    EXPECT_EQ(moved->feature_E, copied->feature_E);
  }
  auto loaded = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(loaded);
  ExtractOptions bad_method;
  bad_method.method = "nope";
  EXPECT_FALSE(extract_keys(std::move(loaded->motion), bad_method));
  EXPECT_EQ(loaded->motion.frames, 344u);  // NOLINT(bugprone-use-after-move): untouched by a failed check
  EXPECT_EQ(loaded->motion.values.size(), 344u * 96u);
}

TEST(Paper, PipelineErrors) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(loaded);
  ExtractOptions bad_method;
  bad_method.method = "nope";
  EXPECT_FALSE(extract_keys(loaded->motion, bad_method));
  ExtractOptions bad_alpha;
  bad_alpha.selector.cosine.alpha = 1.0;
  EXPECT_FALSE(extract_keys(loaded->motion, bad_alpha));
  ExtractOptions bad_ratio;
  bad_ratio.budget = KeyBudget::ratio(0.0);
  EXPECT_FALSE(extract_keys(loaded->motion, bad_ratio));
  // A one-frame motion: nothing to select from.
  Motion one = loaded->motion;
  one.frames = 1;
  one.values.resize(one.channels());
  auto e = extract_keys(one);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace keypose
