// The up axis of the drawings: the rotation into drawing coordinates, the rest-pose rule of
// detect_up_axis on hand-made skeletons (a T-pose as wide as it is tall, Z-up, upside down, flat,
// no head), and on every file of ../shared/data: +Y for the CMU/cgspeed/Daz files, +Z for
// other/bvh_test1.bvh, and the drawn head above the drawn feet in the first frame.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <iostream>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include "keypose/io.h"
#include "keypose/load.h"
#include "keypose/render.h"
#include "test_support.h"

namespace keypose {
namespace {

double dot3(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Vec3 axis_vector(int axis, double sign) {
  return {axis == 0 ? sign : 0.0, axis == 1 ? sign : 0.0, axis == 2 ? sign : 0.0};
}

TEST(UpAxis, ToDrawingIsARotationTakingUpToPlusY) {
  for (std::uint8_t axis = 0; axis < 3; ++axis) {
    for (std::int8_t sign : {std::int8_t{1}, std::int8_t{-1}}) {
      const UpAxis up{axis, sign};
      SCOPED_TRACE(up_axis_name(up));
      const Vec3 u = to_drawing(up, axis_vector(axis, sign));
      EXPECT_EQ(u, (Vec3{0, 1, 0}));
      // A proper rotation: x' cross y' = z' (no mirror, so left limbs stay on the left).
      const Vec3 ex = to_drawing(up, {1, 0, 0});
      const Vec3 ey = to_drawing(up, {0, 1, 0});
      const Vec3 ez = to_drawing(up, {0, 0, 1});
      EXPECT_EQ(cross3(ex, ey), ez);
      EXPECT_DOUBLE_EQ(dot3(ex, ey), 0.0);
    }
  }
  // Quarter turns about the drawn +Y after the up rotation: still proper rotations, up kept.
  for (std::uint8_t turns = 0; turns < 4; ++turns) {
    const UpAxis up{2, 1, turns};
    EXPECT_EQ(to_drawing(up, {0, 0, 1}), (Vec3{0, 1, 0}));
    EXPECT_EQ(cross3(to_drawing(up, {1, 0, 0}), to_drawing(up, {0, 1, 0})), to_drawing(up, {0, 0, 1}));
  }
  EXPECT_EQ(to_drawing(UpAxis{1, 1, 1}, {1, 2, 3}), (Vec3{3, 2, -1}));
  EXPECT_EQ(to_drawing(UpAxis{1, 1, 2}, {1, 2, 3}), (Vec3{-1, 2, -3}));
  EXPECT_EQ(to_drawing(UpAxis{1, 1, 3}, {1, 2, 3}), (Vec3{-3, 2, 1}));
  EXPECT_EQ(to_drawing(UpAxis{}, {1, 2, 3}), (Vec3{1, 2, 3}));       // +Y: identity
  EXPECT_EQ(to_drawing(UpAxis{2, 1}, {1, 2, 3}), (Vec3{1, 3, -2}));  // +Z: front view from -Y
  EXPECT_EQ(up_axis_name(UpAxis{}), "+Y");
  EXPECT_EQ(up_axis_name(UpAxis{2, -1}), "-Z");
  EXPECT_EQ(up_axis_name(UpAxis{2, 1, 2}), "+Z");  // the turns are not part of the axis' name
  EXPECT_EQ(facing_turn_note(UpAxis{2, 1, 0}), "");
  EXPECT_EQ(facing_turn_note(UpAxis{2, 1, 2}), ", turned 180° to face the camera");
  EXPECT_EQ(facing_turn_note(UpAxis{1, 1, 1}), ", turned 90° to face the camera");
  EXPECT_EQ(parse_up("auto"), UpRequest::kAuto);
  EXPECT_EQ(parse_up("y"), UpRequest::kY);
  EXPECT_EQ(parse_up("z"), UpRequest::kZ);
  EXPECT_FALSE(parse_up("x").has_value());
  EXPECT_FALSE(parse_up("Z").has_value());
  EXPECT_STREQ(up_request_name(UpRequest::kZ), "z");
}

// A T-pose whose arm span (18 units) beats its height (15 units, foot End Site to head End
// Site): the plain tallest extent would call the arms' axis up. `rot` turns the Y-up figure into
// the file's axes.
Skeleton t_pose(Vec3 (*rot)(const Vec3&), bool with_head = true) {
  Skeleton s;
  auto add = [&](std::string name, int parent, Vec3 offset, bool end = false) {
    Joint j;
    j.name = std::move(name);
    j.parent = parent;
    j.offset = rot(offset);
    if (end) j.end_sites.push_back(rot(Vec3{0, -1, 0.5}));
    s.joints.push_back(j);
    return static_cast<int>(s.joints.size() - 1);
  };
  const int hips = add("Hips", -1, {0, 0, 0});
  const int spine = add("Spine", hips, {0, 3, 0});
  const int neck = add("Neck", spine, {0, 1, 0});
  if (with_head) {
    Joint head;
    head.name = "Head";
    head.parent = neck;
    head.offset = rot(Vec3{0, 1, 0});
    head.end_sites.push_back(rot(Vec3{0, 1, 0}));
    s.joints.push_back(head);
  }
  for (const char* side : {"Left", "Right"}) {
    const double sx = side[0] == 'L' ? 1.0 : -1.0;
    const int arm = add(std::string(side) + "Arm", neck, {sx * 1.0, 0, 0});
    const int fore = add(std::string(side) + "ForeArm", arm, {sx * 4.0, 0, 0});
    add(std::string(side) + "Hand", fore, {sx * 4.0, 0, 0});
    const int leg = add(std::string(side) + "UpLeg", hips, {sx * 1.0, -0.5, 0});
    const int shin = add(std::string(side) + "Leg", leg, {0, -4.0, 0});
    add(std::string(side) + "Foot", shin, {0, -3.5, 0}, true);
  }
  return s;
}

Vec3 as_y_up(const Vec3& p) { return p; }
Vec3 as_z_up(const Vec3& p) { return {p.x, -p.z, p.y}; }  // drawing y -> world z
Vec3 as_minus_y(const Vec3& p) { return {p.x, -p.y, -p.z}; }
Vec3 flat(const Vec3& p) { return {p.x, 0.0, p.z}; }

TEST(DetectUp, TPoseWiderThanTallIsYUp) {
  const Skeleton s = t_pose(as_y_up);
  const UpChoice c = detect_up_axis(s).value();
  EXPECT_TRUE(c.automatic);
  EXPECT_EQ(c.up, (UpAxis{1, 1})) << c.reason;
  EXPECT_TRUE(c.warning.empty()) << c.warning;
  EXPECT_NE(c.reason.find("apart along X"), std::string::npos) << c.reason;
  EXPECT_NE(c.reason.find("joint Head"), std::string::npos) << c.reason;
}

TEST(DetectUp, ZUpAndUpsideDown) {
  EXPECT_EQ(detect_up_axis(t_pose(as_z_up)).value().up, (UpAxis{2, 1}));
  EXPECT_EQ(detect_up_axis(t_pose(as_minus_y)).value().up, (UpAxis{1, -1}));
  // Without a head: the highest End Site of the centre line is the top. Here the centre line has
  // none (the only End Sites are the feet), so the sign is not decided: +axis and a warning.
  const UpChoice headless = detect_up_axis(t_pose(as_z_up, false)).value();
  EXPECT_EQ(headless.up, (UpAxis{2, 1}));
  EXPECT_NE(headless.warning.find("sign is not decided"), std::string::npos) << headless.warning;
  // Requests bypass the rule.
  EXPECT_EQ(resolve_up(t_pose(as_z_up), UpRequest::kY).value().up, (UpAxis{1, 1}));
  EXPECT_FALSE(resolve_up(t_pose(as_z_up), UpRequest::kY).value().automatic);
  EXPECT_EQ(resolve_up(t_pose(as_y_up), UpRequest::kZ).value().up, (UpAxis{2, 1}));
  EXPECT_EQ(resolve_up(t_pose(as_z_up), UpRequest::kAuto).value().up, (UpAxis{2, 1}));
}

// The figure faces left x up; facing_turns turns it to face the front camera (+Z drawn), so that
// its left limbs are drawn at +X, on the viewer's right, as a person facing you holds their left.
Vec3 facing_back(const Vec3& p) { return {-p.x, p.y, -p.z}; }    // left along -X: faces -Z
Vec3 facing_minus_x(const Vec3& p) { return {-p.z, p.y, p.x}; }  // left along +Z: faces -X
Vec3 facing_plus_x(const Vec3& p) { return {p.z, p.y, -p.x}; }   // left along -Z: faces +X

TEST(Facing, TurnsTheRestPoseToFaceTheFrontCamera) {
  EXPECT_EQ(facing_turns(t_pose(as_y_up), UpAxis{}).value(), 0);
  EXPECT_EQ(facing_turns(t_pose(as_z_up), UpAxis{2, 1}).value(), 0);
  EXPECT_EQ(facing_turns(t_pose(facing_back), UpAxis{}).value(), 2);
  EXPECT_EQ(facing_turns(t_pose(facing_minus_x), UpAxis{}).value(), 1);
  EXPECT_EQ(facing_turns(t_pose(facing_plus_x), UpAxis{}).value(), 3);
  // The turns already in `up` are ignored: the answer is the same.
  EXPECT_EQ(facing_turns(t_pose(facing_back), UpAxis{1, 1, 3}).value(), 2);
  // A motion without joints is well formed and faces as it is; a skeleton alone must have joints
  // (ApiArguments.SkeletonAloneFunctions).
  EXPECT_EQ(motion_facing(Motion{}, UpAxis{}).value().turns, 0);
  Skeleton chain;  // no left/right pairs: nothing to tell the front by
  chain.joints.push_back({"a", -1, {}, {}, 0, {}});
  chain.joints.push_back({"b", 0, {1, 0, 0}, {}, 0, {{0, 1, 0}}});
  EXPECT_EQ(facing_turns(chain, UpAxis{}).value(), 0);
  // resolve_up carries the turns, also for a requested axis, and the drawn left hand ends up on
  // +X of the drawn right hand.
  for (auto* rot : {&as_y_up, &facing_back, &facing_minus_x, &facing_plus_x}) {
    Motion m;
    m.skeleton = t_pose(rot);
    m.frames = 1;
    m.values.assign(m.skeleton.channel_count(), 0.0);
    for (const UpRequest request : {UpRequest::kAuto, UpRequest::kY}) {
      const UpChoice c = resolve_up(m.skeleton, request).value();
      EXPECT_EQ(c.up.turns, facing_turns(m.skeleton, c.up).value());
      const PoseTrack t = pose_track(m, {}, c.up).value();
      std::size_t left = 0;
      std::size_t right = 0;
      for (std::size_t j = 0; j < m.skeleton.joints.size(); ++j) {
        if (m.skeleton.joints[j].name == "LeftHand") left = j;
        if (m.skeleton.joints[j].name == "RightHand") right = j;
      }
      EXPECT_NEAR(t.frame(0)[left].x - t.frame(0)[right].x, 18.0, 1e-12);
      EXPECT_NEAR(t.frame(0)[left].z - t.frame(0)[right].z, 0.0, 1e-12);
    }
  }
}

// A T-pose whose root turns about +Y by yaw(f) degrees in frame f.
Motion yawing(std::size_t frames, double (*yaw)(std::size_t, std::size_t)) {
  Motion m;
  m.skeleton = t_pose(as_y_up);
  m.skeleton.joints[0].channels = {ChannelType::kYrotation};
  m.frames = frames;
  for (std::size_t f = 0; f < frames; ++f) m.values.push_back(yaw(f, frames));
  return m;
}
double half_round(std::size_t, std::size_t) { return 180.0; }
double half_round_and_sway(std::size_t f, std::size_t) {
  return 170.0 + 25.0 * std::sin(0.3 * static_cast<double>(f));
}
double spinning(std::size_t f, std::size_t n) {
  return 360.0 * static_cast<double>(f) / static_cast<double>(n);
}
double quarter_left(std::size_t, std::size_t) { return 90.0; }

// other/Boxing_Toes.bvh's rest pose faces the camera while its root is turned about 180° through
// the whole take: the frames decide, not the rest pose.
TEST(Facing, TheMotionsHeadingDecidesNotTheRestPose) {
  for (auto* yaw : {&half_round, &half_round_and_sway}) {
    const Motion m = yawing(200, yaw);
    const Facing f = motion_facing(m, UpAxis{}).value();
    EXPECT_EQ(f.rest_turns, 0);
    EXPECT_TRUE(f.from_motion);
    EXPECT_EQ(f.turns, 2);
    EXPECT_EQ(f.frames_counted, 200u);
    EXPECT_GT(f.agreement, 0.9);
    const UpChoice c = resolve_up(m, UpRequest::kAuto).value();
    EXPECT_EQ(c.up, (UpAxis{1, 1, 2}));
    EXPECT_NE(c.facing.find("heading of the hips and shoulders over 200 frames"), std::string::npos)
        << c.facing;
    // Drawn with those turns, the left hand is on the viewer's right (+X) in every frame.
    const PoseTrack t = pose_track(m, {}, c.up).value();
    const std::size_t left = *m.skeleton.find("LeftHand");
    const std::size_t right = *m.skeleton.find("RightHand");
    for (std::size_t fr = 0; fr < t.frames; ++fr)
      EXPECT_GT(t.frame(fr)[left].x - t.frame(fr)[right].x, 10.0) << fr;
  }
  // Yaw +90° about +Y takes the facing +Z to +X: three quarter turns bring it back to +Z.
  EXPECT_EQ(motion_facing(yawing(10, &quarter_left), UpAxis{}).value().turns, 3);
  // A figure turning round once faces every way: the rest pose decides.
  const Facing spin = motion_facing(yawing(400, &spinning), UpAxis{}).value();
  EXPECT_FALSE(spin.from_motion);
  EXPECT_LT(spin.agreement, kFacingMinAgreement);
  EXPECT_EQ(spin.turns, spin.rest_turns);
  EXPECT_NE(resolve_up(yawing(400, &spinning), UpRequest::kY)
                .value()
                .facing.find("the rest pose (the motion faces every way"),
            std::string::npos);
  // At most kFacingSampleFrames frames are looked at.
  EXPECT_EQ(motion_facing(yawing(5000, &half_round), UpAxis{}).value().frames_counted, kFacingSampleFrames);
  // No left/right pairs: the rest pose (0 turns).
  Motion chain;
  chain.skeleton.joints.push_back({"a", -1, {}, {ChannelType::kYrotation}, 0, {}});
  chain.skeleton.joints.push_back({"b", 0, {1, 0, 0}, {}, 1, {{0, 1, 0}}});
  chain.frames = 1;
  chain.values = {180.0};
  const Facing none = motion_facing(chain, UpAxis{}).value();
  EXPECT_FALSE(none.from_motion);
  EXPECT_EQ(none.frames_counted, 0u);
  EXPECT_EQ(none.turns, 0);
}

// Every data file drawn as render and report draw it faces the front camera: over the frames,
// the body's left (the points of the left-coloured bones, hands and feet included, unlike the
// hips and shoulders motion_facing looks at) is drawn on the viewer's right, +X, of its right.
TEST(Facing, EveryDataFileFacesTheFrontCamera) {
  KEYPOSE_REQUIRE_DATA(data);
  std::size_t checked = 0;
  for (const auto& row : test::read_manifest(data)) {
    if (row.file.ends_with(".asf")) continue;
    SCOPED_TRACE(row.file);
    auto loaded = load_motion(data / row.file);
    ASSERT_TRUE(loaded) << loaded.error().message;
    const Motion& m = loaded->motion;
    const UpChoice c = resolve_up(m, UpRequest::kAuto).value();
    const Facing facing = motion_facing(m, c.up).value();
    const PoseTrack t = pose_track(m, {}, c.up).value();
    if (std::none_of(t.bones.begin(), t.bones.end(),
                     [](const Bone& b) { return b.side != BodySide::kCentre; })) {
      // A parser fixture without left or right: nothing tells its front; it is not turned.
      EXPECT_EQ(c.up.turns, 0);
      EXPECT_EQ(c.facing, "the rest pose");
      ++checked;
      continue;
    }
    double sum = 0.0;
    std::size_t facing_front = 0;
    for (std::size_t f = 0; f < t.frames; ++f) {
      const auto pts = t.frame(f);
      double lx = 0, rx = 0;
      std::size_t ln = 0, rn = 0;
      for (const Bone& b : t.bones) {
        if (b.side == BodySide::kLeft) {
          lx += pts[b.to].x;
          ++ln;
        }
        if (b.side == BodySide::kRight) {
          rx += pts[b.to].x;
          ++rn;
        }
      }
      ASSERT_GT(ln, 0u);
      ASSERT_GT(rn, 0u);
      const double d = lx / static_cast<double>(ln) - rx / static_cast<double>(rn);
      sum += d;
      if (d > 0) ++facing_front;
    }
    EXPECT_GT(sum, 0.0) << "turns " << int{c.up.turns} << ", " << c.facing;
    // A take that turns round (cmu/03_04.bvh: agreement 0.07) faces the camera about half the
    // time whatever the turn; one with a heading does so in most frames.
    if (facing.from_motion) {
      EXPECT_GT(static_cast<double>(facing_front), 0.5 * static_cast<double>(t.frames))
          << facing_front << " of " << t.frames << " frames; turns " << int{c.up.turns} << ", " << c.facing;
    }
    std::cout << row.file << ": turns " << int{c.up.turns} << ", " << c.facing << ", " << facing_front
              << " of " << t.frames << " frames face the camera\n";
    if (row.file == "other/Boxing_Toes.bvh") {
      EXPECT_TRUE(facing.from_motion);
      EXPECT_EQ(c.up.turns, 2);  // its rest pose faces the camera, its take faces away
      EXPECT_EQ(facing_turns(m.skeleton, c.up).value(), 0);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 42u);  // 40 BVH + 2 AMC
}

TEST(DetectUp, FlatRestPoseWarnsAndFallsBackToY) {
  const UpChoice c = detect_up_axis(t_pose(flat)).value();
  EXPECT_EQ(c.up, (UpAxis{1, 1}));
  EXPECT_NE(c.warning.find("cannot be told"), std::string::npos) << c.warning;
  const UpChoice empty = resolve_up(Motion{}, UpRequest::kAuto).value();
  EXPECT_EQ(empty.up, (UpAxis{1, 1}));
  EXPECT_FALSE(empty.warning.empty());
}

TEST(DetectUp, PoseTrackIsInDrawingCoordinates) {
  Motion m;
  m.skeleton = t_pose(as_z_up);
  m.frames = 1;
  m.values.assign(m.skeleton.channel_count(), 0.0);
  const UpChoice c = detect_up_axis(m.skeleton).value();
  const PoseTrack t = pose_track(m, {}, c.up).value();
  EXPECT_EQ(t.up, (UpAxis{2, 1}));
  // Head (joint 3) 5 units above the hips, feet 8 below, after the rotation.
  EXPECT_NEAR(t.frame(0)[3].y - t.frame(0)[0].y, 5.0, 1e-12);
  const auto strip = key_strip_svg(t, std::vector<StripPose>{{0, 0, 0.0}});
  ASSERT_TRUE(strip);
  EXPECT_NE(strip->find("data-up=\"+Z\""), std::string::npos);
  EXPECT_NE(strip->find("view, up +Z;"), std::string::npos);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Every file of the data folder: the automatic choice, and the first frame drawn upright (head
// above every foot joint, by at least half of the figure's drawn height).
TEST(DetectUp, EveryDataFileStandsUpright) {
  KEYPOSE_REQUIRE_DATA(data);
  std::size_t checked = 0;
  for (const auto& row : test::read_manifest(data)) {
    if (row.file.ends_with(".asf")) continue;
    SCOPED_TRACE(row.file);
    auto loaded = load_motion(data / row.file);
    ASSERT_TRUE(loaded) << loaded.error().message;
    Motion m = std::move(loaded->motion);
    m.frames = 1;  // the first frame is all this needs
    m.values.resize(m.skeleton.channel_count());
    const UpChoice c = detect_up_axis(m.skeleton).value();
    EXPECT_TRUE(c.warning.empty()) << c.warning;
    const UpAxis expected = row.file == "other/bvh_test1.bvh" ? UpAxis{2, 1} : UpAxis{1, 1};
    EXPECT_EQ(c.up, expected) << up_axis_name(c.up) << ": " << c.reason;
    // Every figure already faces the front camera but bvh_test1, which the camera would see from
    // behind: it is turned half round.
    EXPECT_EQ(facing_turns(m.skeleton, c.up).value(), row.file == "other/bvh_test1.bvh" ? 2 : 0);
    const PoseTrack t = pose_track(m, {}, c.up).value();
    const auto pts = t.frame(0);
    std::optional<double> head;
    double feet = -std::numeric_limits<double>::infinity();
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < m.skeleton.joints.size(); ++j) {
      const std::string name = lower(m.skeleton.joints[j].name);
      if (!head && name.find("head") != std::string::npos) head = pts[j].y;
      if (name.find("foot") != std::string::npos || name.find("toe") != std::string::npos ||
          name.find("ankle") != std::string::npos) {
        feet = std::max(feet, pts[j].y);
      }
    }
    for (const Vec3& p : pts) lowest = std::min(lowest, p.y);
    ASSERT_TRUE(head.has_value());
    // The two hand-written parser fixtures have no feet: their head is above the root.
    if (!std::isfinite(feet)) feet = pts[t.root].y;
    EXPECT_GT(*head - feet, 0.5 * (*head - lowest)) << "head " << *head << ", feet " << feet;
    ++checked;
  }
  EXPECT_EQ(checked, 42u);  // 40 BVH + 2 AMC
}

}  // namespace
}  // namespace keypose
