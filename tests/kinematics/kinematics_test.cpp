// Rotations and forward kinematics against poses computed by hand (docs/conventions.md).
#include <gtest/gtest.h>

#include "kinematics/fk_kernels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/kinematics.h"
#include "test_support.h"

namespace keypose {
namespace {

constexpr double kTol = 1e-9;

void expect_vec(const Vec3& got, const Vec3& want, const std::string& what) {
  EXPECT_NEAR(got.x, want.x, kTol) << what;
  EXPECT_NEAR(got.y, want.y, kTol) << what;
  EXPECT_NEAR(got.z, want.z, kTol) << what;
}

void expect_mat(const Mat3& got, const Mat3& want, double tol, const std::string& what) {
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(got.m[i], want.m[i], tol) << what << " [" << i << "]";
}

ChannelType rot(int axis) { return static_cast<ChannelType>(3 + axis); }

// Rotation channels of an order, in listed order.
std::vector<ChannelType> rot_channels(EulerOrder order) {
  const auto a = euler_axes(order);
  return {rot(a[0]), rot(a[1]), rot(a[2])};
}

// One root at the origin with the order's three rotation channels and an End Site at `site`.
Skeleton one_joint(EulerOrder order, Vec3 site) {
  Skeleton sk;
  Joint root;
  root.name = "root";
  root.channels = rot_channels(order);
  root.end_sites.push_back(site);
  sk.joints.push_back(root);
  return sk;
}

struct OrderCase {
  EulerOrder order;
  Vec3 want;
};

// Angles (90, 90, 90) in channel order rotate the End Site OFFSET (1, 2, 3). By hand, with
// Rx90 (x,y,z) -> (x,-z,y), Ry90 -> (z,y,-x), Rz90 -> (-y,x,z), rightmost applied first:
// XYZ: Rz (-2,1,3), Ry (3,1,2), Rx (3,-2,1), and so on for each order.
// Reference: the same exact reduction deg = 90 k + r, then long double sin/cos of r. The
// reduction itself is exact (see sincos_deg), so this checks the polynomial and the quadrants.
long double ulp_of(long double v) {
  const double d = static_cast<double>(std::abs(v));
  return static_cast<long double>(std::nextafter(d, 1e300) - d);
}

TEST(KinematicsSinCos, WithinTwoUlpOfLongDouble) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wide(-20000.0, 20000.0);
  std::uniform_real_distribution<double> narrow(-1.0, 1.0);
  std::vector<double> angles;
  for (int i = 0; i < 200000; ++i) angles.push_back(wide(rng));
  for (int i = 0; i < 20000; ++i) angles.push_back(narrow(rng) * 1e-6);
  for (int k = -8; k <= 8; ++k) {
    for (double r : {-45.0, -44.999999999, -30.0, -1e-9, 0.0, 1e-9, 30.0, 44.999999999, 45.0}) {
      angles.push_back(90.0 * k + r);
    }
  }
  const long double pi = 3.141592653589793238462643383279502884L;
  double worst_ulp = 0.0;
  for (const double deg : angles) {
    const double k = std::nearbyint(deg / 90.0);
    const long double r = static_cast<long double>(deg - 90.0 * k) * pi / 180.0L;
    long double s = std::sin(r);
    long double c = std::cos(r);
    switch (static_cast<long long>(k) & 3) {
      case 0: break;
      case 1:
        std::swap(s, c);
        c = -c;
        break;
      case 2:
        s = -s;
        c = -c;
        break;
      default:
        std::swap(s, c);
        s = -s;
        break;
    }
    const SinCos got = sincos_deg(deg);
    const long double es = std::abs(static_cast<long double>(got.sin) - s) / ulp_of(s);
    const long double ec = std::abs(static_cast<long double>(got.cos) - c) / ulp_of(c);
    worst_ulp = std::max({worst_ulp, static_cast<double>(es), static_cast<double>(ec)});
    ASSERT_LE(es, 2.0L) << "sin of " << deg << " degrees";
    ASSERT_LE(ec, 2.0L) << "cos of " << deg << " degrees";
  }
  RecordProperty("worst_ulp", std::to_string(worst_ulp));
}

TEST(KinematicsSinCos, ExactAtRightAnglesAndAgreesWithStd) {
  for (int k = -12; k <= 12; ++k) {
    const SinCos sc = sincos_deg(90.0 * k);
    const int q = ((k % 4) + 4) % 4;
    EXPECT_EQ(sc.sin, (q == 1 ? 1.0 : q == 3 ? -1.0 : 0.0)) << k;
    EXPECT_EQ(sc.cos, (q == 0 ? 1.0 : q == 2 ? -1.0 : 0.0)) << k;
  }
  // Against std::sin/cos of deg * pi / 180 (whose own reduction through pi is inexact).
  for (double deg = -720.0; deg <= 720.0; deg += 0.37) {
    const double a = deg * std::numbers::pi / 180.0;
    EXPECT_NEAR(sincos_deg(deg).sin, std::sin(a), 1e-14) << deg;
    EXPECT_NEAR(sincos_deg(deg).cos, std::cos(a), 1e-14) << deg;
  }
  // Large and non-finite angles.
  EXPECT_NEAR(sincos_deg(1e16 + 30.0).sin, std::sin(std::fmod(1e16 + 30.0, 360.0) * std::numbers::pi / 180.0),
              1e-15);
  EXPECT_TRUE(std::isnan(sincos_deg(std::numeric_limits<double>::infinity()).sin));
  EXPECT_TRUE(std::isnan(sincos_deg(std::numeric_limits<double>::quiet_NaN()).cos));
}

// The angle between two rotations keeps its precision near 0 (2 acos|a.b| bottoms out at
// 1.7e-6 degrees) and is right at large angles and for q vs -q.
TEST(KinematicsQuat, AngleBetweenIsPreciseNearZero) {
  const Quat a = euler_to_quat(EulerOrder::kZXY, {30.0, -40.0, 75.0});
  EXPECT_EQ(angle_between_deg(a, a), 0.0);
  for (double deg : {1e-9, 1e-6, 0.01, 1.0, 90.0, 179.0}) {
    const Quat b = a * axis_rotation(1, deg);
    // Rounding of the quaternion products: ~1e-15 degrees absolute.
    EXPECT_NEAR(angle_between_deg(a, b), deg, 1e-13 + deg * 1e-7) << deg;
    EXPECT_NEAR(angle_between_deg(a, {-b.w, -b.x, -b.y, -b.z}), deg, 1e-13 + deg * 1e-7) << deg;
  }
}

TEST(KinematicsHand, AllOrdersNinetyDegrees) {
  const std::array<OrderCase, 6> cases = {{{EulerOrder::kXYZ, {3, -2, 1}},
                                           {EulerOrder::kXZY, {-2, 1, 3}},
                                           {EulerOrder::kYXZ, {1, -3, 2}},
                                           {EulerOrder::kYZX, {2, 1, -3}},
                                           {EulerOrder::kZXY, {-1, 3, 2}},
                                           {EulerOrder::kZYX, {3, 2, -1}}}};
  const std::vector<double> frame = {90, 90, 90};
  for (const auto& c : cases) {
    const Skeleton sk = one_joint(c.order, {1, 2, 3});
    const Pose pose = forward_kinematics(sk, frame).value();
    ASSERT_EQ(pose.joints.size(), 1u);
    ASSERT_EQ(pose.end_sites.size(), 1u);
    expect_vec(pose.joints[0], {0, 0, 0}, euler_order_name(c.order));
    expect_vec(pose.end_sites[0], c.want, euler_order_name(c.order));
  }
}

// Angles (90, 30, 0): R_i(90) R_j(30) (1,2,3), c = cos 30 = sqrt(3)/2, s = 1/2.
// Rx30 v = (1, 2c-3s, 2s+3c); Ry30 v = (c+3s, 2, 3c-s); Rz30 v = (c-2s, s+2c, 3), then the 90.
TEST(KinematicsHand, AllOrdersMixedAngles) {
  const double c = std::sqrt(3.0) / 2.0;
  const double s = 0.5;
  const std::array<OrderCase, 6> cases = {{{EulerOrder::kXYZ, {c + 3 * s, s - 3 * c, 2}},
                                           {EulerOrder::kXZY, {c - 2 * s, -3, s + 2 * c}},
                                           {EulerOrder::kYXZ, {2 * s + 3 * c, 2 * c - 3 * s, -1}},
                                           {EulerOrder::kYZX, {3, s + 2 * c, 2 * s - c}},
                                           {EulerOrder::kZXY, {3 * s - 2 * c, 1, 2 * s + 3 * c}},
                                           {EulerOrder::kZYX, {-2, c + 3 * s, 3 * c - s}}}};
  const std::vector<double> frame = {90, 30, 0};
  for (const auto& cs : cases) {
    const Skeleton sk = one_joint(cs.order, {1, 2, 3});
    const Pose pose = forward_kinematics(sk, frame).value();
    expect_vec(pose.end_sites[0], cs.want, euler_order_name(cs.order));
    // The quaternion path agrees with the matrix path.
    const Quat q = joint_rotation(sk.joints[0], frame);
    expect_vec(rotate(q, {1, 2, 3}), cs.want, euler_order_name(cs.order));
    expect_vec(rotate(euler_to_quat(cs.order, {90, 30, 0}), {1, 2, 3}), cs.want, "euler_to_quat");
  }
}

// Root translated to (10, 20, 30) and turned Rz90; child at OFFSET (1,0,0) turned Rx90; its End
// Site at (0,1,0). Child: (10,20,30) + Rz90 (1,0,0) = (10,21,30). Site: Rz90 Rx90 (0,1,0) =
// Rz90 (0,0,1) = (0,0,1) -> (10,21,31). A second child of the root at (0,-2,0): Rz90 -> (2,0,0).
TEST(KinematicsHand, ChainComposesParentFirst) {
  Skeleton sk;
  Joint root;
  root.name = "root";
  root.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition,
                   ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  Joint child;
  child.name = "child";
  child.parent = 0;
  child.offset = {1, 0, 0};
  child.channels = {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  child.first_channel = 6;
  child.end_sites.push_back({0, 1, 0});
  Joint leg;
  leg.name = "leg";
  leg.parent = 0;
  leg.offset = {0, -2, 0};
  leg.end_sites.push_back({0, 0, 5});  // no channels: inherits the root's rotation
  sk.joints = {root, child, leg};
  const std::vector<double> frame = {10, 20, 30, 90, 0, 0, 0, 0, 90};
  const Pose pose = forward_kinematics(sk, frame).value();
  ASSERT_EQ(pose.joints.size(), 3u);
  ASSERT_EQ(pose.end_sites.size(), 2u);
  expect_vec(pose.joints[0], {10, 20, 30}, "root");
  expect_vec(pose.joints[1], {10, 21, 30}, "child");
  expect_vec(pose.joints[2], {12, 20, 30}, "leg");
  expect_vec(pose.end_sites[0], {10, 21, 31}, "child site");
  expect_vec(pose.end_sites[1], {12, 20, 35}, "leg site");  // Rz90 (0,0,5) = (0,0,5)
}

// Position channels replace the OFFSET (docs/conventions.md); missing axes keep the OFFSET.
TEST(KinematicsHand, PositionChannelsReplaceOffset) {
  Skeleton sk;
  Joint root;
  root.name = "root";
  root.offset = {100, 100, 100};
  root.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
  Joint child;
  child.name = "child";
  child.parent = 0;
  child.offset = {7, 8, 9};
  child.channels = {ChannelType::kYposition};
  child.first_channel = 3;
  sk.joints = {root, child};
  const Pose pose = forward_kinematics(sk, std::vector<double>{1, 2, 3, -4}).value();
  expect_vec(pose.joints[0], {1, 2, 3}, "root");
  expect_vec(pose.joints[1], {8, -2, 12}, "child: x, z from OFFSET, y from the channel");
}

// Rotation channels listed before position channels: still T(translation) * R, whatever the
// listed order, read through the real parser (the layout of other/rotation_first_root.bvh).
TEST(KinematicsHand, RotationChannelsBeforePositions) {
  const char* text =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n"
      " CHANNELS 6 Zrotation Xrotation Yrotation Xposition Yposition Zposition\n"
      " JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  End Site\n  {\n   OFFSET 0 4 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.04\n90 0 0 5 -3 1 0 90 0\n";
  auto motion = parse_bvh(text, "inline.bvh");
  ASSERT_TRUE(motion.has_value()) << motion.error().message;
  const Pose pose = forward_kinematics(motion->skeleton, motion->frame(0)).value();
  // Hips at the position channels (5,-3,1), turned Rz90. Spine: Rz90 (0,10,0) = (-10,0,0).
  expect_vec(pose.joints[0], {5, -3, 1}, "hips");
  expect_vec(pose.joints[1], {-5, -3, 1}, "spine");
  // Site: Rz90 * (Rz0 Rx90 Ry0) (0,4,0) = Rz90 (0,0,4) = (0,0,4).
  expect_vec(pose.end_sites[0], {-5, -3, 5}, "site");
}

TEST(KinematicsHand, FlatWorldPositionsMatchPose) {
  const char* text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      " JOINT B\n {\n  OFFSET 0 3 0\n  CHANNELS 3 Xrotation Zrotation Yrotation\n"
      "  End Site\n  {\n   OFFSET 1 0 0\n  }\n }\n"
      " JOINT C\n {\n  OFFSET 0 -2 1\n  CHANNELS 3 Yrotation Xrotation Zrotation\n"
      "  End Site\n  {\n   OFFSET 0 0 2\n  }\n }\n}\n"
      "MOTION\nFrames: 3\nFrame Time: 0.1\n"
      "0 0 0 0 0 0 0 0 0 0 0 0\n"
      "1 2 3 10 20 30 40 50 60 70 80 -90\n"
      "-1 0.5 2 -33 12 170 5 -6 7 -120 45 9\n";
  auto motion = parse_bvh(text, "inline.bvh");
  ASSERT_TRUE(motion.has_value()) << motion.error().message;
  const auto flat = world_positions(*motion).value();
  const std::size_t np = fk_point_count(motion->skeleton);
  ASSERT_EQ(np, 5u);
  ASSERT_EQ(flat.size(), 3 * np);
  // Rest pose: positions are the summed offsets.
  expect_vec(flat[1], {0, 3, 0}, "B rest");
  expect_vec(flat[3], {1, 3, 0}, "B site rest");
  expect_vec(flat[4], {0, -2, 3}, "C site rest");
  for (std::size_t f = 0; f < 3; ++f) {
    const Pose pose = forward_kinematics(motion->skeleton, motion->frame(f)).value();
    for (std::size_t j = 0; j < 3; ++j) expect_vec(flat[f * np + j], pose.joints[j], "joint");
    for (std::size_t e = 0; e < 2; ++e) expect_vec(flat[f * np + 3 + e], pose.end_sites[e], "site");
    // Bone lengths are preserved by rotation.
    const Vec3 a = flat[f * np + 0];
    const Vec3 b = flat[f * np + 1];
    EXPECT_NEAR(std::hypot(b.x - a.x, b.y - a.y, b.z - a.z), 3.0, kTol);
  }
  // A chunk of frames gives the same values.
  std::vector<Vec3> chunk(2 * np);
  std::vector<Mat3> scratch;
  world_positions(*motion, 1, 2, chunk, scratch).value();
  for (std::size_t i = 0; i < chunk.size(); ++i) expect_vec(chunk[i], flat[np + i], "chunk");
  // Local rotations: joint B of frame 1 is X40 Z50 Y60.
  std::vector<Quat> locals;
  local_rotations(*motion, locals).value();
  ASSERT_EQ(locals.size(), 9u);
  const Quat want = euler_to_quat(EulerOrder::kXZY, {40, 50, 60});
  EXPECT_NEAR(std::abs(dot(locals[3 + 1], want)), 1.0, kTol);
}

// The vectorised forward kinematics against the scalar one on every real BVH file, with every
// lane count (1 .. kFkLanes, the tail of a motion), and lanes holding different frames.
TEST(KinematicsData, LanesMatchScalarOnEveryFile) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto rows = test::manifest_files(data, ".bvh");
  ASSERT_FALSE(rows.empty());
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto motion = read_bvh(data / row.file);
    ASSERT_TRUE(motion.has_value()) << motion.error().message;
    const Skeleton& sk = motion->skeleton;
    const std::size_t nj = sk.joints.size();
    std::vector<Vec3> points(fk_point_count(sk));
    std::vector<Mat3> rot(nj);
    std::vector<double> out(nj * 3 * keypose::detail::kFkLanes);
    std::vector<double> scratch(keypose::detail::fk_lanes_scratch_size(sk));
    double worst = 0.0;
    std::size_t compared = 0;
    // Lanes take frames f, f + 7, f + 14, ... so that neighbouring lanes differ.
    const std::size_t step = std::max<std::size_t>(1, motion->frames / 40);
    for (std::size_t f = 0; f < motion->frames; f += step) {
      const std::size_t lanes = 1 + (f / step) % keypose::detail::kFkLanes;
      std::array<const double*, keypose::detail::kFkLanes> frames{};
      std::array<std::size_t, keypose::detail::kFkLanes> index{};
      for (std::size_t l = 0; l < lanes; ++l) {
        index[l] = (f + 7 * l) % motion->frames;
        frames[l] = motion->frame(index[l]).data();
      }
      keypose::detail::forward_kinematics_lanes(sk, std::span(frames.data(), lanes), out, scratch);
      for (std::size_t l = 0; l < keypose::detail::kFkLanes; ++l) {
        // Lanes beyond the count repeat the last frame.
        keypose::detail::forward_kinematics(sk, motion->frame(index[std::min(l, lanes - 1)]), points, rot);
        for (std::size_t j = 0; j < nj; ++j) {
          const double got[3] = {out[(j * 3) * keypose::detail::kFkLanes + l],
                                 out[(j * 3 + 1) * keypose::detail::kFkLanes + l],
                                 out[(j * 3 + 2) * keypose::detail::kFkLanes + l]};
          const double want[3] = {points[j].x, points[j].y, points[j].z};
          for (int a = 0; a < 3; ++a) {
            worst = std::max(worst, std::abs(got[a] - want[a]) / (1.0 + std::abs(want[a])));
            ++compared;
          }
        }
      }
    }
    EXPECT_GT(compared, 0u);
    EXPECT_LT(worst, 1e-12);
  }
}

