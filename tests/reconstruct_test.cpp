// Reconstruction from keys (paper Sec. 3) and the error E.

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/metrics.h"
#include "keypose/reconstruct.h"

namespace keypose {
namespace {

// A root with position and ZYX rotation, one child with XZY rotation; 5 frames.
constexpr const char* kMotion = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Arm
  {
    OFFSET 1 0 0
    CHANNELS 3 Xrotation Zrotation Yrotation
    End Site
    {
      OFFSET 1 0 0
    }
  }
}
MOTION
Frames: 5
Frame Time: 0.1
0 0 0 0 0 0 0 0 0
1 2 3 10 20 30 5 6 7
2 4 6 170 -40 60 10 12 14
3 6 9 -170 -60 90 15 18 21
4 8 12 -90 80 120 20 24 28
)";

Motion tiny() {
  auto m = parse_bvh(kMotion, "tiny.bvh");
  EXPECT_TRUE(m) << m.error().located_message();
  return *m;
}

TEST(Reconstruct, LinearBetweenKeys) {
  const Motion m = tiny();
  const std::vector<std::size_t> keys{0, 4};
  const Motion r = reconstruct(m, keys).value();
  ASSERT_EQ(r.frames, 5u);
  // Frame 2 is halfway: every channel the mean of frames 0 and 4.
  const auto f2 = r.frame(2);
  const std::vector<double> expect{2, 4, 6, -45, 40, 60, 10, 12, 14};
  for (std::size_t c = 0; c < expect.size(); ++c) EXPECT_DOUBLE_EQ(f2[c], expect[c]) << c;
  EXPECT_DOUBLE_EQ(r.frame(1)[0], 1.0);
  EXPECT_DOUBLE_EQ(r.frame(3)[3], -67.5);
}

TEST(Reconstruct, ExactAtKeysForEveryInterpolation) {
  const Motion m = tiny();
  const std::vector<std::size_t> keys{0, 2, 4};
  for (Interpolation in : {Interpolation::kLinear, Interpolation::kSlerp}) {
    for (bool unwrap : {false, true}) {
      const Motion r = reconstruct(m, keys, {in, unwrap}).value();
      for (std::size_t k : keys) {
        for (std::size_t c = 0; c < m.channels(); ++c) EXPECT_EQ(r.frame(k)[c], m.frame(k)[c]);
      }
    }
  }
}

TEST(Reconstruct, AllFramesAsKeysGiveZeroError) {
  const Motion m = tiny();
  std::vector<std::size_t> keys(m.frames);
  std::iota(keys.begin(), keys.end(), std::size_t{0});
  for (Interpolation in : {Interpolation::kLinear, Interpolation::kSlerp}) {
    const Motion r = reconstruct(m, keys, {in, false}).value();
    EXPECT_EQ(r.values, m.values);
    EXPECT_EQ(paper_error(m, r).value(), 0.0);
  }
}

TEST(Reconstruct, UnwrapTakesTheShortWay) {
  const Motion m = tiny();
  // Root Z goes 170 -> -170 -> -90 over file frames 2..4.
  Motion part = slice_frames(m, 2, 3).value();  // frames 2, 3, 4 of the file
  ASSERT_EQ(part.frames, 3u);
  EXPECT_EQ(part.frame(0)[3], 170.0);
  const std::vector<std::size_t> ends{0, 2};
  const Motion lin = reconstruct(part, ends).value();
  EXPECT_DOUBLE_EQ(lin.frame(1)[3], 40.0);  // (170 + -90) / 2, the long way
  const Motion un = reconstruct(part, ends, {Interpolation::kLinear, true}).value();
  // 170 -> -90 is +100 the short way: 220 at the middle.
  EXPECT_DOUBLE_EQ(un.frame(1)[3], 220.0);
}

TEST(Reconstruct, SlerpOfOneAxisIsLinear) {
  // Rotation about one axis only: slerp and linear agree (the Euler curve is a straight line).
  constexpr const char* kOneAxis = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 3 Zrotation Yrotation Xrotation
  End Site
  {
    OFFSET 0 1 0
  }
}
MOTION
Frames: 3
Frame Time: 0.1
10 0 0
0 0 0
70 0 0
)";
  auto m = parse_bvh(kOneAxis, "one.bvh");
  ASSERT_TRUE(m);
  const std::vector<std::size_t> keys{0, 2};
  const Motion s = reconstruct(*m, keys, {Interpolation::kSlerp, false}).value();
  EXPECT_NEAR(s.frame(1)[0], 40.0, 1e-9);
  EXPECT_NEAR(s.frame(1)[1], 0.0, 1e-9);
  EXPECT_NEAR(s.frame(1)[2], 0.0, 1e-9);
}

TEST(PaperError, MeanOverFramesOfSquaredDistance) {
  const Motion m = tiny();
  Motion r = m;
  r.frame(1)[0] += 3.0;  // 9
  r.frame(3)[8] -= 4.0;  // 16
  r.frame(3)[4] += 1.0;  // 1
  EXPECT_DOUBLE_EQ(paper_error(m, r).value(), (9.0 + 16.0 + 1.0) / 5.0);
  // Feature dims: root rotations and the arm, not the root position (channel 0).
  const std::vector<std::size_t> frames{0, 1, 2, 3, 4};
  auto fm = extract_features(m, frames);
  ASSERT_TRUE(fm);
  EXPECT_DOUBLE_EQ(feature_error(m, r, *fm).value(), (16.0 + 1.0) / 5.0);
}

}  // namespace
}  // namespace keypose
