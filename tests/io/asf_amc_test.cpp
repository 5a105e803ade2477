// ASF/AMC reader: what each part of the formats means, on tiny inline fixtures, and the real
// CMU pairs in ../shared/data/cmu-asf. The Motion built from them is checked against the Acclaim
// definition of a pose, computed here independently of the reader (see acclaim_pose below).

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "keypose/asf_amc.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::dist;

// Four bones: one without dof, one with all three and an axis rotation, one with a single dof and
// an axis about all three axes, and one whose dof are listed z before y (not ascending).
constexpr const char* kTinyAsf = R"(# AST/ASF test skeleton
:version 1.10
:name tiny
:units
  mass 1.0
  length 0.45
  angle deg
:documentation
   free text: it may even hold colons
   and several lines
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name hip
     direction 1 0 0
     length 2
     axis 0 0 0  XYZ
  end
  begin
     id 2
     name thigh
     direction 0 -1 0
     length 5
     axis 0 0 20  XYZ
    dof rx ry rz
    limits (-160.0 20.0)
           (-70.0 70.0)
           (-60.0 70.0)
  end
  begin
     id 3
     name shin   # a comment after a value
     direction 0.6 -0.8 0
     length 4
     axis 10 -30 45 XYZ
    dof rx
    limits (-10.0 170.0)
  end
  begin
     id 4
     name spine
     direction 0 2 0
     length 3
     axis 0 0 0 XYZ
    dof rz ry
    limits (-inf inf) (-30 30)
  end
:hierarchy
  begin
    root hip spine
    hip thigh
    thigh shin
  end
)";

constexpr const char* kAmc = R"(#!OML:ASF tiny.asf
:FULLY-SPECIFIED
:DEGREES
1
root 1 2 3 10 20 30
thigh 5 6 7
shin 40
spine 8 9
2
spine -8 -9
shin 45
root 1.5 2.5 3.5 -10 -20 -30
thigh -5 -6 -7
)";

AsfSkeleton tiny_skeleton() {
  auto s = parse_asf(kTinyAsf, "tiny.asf");
  EXPECT_TRUE(s) << s.error().located_message();
  return s ? *s : AsfSkeleton{};
}

Mat3 compose(const AxisOrder& order, const double* deg, std::size_t n) {
  Mat3 r;
  for (std::size_t i = 0; i < n; ++i) r = axis_rotation_matrix(order[i], deg[i]) * r;
  return r;
}

Vec3 add(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 scale(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }

// The Acclaim definition of a pose (CMU's ASF/AMC notes): with C from a bone's axis and M from its
// dof values, the bone's world rotation is W = W_parent * C M C^-1 and its end is
// end_parent + W * (length * direction); the root's end is its translation. Returns the start of
// every bone (joint order of the Motion: root, then bones) and the end of every bone.
struct AcclaimPose {
  std::vector<Vec3> start;  // 1 + bones
  std::vector<Vec3> end;    // bones
};
AcclaimPose acclaim_pose(const AsfSkeleton& s, const AmcMotion& amc, std::size_t f) {
  const double* v = amc.values.data() + f * amc.width;
  const double k = amc.angles_in_degrees ? 1.0 : 180.0 / std::numbers::pi;
  Vec3 t = s.root_position;
  std::vector<int> rot_axes;
  std::vector<double> rot_deg;
  for (std::size_t i = 0; i < s.root_order.size(); ++i) {
    const int d = s.root_order[i];
    if (d == 0) t.x = v[i];
    if (d == 1) t.y = v[i];
    if (d == 2) t.z = v[i];
    if (d >= 3) {
      rot_axes.push_back(d - 3);
      rot_deg.push_back(v[i] * k);
    }
  }
  std::size_t col = s.root_order.size();
  const Mat3 cr = compose(s.root_axis_order, s.root_orientation_deg.data(), 3);
  Mat3 mr;
  for (std::size_t i = 0; i < rot_axes.size(); ++i) mr = axis_rotation_matrix(rot_axes[i], rot_deg[i]) * mr;
  const Mat3 w_root = cr * mr * transpose(cr);
  std::vector<Mat3> w(s.bones.size());
  AcclaimPose p;
  p.start.push_back(t);
  p.end.resize(s.bones.size());
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    const AsfBone& bone = s.bones[b];
    Mat3 m;
    for (std::size_t i = 0; i < bone.dofs.size(); ++i)
      m = axis_rotation_matrix(bone.dofs[i], v[col + i] * k) * m;
    col += bone.dofs.size();
    const Mat3 c = compose(bone.axis_order, bone.axis_deg.data(), 3);
    const Mat3 parent_w = bone.parent < 0 ? w_root : w[static_cast<std::size_t>(bone.parent)];
    const Vec3 start = bone.parent < 0 ? t : p.end[static_cast<std::size_t>(bone.parent)];
    w[b] = parent_w * (c * m * transpose(c));
    p.start.push_back(start);
    p.end[b] = add(start, w[b] * scale(bone.direction, bone.length));
  }
  return p;
}