// The eight-lane kernel against the four-lane one on every real BVH file, every lane count
// (1 .. kFkWideLanes): each lane's numbers are the same to the bit (the same operations on its own
// frame), so callers may pose with either and compare sums exactly.
TEST(KinematicsData, WideLanesEqualLanesOnEveryFile) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto rows = test::manifest_files(data, ".bvh");
  ASSERT_FALSE(rows.empty());
  constexpr std::size_t kNarrow = keypose::detail::kFkLanes;
  constexpr std::size_t kWide = keypose::detail::kFkWideLanes;
  static_assert(kWide % kNarrow == 0);
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto motion = read_bvh(data / row.file);
    ASSERT_TRUE(motion.has_value()) << motion.error().message;
    const Skeleton& sk = motion->skeleton;
    const std::size_t nj = sk.joints.size();
    std::vector<double> wide(nj * 3 * kWide);
    std::vector<double> narrow(nj * 3 * kNarrow);
    std::vector<double> wide_scratch(keypose::detail::fk_lanes_scratch_size(sk, kWide));
    std::vector<double> narrow_scratch(keypose::detail::fk_lanes_scratch_size(sk));
    std::size_t compared = 0;
    std::size_t differing = 0;
    const std::size_t step = std::max<std::size_t>(1, motion->frames / 40);
    for (std::size_t f = 0; f < motion->frames; f += step) {
      const std::size_t lanes = 1 + (f / step) % kWide;
      std::array<const double*, kWide> frames{};
      for (std::size_t l = 0; l < kWide; ++l)  // lanes beyond the count repeat the last frame
        frames[l] = motion->frame((f + 7 * std::min(l, lanes - 1)) % motion->frames).data();
      keypose::detail::forward_kinematics_wide_lanes(sk, std::span(frames.data(), lanes), wide, wide_scratch);
      for (std::size_t half = 0; half < kWide / kNarrow; ++half) {
        keypose::detail::forward_kinematics_lanes(sk, std::span(frames.data() + half * kNarrow, kNarrow),
                                                  narrow, narrow_scratch);
        for (std::size_t l = 0; l < kNarrow; ++l) {
          for (std::size_t v = 0; v < nj * 3; ++v) {
            ++compared;
            if (wide[v * kWide + half * kNarrow + l] != narrow[v * kNarrow + l]) ++differing;
          }
        }
      }
    }
    EXPECT_GT(compared, 0u);
    EXPECT_EQ(differing, 0u) << "of " << compared;
  }
}

