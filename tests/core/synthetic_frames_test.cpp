// Leading synthetic frames (keypose/tpose.h): the T-pose and all-zero bind poses that copies of the
// CMU BVH put before the capture. Hand-made variants of the shared files (frames prepended in
// memory), the shared files themselves (nothing new fires), the cosine method on all-zero
// feature vectors, and what info / extract report.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/select.h"
#include "keypose/tpose.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::with_zero_frames;
using test::zero_root_position;

using Kind = SyntheticFrameKind;

// The cgspeed conversions put a T-pose at frame 0; no other shared file has a synthetic frame.
bool cgspeed(const std::string& file) {
  return file.starts_with("cmu/") || file.starts_with("cmu-variants/daz/") || file == "other/pirouette.bvh";
}

std::vector<test::ManifestRow> motion_files(const std::filesystem::path& dir) {
  std::vector<test::ManifestRow> rows = test::manifest_files(dir, ".bvh");
  for (auto& r : test::manifest_files(dir, ".amc")) rows.push_back(r);
  return rows;
}

TEST(SyntheticFramesData, OnlyTheCgspeedTposeOnEverySharedFile) {
  KEYPOSE_REQUIRE_DATA(dir);
  std::size_t files = 0;
  for (const auto& row : motion_files(dir)) {
    SCOPED_TRACE(row.file);
    auto loaded = load_motion(dir / row.file);
    ASSERT_TRUE(loaded) << loaded.error().located_message();
    const auto found = detect_leading_synthetic_frames(loaded->motion).value();
    if (cgspeed(row.file)) {
      EXPECT_EQ(found, (std::vector<SyntheticFrame>{{0, Kind::kTpose}}));
      EXPECT_EQ(detect_tpose(loaded->motion).value(), std::optional<std::size_t>(0));
      EXPECT_EQ(first_analysed_frame(loaded->motion, false).value(), 1u);
    } else {
      EXPECT_TRUE(found.empty());
      EXPECT_FALSE(detect_tpose(loaded->motion).value().has_value());
      EXPECT_EQ(first_analysed_frame(loaded->motion, false).value(), 0u);
    }
    EXPECT_EQ(first_analysed_frame(loaded->motion, true).value(), 0u);
    ++files;
  }
  EXPECT_EQ(files, 42u);  // every .bvh and .amc of the manifest
}

// Every shared file with a T-pose, then a zero-position T-pose followed by an all-zero bind pose,
// and the other order; every other file with one and with two all-zero frames in front.
TEST(SyntheticFramesData, PrependedFramesAreFoundOnEverySharedFile) {
  KEYPOSE_REQUIRE_DATA(dir);
  for (const auto& row : motion_files(dir)) {
    SCOPED_TRACE(row.file);
    auto loaded = load_motion(dir / row.file);
    ASSERT_TRUE(loaded);
    const Motion& m = loaded->motion;
    if (m.frames < 3) continue;  // too short for any detection (full_precision_frame_time.bvh)
    if (cgspeed(row.file)) {
      Motion tpose_then_zero = with_zero_frames(m, 1, 1);
      zero_root_position(tpose_then_zero, 0);
      EXPECT_EQ(detect_leading_synthetic_frames(tpose_then_zero).value(),
                (std::vector<SyntheticFrame>{{0, Kind::kTpose}, {1, Kind::kAllZero}}));
      EXPECT_EQ(detect_tpose(tpose_then_zero).value(), std::optional<std::size_t>(0));
      const Motion zero_then_tpose = with_zero_frames(m, 0, 1);
      EXPECT_EQ(detect_leading_synthetic_frames(zero_then_tpose).value(),
                (std::vector<SyntheticFrame>{{0, Kind::kAllZero}, {1, Kind::kTpose}}));
      EXPECT_EQ(detect_tpose(zero_then_tpose).value(), std::optional<std::size_t>(1));
    } else {
      EXPECT_EQ(detect_leading_synthetic_frames(with_zero_frames(m, 0, 1)).value(),
                (std::vector<SyntheticFrame>{{0, Kind::kAllZero}}));
      EXPECT_EQ(detect_leading_synthetic_frames(with_zero_frames(m, 0, 2)).value(),
                (std::vector<SyntheticFrame>{{0, Kind::kAllZero}, {1, Kind::kAllZero}}));
      EXPECT_FALSE(detect_tpose(with_zero_frames(m, 0, 2)).value().has_value());
    }
  }
}