// Forward kinematics of the Motion gives the Acclaim positions: bone starts at the joints, bone
// ends at the next joint or, for leaves, at the End Site.
void expect_motion_matches_acclaim(const AsfSkeleton& s, const AmcMotion& amc, const Motion& m, double tol) {
  ASSERT_EQ(m.skeleton.joints.size(), s.bones.size() + 1);
  double worst = 0;
  for (std::size_t f = 0; f < m.frames; ++f) {
    const Pose pose = forward_kinematics(m.skeleton, m.frame(f)).value();
    const AcclaimPose ref = acclaim_pose(s, amc, f);
    for (std::size_t j = 0; j < ref.start.size(); ++j)
      worst = std::max(worst, dist(pose.joints[j], ref.start[j]));
    std::size_t site = 0;
    for (std::size_t b = 0; b < s.bones.size(); ++b) {
      const Joint& joint = m.skeleton.joints[b + 1];
      for (std::size_t e = 0; e < joint.end_sites.size(); ++e)
        worst = std::max(worst, dist(pose.end_sites[site++], ref.end[b]));
    }
  }
  EXPECT_LT(worst, tol);
}

TEST(AsfReader, ReadsUnitsRootBonesAndHierarchy) {
  const AsfSkeleton s = tiny_skeleton();
  EXPECT_EQ(s.name, "tiny");
  EXPECT_DOUBLE_EQ(s.length_unit, 0.45);
  EXPECT_TRUE(s.angles_in_degrees);
  EXPECT_EQ(s.root_order, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  ASSERT_EQ(s.bones.size(), 4u);
  // Depth-first hierarchy order: root's children hip then spine, hip's subtree first.
  EXPECT_EQ(s.bones[0].name, "hip");
  EXPECT_EQ(s.bones[1].name, "thigh");
  EXPECT_EQ(s.bones[2].name, "shin");
  EXPECT_EQ(s.bones[3].name, "spine");
  EXPECT_EQ(s.bones[0].parent, -1);
  EXPECT_EQ(s.bones[1].parent, 0);
  EXPECT_EQ(s.bones[2].parent, 1);
  EXPECT_EQ(s.bones[3].parent, -1);
  EXPECT_TRUE(s.bones[0].dofs.empty());
  EXPECT_EQ(s.bones[1].dofs, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(s.bones[3].dofs, (std::vector<int>{2, 1}));
  // limits over several lines, and infinite limits on one line
  ASSERT_EQ(s.bones[1].limits.size(), 3u);
  EXPECT_DOUBLE_EQ(s.bones[1].limits[2][1], 70.0);
  ASSERT_EQ(s.bones[3].limits.size(), 2u);
  EXPECT_TRUE(std::isinf(s.bones[3].limits[0][0]) && s.bones[3].limits[0][0] < 0);
  // direction is normalized, length kept as written
  EXPECT_DOUBLE_EQ(s.bones[3].direction.y, 1.0);
  EXPECT_DOUBLE_EQ(s.bones[3].length, 3.0);
  EXPECT_DOUBLE_EQ(s.bones[2].axis_deg[2], 45.0);
  EXPECT_EQ(s.amc_width(), 6u + 0 + 3 + 1 + 2);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(AmcReader, BoneLinesInAnyOrderLandInSkeletonOrder) {
  const AsfSkeleton s = tiny_skeleton();
  auto amc = parse_amc(kAmc, "tiny.amc", s);
  ASSERT_TRUE(amc) << amc.error().located_message();
  EXPECT_EQ(amc->frames, 2u);
  EXPECT_EQ(amc->first_frame, 1u);
  ASSERT_EQ(amc->width, 12u);
  // root(6) thigh(3) shin(1) spine(2): frame 2 was written spine, shin, root, thigh
  const std::vector<double> f2(amc->values.begin() + 12, amc->values.end());
  EXPECT_EQ(f2, (std::vector<double>{1.5, 2.5, 3.5, -10, -20, -30, -5, -6, -7, 45, -8, -9}));
}

TEST(AmcToMotion, LayoutIsRootPlusOneZyxJointPerBone) {
  const AsfSkeleton s = tiny_skeleton();
  auto amc = parse_amc(kAmc, "tiny.amc", s);
  ASSERT_TRUE(amc);
  auto m = amc_to_motion(s, *amc);
  ASSERT_TRUE(m) << m.error().located_message();
  EXPECT_EQ(m->format, SourceFormat::kAsfAmc);
  EXPECT_DOUBLE_EQ(m->frame_time, 1.0 / 120.0);
  ASSERT_EQ(m->skeleton.joints.size(), 5u);
  EXPECT_EQ(m->channels(), 6u + 4 * 3);
  const auto& j = m->skeleton.joints;
  EXPECT_EQ(j[0].name, "root");
  EXPECT_EQ(channel_name(j[0].channels[3]), std::string("Zrotation"));
  EXPECT_EQ(j[2].name, "thigh");
  EXPECT_EQ(j[2].parent, 1);
  // offset of a bone = its parent's direction * length; root's children sit at the root
  EXPECT_EQ(j[1].offset, (Vec3{0, 0, 0}));
  EXPECT_EQ(j[2].offset, (Vec3{2, 0, 0}));
  EXPECT_NEAR(j[3].offset.y, -5.0, 1e-12);
  // leaves get an End Site at their own vector, inner bones none
  EXPECT_TRUE(j[2].end_sites.empty());
  ASSERT_EQ(j[3].end_sites.size(), 1u);
  EXPECT_NEAR(j[3].end_sites[0].x, 2.4, 1e-12);
  EXPECT_NEAR(j[3].end_sites[0].y, -3.2, 1e-12);
  ASSERT_EQ(j[4].end_sites.size(), 1u);
  // Root with zero orientation: the AMC values themselves, rotations as Z Y X.
  const auto f0 = m->frame(0);
  EXPECT_EQ((std::vector<double>(f0.begin(), f0.begin() + 6)), (std::vector<double>{1, 2, 3, 30, 20, 10}));
  // hip has no dof: constant zero channels
  EXPECT_EQ((std::vector<double>(f0.begin() + 6, f0.begin() + 9)), (std::vector<double>{0, 0, 0}));
  // thigh with axis 0 0 20 is baked: not its raw values
  EXPECT_GT(std::fabs(f0[9] - 7.0) + std::fabs(f0[11] - 5.0), 1e-3);
  expect_motion_matches_acclaim(s, *amc, *m, 1e-12);
}

TEST(AsfReader, HierarchyMayComeBeforeTheBones) {
  const std::string text = kTinyAsf;
  const auto h = text.find(":hierarchy");
  const auto b = text.find(":bonedata");
  const std::string moved = text.substr(0, b) + text.substr(h) + text.substr(b, h - b);
  auto s = parse_asf(moved, "moved.asf");
  ASSERT_TRUE(s) << s.error().located_message();
  ASSERT_EQ(s->bones.size(), 4u);
  EXPECT_EQ(s->bones[2].name, "shin");
  EXPECT_EQ(s->bones[2].parent, 1);
}

TEST(AmcToMotion, AxisZeroAscendingDofKeepsTheValuesExactly) {
  constexpr const char* asf =
      ":bonedata\nbegin\nname a\ndirection 0 1 0\nlength 1\naxis 0 0 0 XYZ\ndof rx rz\nend\n"
      ":hierarchy\nbegin\nroot a\nend\n";
  auto s = parse_asf(asf, "a.asf");
  ASSERT_TRUE(s) << s.error().located_message();
  auto amc = parse_amc("1\nroot 0 0 0 0 0 0\na 12.345678901234 -98.7654321\n", "a.amc", *s);
  ASSERT_TRUE(amc) << amc.error().located_message();
  auto m = amc_to_motion(*s, *amc);
  ASSERT_TRUE(m);
  const auto f = m->frame(0);
  EXPECT_EQ(f[6], -98.7654321);      // Z
  EXPECT_EQ(f[7], 0.0);              // Y (no dof)
  EXPECT_EQ(f[8], 12.345678901234);  // X
}

TEST(AmcToMotion, RadiansRootOrderAndOrientation) {
  // angle rad: axis, orientation in radians; AMC :RADIANS; the root order permuted.
  const std::string asf =
      std::string(":units\n  angle rad\n  length 1\n:root\n  order RZ TX RX TY RY TZ\n  axis ZYX\n") +
      "  position 0 0 0\n  orientation 0.1 0.2 0.3\n:bonedata\n begin\n  name a\n  direction 1 1 0\n" +
      "  length 2\n  axis 0.5 0 -0.25 XYZ\n  dof rx ry rz\n  limits (-3.14 3.14) (-1 1)\n (-2 2)\n end\n" +
      ":hierarchy\n begin\n  root a\n end\n";
  auto s = parse_asf(asf, "r.asf");
  ASSERT_TRUE(s) << s.error().located_message();
  EXPECT_FALSE(s->angles_in_degrees);
  EXPECT_NEAR(s->bones[0].axis_deg[0], 0.5 * 180 / std::numbers::pi, 1e-12);
  EXPECT_NEAR(s->bones[0].limits[0][1], 3.14 * 180 / std::numbers::pi, 1e-12);
  auto amc = parse_amc(":RADIANS\n1\nroot 0.3 5 0.1 6 0.2 7\na 0.4 -0.5 0.6\n2\na 1 2 3\nroot 0 0 0 0 0 0\n",
                       "r.amc", *s);
  ASSERT_TRUE(amc) << amc.error().located_message();
  EXPECT_FALSE(amc->angles_in_degrees);
  auto m = amc_to_motion(*s, *amc);
  ASSERT_TRUE(m);
  const auto f = m->frame(0);
  EXPECT_EQ(f[0], 5.0);
  EXPECT_EQ(f[1], 6.0);
  EXPECT_EQ(f[2], 7.0);
  expect_motion_matches_acclaim(*s, *amc, *m, 1e-12);
}

TEST(AmcToMotion, CrlfCommentsAndFramesFromZeroAreAccepted) {
  std::string asf = kTinyAsf;
  std::string crlf;
  for (char c : asf) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  auto s = parse_asf(crlf, "crlf.asf");
  ASSERT_TRUE(s) << s.error().located_message();
  EXPECT_EQ(s->bones.size(), 4u);
  EXPECT_EQ(s->bones[2].name, "shin");
  auto amc = parse_amc(
      "# header\r\n:FULLY-SPECIFIED\r\n0\r\nroot 0 0 0 0 0 0  # trailing\r\nthigh 1 2 3\r\nshin 4\r\n"
      "spine 5 6\r\n1\r\nroot 0 0 0 0 0 0\r\nthigh 1 2 3\r\nshin 4\r\nspine 5 6\r\n",
      "crlf.amc", *s);
  ASSERT_TRUE(amc) << amc.error().located_message();
  EXPECT_EQ(amc->frames, 2u);
  EXPECT_EQ(amc->first_frame, 0u);
}

TEST(AmcToMotion, ChannelsStayContinuousThroughHalfTurns) {
  // A bone with an axis rotation (so values are baked) spun a full turn about x over 73 frames.
  constexpr const char* asf =
      ":bonedata\nbegin\nname a\ndirection 0 1 0\nlength 1\naxis 30 40 50 XYZ\ndof rx\nend\n"
      ":hierarchy\nbegin\nroot a\nend\n";
  auto s = parse_asf(asf, "spin.asf");
  ASSERT_TRUE(s);
  std::string text;
  for (int f = 0; f < 73; ++f) text += fmt::format("{}\nroot 0 0 0 0 0 {}\na {}\n", f + 1, f * 5, f * 5);
  auto amc = parse_amc(text, "spin.amc", *s);
  ASSERT_TRUE(amc) << amc.error().located_message();
  auto m = amc_to_motion(*s, *amc);
  ASSERT_TRUE(m);
  double max_step = 0;
  for (std::size_t f = 1; f < m->frames; ++f) {
    for (std::size_t c = 3; c < m->channels(); ++c)
      max_step = std::max(max_step, std::fabs(m->frame(f)[c] - m->frame(f - 1)[c]));
  }
  // 5 degrees a frame about an oblique axis moves Euler angles by up to ~25 degrees a frame; a wrap
  // at +-180 or a switch between the two Euler solutions would be a step of 180 or more.
  EXPECT_LT(max_step, 90.0);
  // The full turn winds some channel through a whole turn instead of wrapping it.
  double winding = 0;
  for (std::size_t c = 6; c < 9; ++c)
    winding = std::max(winding, std::fabs(m->frame(72)[c] - m->frame(0)[c]));
  EXPECT_NEAR(winding, 360.0, 1e-6);
  expect_motion_matches_acclaim(*s, *amc, *m, 1e-9);
}

TEST(AmcToMotion, RejectsABadFrameRate) {
  const AsfSkeleton s = tiny_skeleton();
  auto amc = parse_amc(kAmc, "tiny.amc", s);
  ASSERT_TRUE(amc);
  for (double fps : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    auto m = amc_to_motion(s, *amc, fps);
    ASSERT_FALSE(m);
    EXPECT_EQ(m.error().code, ErrorCode::kInvalidArgument);
  }
  auto m = amc_to_motion(s, *amc, 30.0);
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->frame_time, 1.0 / 30.0);
}

TEST(AsfCandidates, SubjectSkeletonFirstThenSameStem) {
  const auto c = asf_candidates_for("dir/02_01.amc");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0], std::filesystem::path("dir/02.asf"));
  EXPECT_EQ(c[1], std::filesystem::path("dir/02_01.asf"));
  const auto d = asf_candidates_for("walk.amc");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], std::filesystem::path("walk.asf"));
}