// The eight-lane kernel on a line between two keys against the scalar pose of the frame
// start + t * change on every real BVH file, every lane count; the kernel may fuse the
// multiply-add, so to rounding.
TEST(KinematicsData, WideLinearLanesMatchScalarOnEveryFile) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto rows = test::manifest_files(data, ".bvh");
  ASSERT_FALSE(rows.empty());
  constexpr std::size_t kWide = keypose::detail::kFkWideLanes;
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto motion = read_bvh(data / row.file);
    ASSERT_TRUE(motion.has_value()) << motion.error().message;
    if (motion->frames < 2) continue;
    const Skeleton& sk = motion->skeleton;
    const std::size_t nj = sk.joints.size();
    const std::size_t channels = motion->channels();
    std::vector<double> out(nj * 3 * kWide);
    std::vector<double> scratch(keypose::detail::fk_lanes_scratch_size(sk, kWide));
    std::vector<Vec3> points(fk_point_count(sk));
    std::vector<Mat3> rot(nj);
    std::vector<double> change(channels);
    std::vector<double> frame(channels);
    double worst = 0.0;
    std::size_t compared = 0;
    const std::size_t step = std::max<std::size_t>(1, motion->frames / 20);
    for (std::size_t a = 0; a + 1 < motion->frames; a += step) {
      const std::size_t b = std::min(motion->frames - 1, a + 1 + (a / step) * 13);  // short and long
      const auto fa = motion->frame(a);
      const auto fb = motion->frame(b);
      for (std::size_t c = 0; c < channels; ++c) change[c] = fb[c] - fa[c];
      const std::size_t lanes = 1 + (a / step) % kWide;
      std::array<double, kWide> t{};
      for (std::size_t l = 0; l < lanes; ++l)
        t[l] = static_cast<double>(l + 1) / static_cast<double>(lanes + 1);
      keypose::detail::forward_kinematics_wide_lanes_linear(sk, fa, change, std::span(t.data(), lanes), out,
                                                            scratch);
      for (std::size_t l = 0; l < kWide; ++l) {
        const double tl = t[std::min(l, lanes - 1)];  // lanes beyond the count repeat the last t
        for (std::size_t c = 0; c < channels; ++c) frame[c] = fa[c] + tl * change[c];
        keypose::detail::forward_kinematics(sk, frame, points, rot);
        for (std::size_t j = 0; j < nj; ++j) {
          const double want[3] = {points[j].x, points[j].y, points[j].z};
          for (int axis = 0; axis < 3; ++axis) {
            const double got = out[(j * 3 + static_cast<std::size_t>(axis)) * kWide + l];
            worst = std::max(worst, std::abs(got - want[axis]) / (1.0 + std::abs(want[axis])));
            ++compared;
          }
        }
      }
    }
    EXPECT_GT(compared, 0u);
    EXPECT_LT(worst, 1e-10);
  }
}