// The variant's analysed frames are the original's: the same keys one frame later, the same E.
TEST(SyntheticFramesData, ExtractionSkipsThemAllAndKeepsThemOnRequest) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(loaded);
  Motion variant = with_zero_frames(loaded->motion, 1, 1);
  zero_root_position(variant, 0);
  auto original = extract_keys(loaded->motion, {});
  auto skipped = extract_keys(variant, {});
  ASSERT_TRUE(original && skipped);
  EXPECT_EQ(skipped->skipped_frames, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(skipped->first_frame, 2u);
  EXPECT_EQ(skipped->leading_synthetic,
            (std::vector<SyntheticFrame>{{0, Kind::kTpose}, {1, Kind::kAllZero}}));
  std::vector<std::size_t> shifted = original->file_keys();
  for (std::size_t& k : shifted) ++k;
  EXPECT_EQ(skipped->file_keys(), shifted);
  EXPECT_DOUBLE_EQ(skipped->paper_E, original->paper_E);
  ExtractOptions keep;
  keep.keep_tpose = true;
  auto kept = extract_keys(variant, keep);
  ASSERT_TRUE(kept);
  EXPECT_TRUE(kept->skipped_frames.empty());
  EXPECT_EQ(kept->analysed.frames, variant.frames);
  EXPECT_EQ(kept->leading_synthetic.size(), 2u);  // reported though kept
  // The paper's method on the kept frames: the T-pose is the first key, and the all-zero frame
  // (similarity 0 to anything that is not zero) the second; then the capture.
  ASSERT_GE(kept->selection.keys.size(), 3u);
  EXPECT_EQ(kept->selection.keys[0], 0u);
  EXPECT_EQ(kept->selection.keys[1], 1u);
  EXPECT_EQ(kept->selection.keys[2], 2u);
}

TEST(SyntheticFrames, HandMadeMotion) {
  // A chain whose capture moves smoothly; frame 0 T-pose-like (root rotation 0, far from frame 1).
  Motion m = test::keyed_motion({0, 10, 20, 30}, 3, 7);
  for (double& v : m.frame(0)) v = 0.0;  // all-zero
  EXPECT_EQ(detect_leading_synthetic_frames(m).value(), (std::vector<SyntheticFrame>{{0, Kind::kAllZero}}));
  // All frames zero: at most frames - 2 leading frames are synthetic.
  Motion zeros = m;
  std::fill(zeros.values.begin(), zeros.values.end(), 0.0);
  EXPECT_EQ(detect_leading_synthetic_frames(zeros).value().size(), 16u);  // max_leading_frames
  TposeOptions capped;
  capped.max_leading_frames = 3;
  EXPECT_EQ(detect_leading_synthetic_frames(zeros, capped).value().size(), 3u);
  // Fewer than 3 frames: nothing.
  Motion two = m;
  two.frames = 2;
  two.values.resize(2 * two.skeleton.channel_count());  // channels() would divide the old matrix by 2 frames
  EXPECT_TRUE(detect_leading_synthetic_frames(two).value().empty());
  EXPECT_STREQ(synthetic_frame_kind_name(Kind::kTpose), "t-pose");
  EXPECT_STREQ(synthetic_frame_kind_name(Kind::kAllZero), "all-zero");
}

// Cosine similarity of all-zero feature vectors (docs/conventions.md): 1 between two, 0 between
// one and any other; the paper's method therefore makes a zero frame after a non-zero key a key,
// and a zero frame after a zero key is the same pose.
TEST(SyntheticFrames, CosineOfZeroVectors) {
  const std::vector<double> zero{0, 0, 0};
  const std::vector<double> x{1, 2, 3};
  EXPECT_EQ(cosine_similarity(zero, zero).value(), 1.0);
  EXPECT_EQ(cosine_similarity(zero, x).value(), 0.0);
  EXPECT_EQ(cosine_similarity(x, zero).value(), 0.0);
  FeatureMatrix f;
  f.dims = 3;
  const std::vector<std::vector<double>> rows = {x, zero, zero, x, x, x};
  for (const auto& r : rows) f.values.insert(f.values.end(), r.begin(), r.end());
  f.rows = rows.size();
  auto sel = select_cosine(f, {});
  ASSERT_TRUE(sel);
  // 0 key; 1 zero vs x: 0 < alpha, key; 2 zero vs zero: 1, not; 3 x vs zero: 0, key; 4 same as
  // 3; 5 the last frame, added.
  EXPECT_EQ(sel->keys, (std::vector<std::size_t>{0, 1, 3, 5}));
}

}  // namespace
}  // namespace keypose