// ---- real data ----

TEST(AsfAmcData, EveryPairReadsWithTheManifestFrameCount) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto rows = test::manifest_files(dir, ".amc");
  ASSERT_EQ(rows.size(), 2u) << "manifest lists 02_01.amc and 35_01.amc";
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto loaded = load_motion(dir / row.file);
    ASSERT_TRUE(loaded) << loaded.error().located_message();
    ASSERT_TRUE(row.frames);
    const Motion& m = loaded->motion;
    EXPECT_EQ(m.frames, static_cast<std::size_t>(*row.frames));
    EXPECT_EQ(m.skeleton.joints.size(), 31u);
    EXPECT_EQ(m.channels(), 96u);                // the cgspeed layout: 6 + 30 bones x 3
    EXPECT_EQ(m.skeleton.end_site_count(), 7u);  // as in the cgspeed BVH
    EXPECT_EQ(m.format, SourceFormat::kAsfAmc);
    EXPECT_TRUE(loaded->fps_defaulted);
    EXPECT_DOUBLE_EQ(m.fps(), 120.0);
    const std::string subject = std::filesystem::path(row.file).filename().string().substr(0, 2);
    EXPECT_EQ(loaded->skeleton_file, dir / "cmu-asf" / (subject + ".asf"));
    EXPECT_TRUE(m.warnings.empty());
  }
  // The ASF rows of the manifest are the skeletons the AMC rows used.
  EXPECT_EQ(test::manifest_files(dir, ".asf").size(), 2u);
}

