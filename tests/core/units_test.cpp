// The unit of a skeleton (keypose/units.h): hand-made figures at known scales and axes, and a
// table of every shared data file with the unit and source it must get.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "keypose/load.h"
#include "keypose/units.h"
#include "test_support.h"

namespace keypose {
namespace {

using C = ChannelType;

// A person standing in a T-pose, 175 cm from the top of the head (End Site) to the soles (End
// Sites of the feet), in units of cm_per_unit centimetres: Hips, two legs, spine, neck, head, two
// arms. z_up puts the figure's up along +Z (offsets (x, y, z) -> (x, -z, y)). One frame: zeros.
Motion person(double cm_per_unit, bool z_up = false) {
  Motion m;
  m.frame_time = 1.0 / 30.0;
  const auto v = [&](double x, double y, double z) {
    const double k = 1.0 / cm_per_unit;
    return z_up ? Vec3{x * k, -z * k, y * k} : Vec3{x * k, y * k, z * k};
  };
  const std::vector<C> rot{C::kZrotation, C::kXrotation, C::kYrotation};
  std::size_t column = 6;
  auto add = [&](const std::string& name, int parent, Vec3 offset) {
    m.skeleton.joints.push_back({name, parent, offset, rot, column, {}});
    column += 3;
    return static_cast<int>(m.skeleton.joints.size() - 1);
  };
  m.skeleton.joints.push_back(
      {"Hips",
       -1,
       {},
       {C::kXposition, C::kYposition, C::kZposition, C::kZrotation, C::kXrotation, C::kYrotation},
       0,
       {}});
  for (int side : {1, -1}) {
    const std::string s = side > 0 ? "Left" : "Right";
    const int up_leg = add(s + "UpLeg", 0, v(9 * side, -5, 0));
    const int leg = add(s + "Leg", up_leg, v(0, -45, 0));
    const int foot = add(s + "Foot", leg, v(0, -42, 0));
    m.skeleton.joints[static_cast<std::size_t>(foot)].end_sites.push_back(v(0, -8, 12));
  }
  const int spine = add("Spine", 0, v(0, 20, 0));
  const int neck = add("Neck", spine, v(0, 30, 0));
  const int head = add("Head", neck, v(0, 10, 0));
  m.skeleton.joints[static_cast<std::size_t>(head)].end_sites.push_back(v(0, 15, 0));
  for (int side : {1, -1}) {
    const std::string s = side > 0 ? "Left" : "Right";
    const int arm = add(s + "Arm", neck, v(15 * side, -5, 0));
    const int hand = add(s + "Hand", arm, v(55 * side, 0, 0));
    m.skeleton.joints[static_cast<std::size_t>(hand)].end_sites.push_back(v(20 * side, 0, 0));
  }
  m.frames = 1;
  m.values.assign(m.skeleton.channel_count(), 0.0);
  return m;
}

struct Scale {
  const char* unit;
  double cm;
};

TEST(Units, HandMadeFigureAtEveryScaleGetsItsUnitFromItsHeight) {
  for (bool z_up : {false, true}) {
    for (const Scale& s : {Scale{"centimetre", 1.0}, Scale{"inch", 2.54}, Scale{"metre", 100.0},
                           Scale{"CMU unit (1/0.45 inch)", kCmuUnitCm}, Scale{"millimetre", 0.1}}) {
      SCOPED_TRACE(std::string(s.unit) + (z_up ? " z-up" : " y-up"));
      const Motion m = person(s.cm, z_up);
      const FigureHeight h = figure_height(m).value();
      EXPECT_NEAR(h.units * s.cm, 175.0, 1e-9);
      EXPECT_TRUE(h.from_rest);
      EXPECT_EQ(h.up_axis, z_up ? 2 : 1);
      EXPECT_EQ(h.up_sign, 1);
      const UnitChoice u = detect_unit(m).value();
      EXPECT_EQ(u.source, UnitSource::kRestHeight);
      EXPECT_DOUBLE_EQ(u.cm_per_unit, s.cm);
      EXPECT_EQ(u.unit_name, s.unit);
      EXPECT_NEAR(u.rest_height_cm, 175.0, 1e-9);
      EXPECT_TRUE(u.plausible_human);
      EXPECT_TRUE(u.warning.empty()) << u.warning;
      EXPECT_EQ(cmu_skeleton(m.skeleton), CmuSkeleton::kNone);
    }
  }
}

TEST(Units, UpsideDownFigureIsMeasuredAlongMinusY) {
  Motion m = person(1.0);
  for (Joint& j : m.skeleton.joints) {
    j.offset.y = -j.offset.y;
    for (Vec3& e : j.end_sites) e.y = -e.y;
  }
  const FigureHeight h = figure_height(m).value();
  EXPECT_EQ(h.up_axis, 1);
  EXPECT_EQ(h.up_sign, -1);
  EXPECT_NEAR(h.units, 175.0, 1e-9);
}

// OFFSETs in the bones' own frames (as the Bandai files): the rest pose lies along +X, head and
// feet on the same side; every joint has position channels whose values are the standing
// offsets, so the posed frames stand.
TEST(Units, RestPoseThatDoesNotStandIsMeasuredOnPosedFrames) {
  const Motion standing = person(1.0);
  Motion m;
  m.frame_time = standing.frame_time;
  std::size_t column = 0;
  for (const Joint& j : standing.skeleton.joints) {
    Joint k = j;
    const double len = std::sqrt(j.offset.x * j.offset.x + j.offset.y * j.offset.y + j.offset.z * j.offset.z);
    k.offset = {len, 0, 0};
    k.channels = {C::kXposition, C::kYposition, C::kZposition, C::kZrotation, C::kXrotation, C::kYrotation};
    k.first_channel = column;
    column += 6;
    m.skeleton.joints.push_back(k);
  }
  m.frames = 5;
  for (std::size_t f = 0; f < m.frames; ++f) {
    for (const Joint& j : standing.skeleton.joints) {
      const double lift = static_cast<double>(f);  // the figure rises; its height does not change
      m.values.insert(m.values.end(),
                      {j.offset.x, j.offset.y + (j.parent < 0 ? lift : 0), j.offset.z, 0, 0, 0});
    }
  }
  const FigureHeight h = figure_height(m).value();
  EXPECT_FALSE(h.from_rest);
  EXPECT_EQ(h.frames_used, 5u);
  EXPECT_NEAR(h.units, 175.0, 1e-9);
  const UnitChoice u = detect_unit(m).value();
  EXPECT_EQ(u.source, UnitSource::kRestHeight);
  EXPECT_DOUBLE_EQ(u.cm_per_unit, 1.0);
  EXPECT_NE(u.reason.find("posed frames"), std::string::npos) << u.reason;
}

TEST(Units, ImplausibleFigureWarns) {
  // 175 cm drawn 4x too large in centimetres: 700 units, nearest "centimetre" (700 cm) or
  // "millimetre" (70 cm), both outside the band.
  const Motion m = person(0.25);
  const UnitChoice u = detect_unit(m).value();
  EXPECT_FALSE(u.plausible_human);
  EXPECT_FALSE(u.warning.empty());
  EXPECT_NE(u.warning.find("outside the 120 - 220 cm"), std::string::npos) << u.warning;
}

TEST(Units, UserUnitWinsAndIsJudged) {
  const Motion m = person(1.0);
  UnitHints hints;
  hints.user_cm_per_unit = 2.54;
  const UnitChoice u = detect_unit(m, hints).value();
  EXPECT_EQ(u.source, UnitSource::kUser);
  EXPECT_DOUBLE_EQ(u.cm_per_unit, 2.54);
  EXPECT_NEAR(u.rest_height_cm, 175.0 * 2.54, 1e-9);
  EXPECT_FALSE(u.plausible_human);
  EXPECT_NE(u.warning.find("(user)"), std::string::npos) << u.warning;
  hints.user_cm_per_unit = -1.0;  // not a unit: ignored, the rule decides
  const UnitChoice v = detect_unit(m, hints).value();
  EXPECT_EQ(v.source, UnitSource::kRestHeight);
  EXPECT_NE(v.reason.find("ignored"), std::string::npos) << v.reason;
}

TEST(Units, AsfUnitsGiveTheUnit) {
  const Motion m = person(2.54 / 0.45);
  UnitHints hints;
  hints.asf_length_unit = 0.45;
  const UnitChoice u = detect_unit(m, hints).value();
  EXPECT_EQ(u.source, UnitSource::kAsfUnits);
  EXPECT_DOUBLE_EQ(u.cm_per_unit, 2.54 / 0.45);
  EXPECT_TRUE(u.plausible_human);
  hints.asf_length_unit = 1.0;  // inches, as the ASF says, though the figure then is 79 cm tall
  const UnitChoice v = detect_unit(m, hints).value();
  EXPECT_EQ(v.source, UnitSource::kAsfUnits);
  EXPECT_DOUBLE_EQ(v.cm_per_unit, 2.54);
  EXPECT_FALSE(v.plausible_human);
}

TEST(Units, NothingToMeasureFallsBackToTheCmuUnitWithAWarning) {
  Motion empty;
  const UnitChoice u = detect_unit(empty).value();
  EXPECT_EQ(u.source, UnitSource::kDefault);
  EXPECT_DOUBLE_EQ(u.cm_per_unit, kCmuUnitCm);
  EXPECT_FALSE(u.plausible_human);
  EXPECT_NE(u.warning.find("cannot be measured"), std::string::npos) << u.warning;
  EXPECT_STREQ(unit_source_name(UnitSource::kDefault), "default");
  EXPECT_STREQ(unit_source_name(UnitSource::kCmuStructure), "cmu-structure");
  EXPECT_STREQ(unit_source_name(UnitSource::kAsfUnits), "asf-units");
  EXPECT_STREQ(unit_source_name(UnitSource::kRestHeight), "rest-height");
  EXPECT_STREQ(unit_source_name(UnitSource::kUser), "user");
}

TEST(Units, UnitLineSaysUnitSourceAndReason) {
  const UnitChoice u = detect_unit(person(2.54)).value();
  EXPECT_EQ(unit_line(u).rfind("1 unit = 2.54 cm (source: rest-height, the figure is 68.9", 0), 0u)
      << unit_line(u);
}

// The expected unit of every shared data file: cm per unit and source.
struct Expected {
  double cm;
  UnitSource source;
  bool plausible;
};

Expected expected_for(const std::string& file) {
  const auto starts = [&](const char* p) { return file.rfind(p, 0) == 0; };
  if (starts("cmu/") || starts("cmu-variants/max/") || starts("cmu-variants/amc2bvh/"))
    return {kCmuUnitCm, UnitSource::kCmuStructure, true};
  if (starts("cmu-variants/daz/") || file == "other/pirouette.bvh")
    return {1.0, UnitSource::kCmuStructure, true};
  if (starts("cmu-asf/")) return {2.54 / 0.45, UnitSource::kAsfUnits, true};
  static const std::map<std::string, Expected> others = {
      {"other/Boxing_Toes.bvh", {1.0, UnitSource::kRestHeight, true}},
      {"other/dataset-1_walk_normal_001.bvh", {1.0, UnitSource::kRestHeight, true}},
      {"other/bvh_test1.bvh", {2.54, UnitSource::kRestHeight, true}},
      {"other/bvh_test2.bvh", {1.0, UnitSource::kRestHeight, true}},
      {"other/rotation_first_root.bvh", {kCmuUnitCm, UnitSource::kRestHeight, true}},
      {"other/full_precision_frame_time.bvh", {kCmuUnitCm, UnitSource::kDefault, false}},
  };
  const auto it = others.find(file);
  if (it == others.end()) ADD_FAILURE() << "no expected unit for " << file << ": add it to the table";
  return it == others.end() ? Expected{0, UnitSource::kDefault, false} : it->second;
}

TEST(UnitsData, EverySharedFileGetsItsUnit) {
  KEYPOSE_REQUIRE_DATA(dir);
  std::size_t checked = 0;
  for (const test::ManifestRow& row : test::read_manifest(dir)) {
    if (row.file.ends_with(".asf")) continue;  // skeletons: loaded with their AMC below
    SCOPED_TRACE(row.file);
    auto loaded = load_motion(dir / row.file);
    ASSERT_TRUE(loaded) << loaded.error().located_message();
    UnitHints hints;
    hints.asf_length_unit = loaded->asf_length_unit;
    const UnitChoice u = detect_unit(loaded->motion, hints).value();
    const Expected e = expected_for(row.file);
    EXPECT_DOUBLE_EQ(u.cm_per_unit, e.cm) << u.reason;
    EXPECT_EQ(u.source, e.source) << u.reason;
    EXPECT_EQ(u.plausible_human, e.plausible) << u.reason << " / " << u.warning;
    EXPECT_EQ(u.warning.empty(), e.plausible) << u.warning;
    ++checked;
  }
  EXPECT_EQ(checked, 42u);  // 44 manifest rows, 2 of them ASF skeletons
}

TEST(UnitsData, CmuJointSetsAreRecognisedAndNothingElse) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::map<std::string, CmuSkeleton> kinds = {
      {"cmu/02_01.bvh", CmuSkeleton::kMotionBuilder},
      {"cmu/12_01.bvh", CmuSkeleton::kMotionBuilder},
      {"cmu-variants/max/94_01.bvh", CmuSkeleton::kMax},
      {"cmu-variants/amc2bvh/16_01.bvh", CmuSkeleton::kAmc},
      {"cmu-asf/02_01.amc", CmuSkeleton::kAmc},
      {"cmu-variants/daz/10_01.bvh", CmuSkeleton::kDaz},
      {"other/pirouette.bvh", CmuSkeleton::kDaz},
      {"other/bvh_test1.bvh", CmuSkeleton::kNone},
      {"other/Boxing_Toes.bvh", CmuSkeleton::kNone},
      {"other/dataset-1_walk_normal_001.bvh", CmuSkeleton::kNone},
  };
  for (const auto& [file, kind] : kinds) {
    auto loaded = load_motion(dir / file);
    ASSERT_TRUE(loaded) << file;
    EXPECT_EQ(cmu_skeleton(loaded->motion.skeleton), kind) << file;
  }
  // One joint renamed or re-parented is not the CMU joint set any more.
  auto walk = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(walk);
  Skeleton renamed = walk->motion.skeleton;
  renamed.joints[16].name = "Skull";
  EXPECT_EQ(cmu_skeleton(renamed), CmuSkeleton::kNone);
  Skeleton reparented = walk->motion.skeleton;
  reparented.joints[23].parent = 19;
  EXPECT_EQ(cmu_skeleton(reparented), CmuSkeleton::kNone);
}

TEST(UnitsData, RescaledCmuSkeletonIsMeasuredInstead) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto walk = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(walk);
  Motion m = walk->motion;
  for (Joint& j : m.skeleton.joints) {  // the CMU figure converted to centimetres
    j.offset = {j.offset.x * kCmuUnitCm, j.offset.y * kCmuUnitCm, j.offset.z * kCmuUnitCm};
    for (Vec3& e : j.end_sites) e = {e.x * kCmuUnitCm, e.y * kCmuUnitCm, e.z * kCmuUnitCm};
  }
  const UnitChoice u = detect_unit(m).value();
  EXPECT_EQ(u.source, UnitSource::kRestHeight);
  EXPECT_DOUBLE_EQ(u.cm_per_unit, 1.0);
  EXPECT_NE(u.reason.find("rescaled"), std::string::npos) << u.reason;
}

TEST(UnitsData, HeightsOfTheSharedFiles) {
  KEYPOSE_REQUIRE_DATA(dir);
  // cm, from the rest pose (the Bandai walk: its posed frames), to 0.1 cm.
  const std::map<std::string, double> heights = {
      {"cmu/02_01.bvh", 142.3},
      {"cmu-variants/max/94_01.bvh", 127.8},
      {"cmu-variants/daz/10_01.bvh", 152.7},
      {"other/pirouette.bvh", 152.7},
      {"other/Boxing_Toes.bvh", 173.3},
      {"other/bvh_test2.bvh", 182.35},
      {"other/bvh_test1.bvh", 162.6},
  };
  for (const auto& [file, cm] : heights) {
    auto loaded = load_motion(dir / file);
    ASSERT_TRUE(loaded) << file;
    EXPECT_NEAR(detect_unit(loaded->motion).value().rest_height_cm, cm, 0.05) << file;
  }
}

}  // namespace
}  // namespace keypose