// Every real BVH file: finite positions, and every bone keeps its length in every frame
// (|p_child - p_parent| = |translation|, End Sites |OFFSET|): a rotation error that is not a
// rotation (a shear, a wrong sign in one matrix entry) breaks this on real motion.
TEST(KinematicsData, EveryFileKeepsBoneLengths) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto rows = test::manifest_files(data, ".bvh");
  ASSERT_FALSE(rows.empty());
  std::vector<Vec3> flat;
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto motion = read_bvh(data / row.file);
    ASSERT_TRUE(motion.has_value()) << motion.error().message;
    const Skeleton& sk = motion->skeleton;
    world_positions(*motion, flat).value();
    const std::size_t np = fk_point_count(sk);
    ASSERT_EQ(flat.size(), motion->frames * np);
    double worst = 0.0;
    for (std::size_t f = 0; f < motion->frames; ++f) {
      const auto frame = motion->frame(f);
      const Vec3* p = flat.data() + f * np;
      std::size_t site = sk.joints.size();
      for (std::size_t j = 0; j < sk.joints.size(); ++j) {
        const Joint& joint = sk.joints[j];
        ASSERT_TRUE(std::isfinite(p[j].x) && std::isfinite(p[j].y) && std::isfinite(p[j].z));
        if (joint.parent >= 0) {
          // The translation this frame: OFFSET with position channels replacing components.
          Vec3 t = joint.offset;
          for (std::size_t k = 0; k < joint.channels.size(); ++k) {
            const ChannelType type = joint.channels[k];
            if (is_rotation(type)) continue;
            const double v = frame[joint.first_channel + k];
            (channel_axis(type) == 0 ? t.x : channel_axis(type) == 1 ? t.y : t.z) = v;
          }
          const Vec3& q = p[static_cast<std::size_t>(joint.parent)];
          const double got = std::hypot(p[j].x - q.x, p[j].y - q.y, p[j].z - q.z);
          const double want = std::hypot(t.x, t.y, t.z);
          worst = std::max(worst, std::abs(got - want) / (1.0 + want));
        }
        for (const Vec3& e : joint.end_sites) {
          const Vec3& s = p[site++];
          const double got = std::hypot(s.x - p[j].x, s.y - p[j].y, s.z - p[j].z);
          const double want = std::hypot(e.x, e.y, e.z);
          worst = std::max(worst, std::abs(got - want) / (1.0 + want));
        }
      }
    }
    EXPECT_LT(worst, 1e-9);
  }
}