TEST(AsfAmcData, MotionMatchesTheAcclaimDefinitionOnEveryFrame) {
  KEYPOSE_REQUIRE_DATA(dir);
  for (const char* subject : {"02", "35"}) {
    SCOPED_TRACE(subject);
    auto s = read_asf(dir / "cmu-asf" / (std::string(subject) + ".asf"));
    ASSERT_TRUE(s) << s.error().located_message();
    EXPECT_DOUBLE_EQ(s->length_unit, 0.45);
    auto amc = read_amc(dir / "cmu-asf" / (std::string(subject) + "_01.amc"), *s);
    ASSERT_TRUE(amc) << amc.error().located_message();
    auto m = amc_to_motion(*s, *amc);
    ASSERT_TRUE(m);
    // 1e-9 skeleton units: only rounding separates the two computations.
    expect_motion_matches_acclaim(*s, *amc, *m, 1e-9);
  }
}

TEST(AsfAmcData, FpsOptionOverridesTheDefault) {
  KEYPOSE_REQUIRE_DATA(dir);
  LoadOptions o;
  o.fps = 60.0;
  o.skeleton = dir / "cmu-asf/02.asf";
  auto loaded = load_motion(dir / "cmu-asf/02_01.amc", o);
  ASSERT_TRUE(loaded) << loaded.error().located_message();
  EXPECT_FALSE(loaded->fps_defaulted);
  EXPECT_DOUBLE_EQ(loaded->motion.frame_time, 1.0 / 60.0);
  EXPECT_EQ(loaded->skeleton_file, o.skeleton);
}

TEST(AsfAmcData, MissingSkeletonNamesTheFileLookedFor) {
  const auto dir = test::scratch_dir("asf_missing");
  { std::ofstream(dir / "07_03.amc") << "1\nroot 0 0 0 0 0 0\n"; }
  auto loaded = load_motion(dir / "07_03.amc");
  ASSERT_FALSE(loaded);
  EXPECT_EQ(loaded.error().code, ErrorCode::kIo);
  EXPECT_NE(loaded.error().message.find((dir / "07.asf").string()), std::string::npos)
      << loaded.error().message;
  EXPECT_NE(loaded.error().message.find("give its ASF file as the skeleton option"), std::string::npos);
  // With the same-stem skeleton present it is used.
  { std::ofstream(dir / "07_03.asf") << ":bonedata\n"; }
  auto found = load_motion(dir / "07_03.amc");
  ASSERT_TRUE(found) << found.error().located_message();
  EXPECT_EQ(found->skeleton_file, dir / "07_03.asf");
  EXPECT_EQ(found->motion.skeleton.joints.size(), 1u);
}

}  // namespace
}  // namespace keypose
