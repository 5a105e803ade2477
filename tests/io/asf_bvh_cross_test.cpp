// Cross-format check: CMU's own 02.asf + 02_01.amc (343 frames) against the cgspeed conversion
// ../shared/data/cmu/02_01.bvh (344 frames: a T-pose first, then AMC frame i as BVH frame i + 1).
// World positions after forward kinematics are compared joint by joint, mapped by name.
//
// What the data shows (the numbers come from this test; run it to see them):
// - Units: the cgspeed offsets are the ASF direction * length as written (factor 1, CMU units of
//   1/0.45 inch), and its root position channels are the AMC root values, so nothing is scaled.
// - The cgspeed (amc2bvh) skeleton sets seven offsets to 0 where the ASF has a bone: lowerneck,
//   lclavicle and rclavicle (so the thorax bone, 2.07 units = 11.7 cm, is dropped) and lhand,
//   lthumb, rhand, rthumb (the wrist bones are dropped). keypose follows the ASF, so joints below
//   the thorax or a wrist sit elsewhere in the cgspeed file. The test checks (1) the offsets agree
//   everywhere else, (2) joints not below those bones agree in world position, and (3) with the
//   cgspeed offsets put into our skeleton, all 31 joints and 7 end sites agree: the rotations are
//   the same on every joint of every frame.
// - Tolerance 2e-4 units (0.011 mm): cgspeed prints 4 decimals, so its root position is rounded
//   by up to 5e-5 per axis (8.7e-5 as a distance) and each angle by up to 5e-5 degrees, which
//   over the ~20 units from root to toes adds about 1e-4; the largest difference seen is 9.4e-5.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <string>

#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/kinematics.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::dist;

constexpr double kTolerance = 2e-4;        // skeleton units, see above
constexpr double kOffsetTolerance = 2e-5;  // cgspeed prints offsets with 5 decimals

// ASF bone name -> cgspeed MotionBuilder-friendly joint name.
const std::map<std::string, std::string>& asf_to_cgspeed() {
  static const std::map<std::string, std::string> m = {{"root", "Hips"},
                                                       {"lhipjoint", "LHipJoint"},
                                                       {"lfemur", "LeftUpLeg"},
                                                       {"ltibia", "LeftLeg"},
                                                       {"lfoot", "LeftFoot"},
                                                       {"ltoes", "LeftToeBase"},
                                                       {"rhipjoint", "RHipJoint"},
                                                       {"rfemur", "RightUpLeg"},
                                                       {"rtibia", "RightLeg"},
                                                       {"rfoot", "RightFoot"},
                                                       {"rtoes", "RightToeBase"},
                                                       {"lowerback", "LowerBack"},
                                                       {"upperback", "Spine"},
                                                       {"thorax", "Spine1"},
                                                       {"lowerneck", "Neck"},
                                                       {"upperneck", "Neck1"},
                                                       {"head", "Head"},
                                                       {"lclavicle", "LeftShoulder"},
                                                       {"lhumerus", "LeftArm"},
                                                       {"lradius", "LeftForeArm"},
                                                       {"lwrist", "LeftHand"},
                                                       {"lhand", "LeftFingerBase"},
                                                       {"lfingers", "LeftHandIndex1"},
                                                       {"lthumb", "LThumb"},
                                                       {"rclavicle", "RightShoulder"},
                                                       {"rhumerus", "RightArm"},
                                                       {"rradius", "RightForeArm"},
                                                       {"rwrist", "RightHand"},
                                                       {"rhand", "RightFingerBase"},
                                                       {"rfingers", "RightHandIndex1"},
                                                       {"rthumb", "RThumb"}};
  return m;
}

// Joints whose cgspeed OFFSET is 0 although the ASF parent bone has a length.
bool offset_dropped_by_cgspeed(const std::string& asf_name) {
  return asf_name == "lowerneck" || asf_name == "lclavicle" || asf_name == "rclavicle" ||
         asf_name == "lhand" || asf_name == "lthumb" || asf_name == "rhand" || asf_name == "rthumb";
}

struct Pair {
  Motion amc;
  Motion bvh;
  std::vector<std::size_t> bvh_index;  // our joint j -> cgspeed joint
};

std::optional<Pair> load_pair(const std::filesystem::path& dir) {
  auto amc = read_asf_amc(dir / "cmu-asf/02.asf", dir / "cmu-asf/02_01.amc");
  EXPECT_TRUE(amc) << amc.error().located_message();
  auto bvh = read_bvh(dir / "cmu/02_01.bvh");
  EXPECT_TRUE(bvh) << bvh.error().located_message();
  if (!amc || !bvh) return std::nullopt;
  Pair p{std::move(*amc), std::move(*bvh), {}};
  for (const Joint& j : p.amc.skeleton.joints) {
    const auto it = asf_to_cgspeed().find(j.name);
    EXPECT_NE(it, asf_to_cgspeed().end()) << j.name;
    if (it == asf_to_cgspeed().end()) return std::nullopt;
    const auto k = p.bvh.skeleton.find(it->second);
    EXPECT_TRUE(k) << it->second;
    if (!k) return std::nullopt;
    p.bvh_index.push_back(*k);
  }
  return p;
}