TEST(KinematicsQuat, InverseAndRotateMatchMatrix) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-180.0, 180.0);
  for (int i = 0; i < 200; ++i) {
    const Quat q = euler_to_quat(EulerOrder::kZXY, {u(rng), u(rng) / 2, u(rng)});
    EXPECT_NEAR(norm(q), 1.0, kTol);
    for (const Quat& id : {q * inverse(q), inverse(q) * q, q * conjugate(q)}) {
      EXPECT_NEAR(id.w, 1.0, kTol);
      EXPECT_NEAR(id.x, 0.0, kTol);
      EXPECT_NEAR(id.y, 0.0, kTol);
      EXPECT_NEAR(id.z, 0.0, kTol);
    }
    const Vec3 v{u(rng) / 10, u(rng) / 10, u(rng) / 10};
    expect_vec(rotate(q, v), to_matrix(q) * v, "rotate vs matrix");
    const Quat back = to_quat(to_matrix(q));
    EXPECT_NEAR(std::abs(dot(back, q)), 1.0, kTol);
    // Composition: (a * b) rotates by b first.
    const Quat b = axis_rotation(i % 3, u(rng));
    expect_vec(rotate(q * b, v), rotate(q, rotate(b, v)), "product order");
    expect_mat(to_matrix(q * b), to_matrix(q) * to_matrix(b), kTol, "product matrix");
  }
  // Non-unit inverse.
  const Quat n{2, 0, 0, 0};
  EXPECT_NEAR(inverse(n).w, 0.5, kTol);
  EXPECT_NEAR(normalize(Quat{0, 0, 0, 0}).w, 1.0, 0.0);
}

