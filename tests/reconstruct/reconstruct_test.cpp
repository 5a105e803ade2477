// Reconstruction from keys (paper Sec. 3) and the error E.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/kinematics.h"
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
  for (Interpolation in : {Interpolation::kLinear, Interpolation::kSlerp, Interpolation::kNlerp}) {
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
  for (Interpolation in : {Interpolation::kLinear, Interpolation::kSlerp, Interpolation::kNlerp}) {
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

// |dot| of two unit quaternions: 1 when they are one rotation (q and -q alike).
double same_rotation(const Quat& a, const Quat& b) { return std::abs(dot(a, b)); }

TEST(Reconstruct, NlerpBlendsQuaternionComponentsThenNormalises) {
  // A root with positions and a ZYX rotation going 0 -> 90 degrees about Z over keys 0 and 3; a
  // second joint about X, 0 -> 200 degrees, whose keys' quaternions lie in opposite hemispheres.
  constexpr const char* kTurn = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Arm
  {
    OFFSET 1 0 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 1 0 0
    }
  }
}
MOTION
Frames: 4
Frame Time: 0.1
0 0 0 0 0 0 0 0 0
5 5 5 5 5 5 5 5 5
7 7 7 7 7 7 7 7 7
3 6 9 90 0 0 0 0 200
)";
  auto m = parse_bvh(kTurn, "turn.bvh");
  ASSERT_TRUE(m) << m.error().located_message();
  const std::vector<std::size_t> keys{0, 3};
  ASSERT_EQ(parse_interpolation("nlerp"), Interpolation::kNlerp);
  EXPECT_STREQ(interpolation_name(Interpolation::kNlerp), "nlerp");
  const Motion r = reconstruct(*m, keys, {Interpolation::kNlerp, false}).value();
  // Frame 1, t = 1/3. Positions linear.
  EXPECT_DOUBLE_EQ(r.frame(1)[0], 1.0);
  EXPECT_DOUBLE_EQ(r.frame(1)[1], 2.0);
  EXPECT_DOUBLE_EQ(r.frame(1)[2], 3.0);
  // Root: (2/3)(1, 0, 0, 0) + (1/3)(cos 45, 0, 0, sin 45), normalised: a turn about Z of
  // 2 atan(sin 45 / (2 + cos 45)) = 29.2776 degrees (slerp would give 30).
  EXPECT_NEAR(r.frame(1)[3], 29.277613190, 1e-8);
  EXPECT_NEAR(r.frame(1)[4], 0.0, 1e-9);
  EXPECT_NEAR(r.frame(1)[5], 0.0, 1e-9);
  const Motion s = reconstruct(*m, keys, {Interpolation::kSlerp, false}).value();
  EXPECT_NEAR(s.frame(1)[3], 30.0, 1e-9);
  // Arm: 200 degrees about X is (cos 100, sin 100, 0, 0), on the other side of the identity, so it
  // is taken as (-cos 100, -sin 100, 0, 0), a turn of -160 degrees: at t = 1/3,
  // (2/3 - cos(100)/3, -sin(100)/3, 0, 0) normalised, 2 atan2(-0.328269, 0.724549) = -48.7474 degrees.
  const double c100 = std::cos(100.0 * std::numbers::pi / 180.0);
  const double s100 = std::sin(100.0 * std::numbers::pi / 180.0);
  const Quat expect = normalize({2.0 / 3.0 - c100 / 3.0, -s100 / 3.0, 0.0, 0.0});
  const Quat arm = joint_rotation(r.skeleton.joints[1], r.frame(1));
  EXPECT_NEAR(same_rotation(arm, expect), 1.0, 1e-12);
  EXPECT_NEAR(2.0 * std::atan2(expect.x, expect.w) * 180.0 / std::numbers::pi, -48.747400849, 1e-8);
}

TEST(Reconstruct, NlerpDoesNotDependOnTheRestOrientation) {
  // Every rotation of the arm turned by a fixed R before and S after (a bone's rest orientation, as
  // Blender's bones have): nlerp of the turned keys is the turned nlerp, frame by frame. Linear
  // interpolation of the Euler angles is not, which shows the comparison can fail.
  const Motion m = tiny();
  const Joint& arm = m.skeleton.joints[1];
  const EulerOrder order = euler_order_of(arm).value();
  const Quat rest_before = normalize({0.8, 0.3, -0.4, 0.2});
  const Quat rest_after = normalize({0.5, -0.6, 0.1, 0.6});
  Motion turned = m;
  for (std::size_t f = 0; f < m.frames; ++f) {
    const Quat q = rest_before * joint_rotation(arm, m.frame(f)) * rest_after;
    const auto e = quat_to_euler(order, q);
    for (std::size_t n = 0; n < 3; ++n) turned.frame(f)[arm.first_channel + n] = e[n];
  }
  const std::vector<std::size_t> keys{0, 4};
  double worst_nlerp = 0.0;
  double worst_linear = 0.0;
  for (const Interpolation in : {Interpolation::kNlerp, Interpolation::kLinear}) {
    const Motion a = reconstruct(m, keys, {in, false}).value();
    const Motion b = reconstruct(turned, keys, {in, false}).value();
    for (std::size_t f = 1; f < 4; ++f) {
      const Quat want = rest_before * joint_rotation(arm, a.frame(f)) * rest_after;
      const double miss = 1.0 - same_rotation(want, joint_rotation(arm, b.frame(f)));
      double& worst = in == Interpolation::kNlerp ? worst_nlerp : worst_linear;
      worst = std::max(worst, miss);
    }
  }
  EXPECT_LT(worst_nlerp, 1e-13);
  EXPECT_GT(worst_linear, 1e-4);  // 1 - |dot| = 3.9e-4: about 3 degrees apart
}

TEST(PaperError, MeanOverFramesOfSquaredDistance) {
  const Motion m = tiny();
  Motion r = m;
  r.frame(1)[0] += 3.0;  // 9
  r.frame(3)[8] -= 4.0;  // 16
  r.frame(3)[4] += 1.0;  // 1
  EXPECT_DOUBLE_EQ(paper_error(m, r).value(), (9.0 + 16.0 + 1.0) / 5.0);
  // Its terms, frame by frame (the report's plot), average to it.
  EXPECT_EQ(paper_error_per_frame(m, r).value(), (std::vector<double>{0.0, 9.0, 0.0, 17.0, 0.0}));
  EXPECT_EQ(paper_error_per_frame(m, slice_frames(m, 0, 4).value()).error().code, ErrorCode::kMismatch);
  // Feature dims: root rotations and the arm, not the root position (channel 0).
  const std::vector<std::size_t> frames{0, 1, 2, 3, 4};
  auto fm = extract_features(m, frames);
  ASSERT_TRUE(fm);
  EXPECT_DOUBLE_EQ(feature_error(m, r, *fm).value(), (16.0 + 1.0) / 5.0);
}

}  // namespace
}  // namespace keypose