TEST(AsfBvhCross, SameFramesJointsAndChannelLayout) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto p = load_pair(dir);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->amc.frames, 343u);
  EXPECT_EQ(p->bvh.frames, 344u);  // T-pose + 343
  EXPECT_EQ(p->amc.skeleton.joints.size(), p->bvh.skeleton.joints.size());
  EXPECT_EQ(p->amc.channels(), p->bvh.channels());
  EXPECT_DOUBLE_EQ(p->amc.frame_time, 1.0 / 120.0);
  // Same joint order as the cgspeed file (depth-first :hierarchy order), and parents map onto parents.
  for (std::size_t j = 0; j < p->bvh_index.size(); ++j)
    EXPECT_EQ(p->bvh_index[j], j) << p->amc.skeleton.joints[j].name;
  for (std::size_t j = 1; j < p->amc.skeleton.joints.size(); ++j) {
    const int parent = p->amc.skeleton.joints[j].parent;
    ASSERT_GE(parent, 0);
    EXPECT_EQ(p->bvh.skeleton.joints[p->bvh_index[j]].parent,
              static_cast<int>(p->bvh_index[static_cast<std::size_t>(parent)]))
        << p->amc.skeleton.joints[j].name;
  }
}

TEST(AsfBvhCross, OffsetsAreTheAsfBonesUnscaledExceptTheSevenCgspeedDrops) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto p = load_pair(dir);
  ASSERT_TRUE(p);
  std::size_t dropped = 0;
  for (std::size_t j = 0; j < p->amc.skeleton.joints.size(); ++j) {
    const Joint& ours = p->amc.skeleton.joints[j];
    const Joint& theirs = p->bvh.skeleton.joints[p->bvh_index[j]];
    SCOPED_TRACE(ours.name);
    if (offset_dropped_by_cgspeed(ours.name)) {
      ++dropped;
      EXPECT_EQ(theirs.offset, (Vec3{0, 0, 0}));
      EXPECT_GT(dist(ours.offset, Vec3{}), 1.5);  // thorax 2.07, wrists 1.68 units
      continue;
    }
    EXPECT_LT(dist(ours.offset, theirs.offset), kOffsetTolerance);
    ASSERT_EQ(ours.end_sites.size(), theirs.end_sites.size());
    for (std::size_t e = 0; e < ours.end_sites.size(); ++e) {
      EXPECT_LT(dist(ours.end_sites[e], theirs.end_sites[e]), kOffsetTolerance);
    }
  }
  EXPECT_EQ(dropped, 7u);
}

// Positions of every frame; with_cgspeed_offsets puts the cgspeed OFFSETs into our skeleton.
double worst_difference(const Pair& p, bool with_cgspeed_offsets, bool only_unaffected, std::string& where) {
  Skeleton ours = p.amc.skeleton;
  if (with_cgspeed_offsets) {
    for (std::size_t j = 0; j < ours.joints.size(); ++j)
      ours.joints[j].offset = p.bvh.skeleton.joints[p.bvh_index[j]].offset;
  }
  // Joints whose chain from the root passes a dropped offset.
  std::vector<bool> affected(ours.joints.size(), false);
  for (std::size_t j = 0; j < ours.joints.size(); ++j) {
    const int parent = ours.joints[j].parent;
    affected[j] = offset_dropped_by_cgspeed(ours.joints[j].name) ||
                  (parent >= 0 && affected[static_cast<std::size_t>(parent)]);
  }
  double worst = 0;
  for (std::size_t f = 0; f < p.amc.frames; ++f) {
    const Pose a = forward_kinematics(ours, p.amc.frame(f)).value();
    const Pose b = forward_kinematics(p.bvh.skeleton, p.bvh.frame(f + 1)).value();
    std::size_t site = 0;
    for (std::size_t j = 0; j < ours.joints.size(); ++j) {
      const std::size_t k = p.bvh_index[j];
      if (only_unaffected && affected[j]) {
        site += ours.joints[j].end_sites.size();
        continue;
      }
      const double d = dist(a.joints[j], b.joints[k]);
      if (d > worst) {
        worst = d;
        where = fmt::format("frame {} joint {}", f, ours.joints[j].name);
      }
      // End sites: ours in joint order, theirs likewise (cgspeed and we both list them per joint).
      for (std::size_t e = 0; e < ours.joints[j].end_sites.size(); ++e, ++site) {
        std::size_t their_site = 0;
        for (std::size_t q = 0; q < k; ++q) their_site += p.bvh.skeleton.joints[q].end_sites.size();
        const double de = dist(a.end_sites[site], b.end_sites[their_site + e]);
        if (de > worst) {
          worst = de;
          where = fmt::format("frame {} end site of {}", f, ours.joints[j].name);
        }
      }
    }
  }
  return worst;
}

TEST(AsfBvhCross, UnaffectedJointsAgreeInWorldPositionOnEveryFrame) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto p = load_pair(dir);
  ASSERT_TRUE(p);
  std::string where;
  const double worst = worst_difference(*p, false, true, where);
  EXPECT_LT(worst, kTolerance) << where;
  std::cout << "[ info ] legs, spine to thorax, toes: worst " << worst << " units at " << where << '\n';
}

TEST(AsfBvhCross, AllJointsAgreeWithTheCgspeedOffsets) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto p = load_pair(dir);
  ASSERT_TRUE(p);
  std::string where;
  const double worst = worst_difference(*p, true, false, where);
  EXPECT_LT(worst, kTolerance) << where;
  std::cout << "[ info ] all 31 joints + 7 end sites: worst " << worst << " units at " << where << '\n';
  // Without the cgspeed offsets the dropped thorax shows: the head is ~2.07 units away.
  std::string where2;
  EXPECT_GT(worst_difference(*p, false, false, where2), 2.0);
}

}  // namespace
}  // namespace keypose