TEST(KinematicsQuat, AxisRotationIsRightHanded) {
  expect_vec(rotate(axis_rotation(0, 90), {0, 1, 0}), {0, 0, 1}, "x: y -> z");
  expect_vec(rotate(axis_rotation(1, 90), {0, 0, 1}), {1, 0, 0}, "y: z -> x");
  expect_vec(rotate(axis_rotation(2, 90), {1, 0, 0}), {0, 1, 0}, "z: x -> y");
  for (int axis = 0; axis < 3; ++axis) {
    expect_mat(axis_rotation_matrix(axis, 37), to_matrix(axis_rotation(axis, 37)), kTol, "axis");
  }
}

TEST(KinematicsQuat, Slerp) {
  const Quat a{};
  const Quat b = axis_rotation(2, 90);
  const Quat mid = slerp(a, b, 0.5);
  const Quat want = axis_rotation(2, 45);
  EXPECT_NEAR(std::abs(dot(mid, want)), 1.0, kTol);
  EXPECT_NEAR(angle_between_deg(a, slerp(a, b, 0.25)), 22.5, 1e-7);
  // -b is the same rotation: slerp still takes the short 90-degree arc.
  const Quat nb{-b.w, -b.x, -b.y, -b.z};
  EXPECT_NEAR(angle_between_deg(a, slerp(a, nb, 0.5)), 45.0, 1e-7);
  EXPECT_NEAR(std::abs(dot(slerp(a, b, 0.0), a)), 1.0, kTol);
  EXPECT_NEAR(std::abs(dot(slerp(a, b, 1.0), b)), 1.0, kTol);
  EXPECT_NEAR(std::abs(dot(slerp(b, b, 0.3), b)), 1.0, kTol);
  EXPECT_NEAR(angle_between_deg(a, b), 90.0, 1e-7);
}

TEST(KinematicsEuler, RoundTripEveryOrder) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> outer(-179.0, 179.0);
  std::uniform_real_distribution<double> middle(-89.0, 89.0);
  for (const EulerOrder order : kEulerOrders) {
    for (int i = 0; i < 300; ++i) {
      const std::array<double, 3> in = {outer(rng), middle(rng), outer(rng)};
      const Quat q = euler_to_quat(order, in);
      const auto out = quat_to_euler(order, q);
      for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_NEAR(out[k], in[k], 1e-7) << euler_order_name(order) << " angle " << k;
      }
      expect_mat(euler_to_matrix(order, in), to_matrix(q), kTol, euler_order_name(order));
    }
    // Gimbal lock: angles are not unique, the rotation must be.
    for (const double mid : {90.0, -90.0}) {
      const std::array<double, 3> in = {30.0, mid, 20.0};
      const auto out = matrix_to_euler(order, euler_to_matrix(order, in));
      EXPECT_NEAR(out[1], mid, 1e-6);
      EXPECT_NEAR(out[2], 0.0, 0.0);
      expect_mat(euler_to_matrix(order, out), euler_to_matrix(order, in), 1e-7, "gimbal");
    }
  }
}

TEST(KinematicsEuler, OrderOfJoint) {
  for (const EulerOrder order : kEulerOrders) {
    Joint j;
    j.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
    for (const ChannelType t : rot_channels(order)) j.channels.push_back(t);
    ASSERT_TRUE(euler_order_of(j).has_value());
    EXPECT_EQ(*euler_order_of(j), order);
  }
  Joint two;
  two.channels = {ChannelType::kZrotation, ChannelType::kXrotation};
  EXPECT_FALSE(euler_order_of(two).has_value());
  Joint repeated;
  repeated.channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kZrotation};
  EXPECT_FALSE(euler_order_of(repeated).has_value());
  EXPECT_STREQ(euler_order_name(EulerOrder::kZXY), "ZXY");
}

}  // namespace
}  // namespace keypose
