// FBX, glTF and Collada input (keypose/scene.h) against real producers: Blender 3.4's exports of
// shared CMU BVH files (../shared/fbx, its README.md), keypose's own glTF written back, and the
// assimp test models of Debian's assimp-testmodels.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/gltf.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/scene.h"
#include "keypose/units.h"
#include "test_support.h"

namespace keypose {
namespace {

std::filesystem::path fbx_dir(const std::filesystem::path& data) { return data.parent_path() / "fbx"; }

#define KEYPOSE_REQUIRE_FBX(var)                         \
  KEYPOSE_REQUIRE_DATA(data_##var);                      \
  const std::filesystem::path var = fbx_dir(data_##var); \
  if (!std::filesystem::is_regular_file(var / "02_01.fbx")) GTEST_SKIP() << "no ../shared/fbx"

// The Mixamo name Blender's export gave a CMU joint (../shared/fbx/README.md).
std::string mixamo_name(const std::string& cmu) {
  if (cmu == "LowerBack") return "mixamorig:Spine";
  if (cmu == "Spine") return "mixamorig:Spine1";
  if (cmu == "Spine1") return "mixamorig:Spine2";
  return "mixamorig:" + cmu;
}

// Largest distance in cm between the joints of a and b matched by name (b's name through rename
// when b has no joint of a's name), over every frame; both in their resolved units.
struct Match {
  double max_cm = 0;
  std::size_t joints = 0;
  std::string worst_joint;
  std::size_t worst_frame = 0;
};
Match compare_positions(const LoadedMotion& a, const LoadedMotion& b, bool mixamo = false) {
  Match out;
  const auto ua = resolve_unit(a);
  const auto ub = resolve_unit(b);
  EXPECT_TRUE(ua && ub);
  if (!ua || !ub) return out;
  const auto pa = world_positions(a.motion);
  const auto pb = world_positions(b.motion);
  EXPECT_TRUE(pa && pb);
  if (!pa || !pb) return out;
  const std::size_t na = fk_point_count(a.motion.skeleton);
  const std::size_t nb = fk_point_count(b.motion.skeleton);
  for (std::size_t j = 0; j < a.motion.skeleton.joints.size(); ++j) {
    const std::string& name = a.motion.skeleton.joints[j].name;
    auto k = b.motion.skeleton.find(name);
    if (!k && mixamo) k = b.motion.skeleton.find(mixamo_name(name));
    if (!k) continue;
    ++out.joints;
    for (std::size_t f = 0; f < std::min(a.motion.frames, b.motion.frames); ++f) {
      const Vec3& p = (*pa)[f * na + j];
      const Vec3& q = (*pb)[f * nb + *k];
      const double dx = p.x * ua->cm_per_unit - q.x * ub->cm_per_unit;
      const double dy = p.y * ua->cm_per_unit - q.y * ub->cm_per_unit;
      const double dz = p.z * ua->cm_per_unit - q.z * ub->cm_per_unit;
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (d > out.max_cm) {
        out.worst_joint = name;
        out.worst_frame = f;
      }
      out.max_cm = std::max(out.max_cm, d);
    }
  }
  return out;
}

LoadedMotion must_load(const std::filesystem::path& p, const LoadOptions& o = {}) {
  auto m = load_motion(p, o);
  EXPECT_TRUE(m) << p << ": " << (m ? "" : m.error().located_message());
  return m ? std::move(*m) : LoadedMotion{};
}

// The shared exports: the BVH's frames and frame time; the GLB's positions within 0.1 mm. The
// shared FBX files were exported with Blender's default key simplification
// (bake_anim_simplify_factor 1.0), which drops keys and so moves joints up to about 1 cm from the
// BVH (measured: 0.548 cm for 02_01, 0.981 cm for 05_02, printed below); the unsimplified exports
// of BlenderAtTestTime match to 0.1 mm.
TEST(SceneBlender, SharedExportsGiveTheBvhsFramesAndPositions) {
  KEYPOSE_REQUIRE_FBX(dir);
  const std::filesystem::path cmu = *data_dir_opt / "cmu";
  struct Case {
    const char* scene;
    const char* bvh;
    bool mixamo;
    double max_cm;
  };
  for (const Case c :
       {Case{"02_01.fbx", "02_01.bvh", false, 0.6}, Case{"02_01.glb", "02_01.bvh", false, 0.01},
        Case{"02_01_mixamo_names.fbx", "02_01.bvh", true, 0.6}, Case{"05_02.fbx", "05_02.bvh", false, 1.0},
        Case{"05_02.glb", "05_02.bvh", false, 0.01}}) {
    SCOPED_TRACE(c.scene);
    const LoadedMotion bvh = must_load(cmu / c.bvh);
    const LoadedMotion scene = must_load(dir / c.scene);
    ASSERT_TRUE(scene.scene.has_value());
    EXPECT_EQ(scene.motion.frames, bvh.motion.frames);
    EXPECT_NEAR(scene.motion.frame_time, bvh.motion.frame_time, 1e-6);
    const Match m = compare_positions(bvh, scene, c.mixamo);
    EXPECT_EQ(m.joints, bvh.motion.skeleton.joints.size());
    EXPECT_LT(m.max_cm, c.max_cm) << "worst joint distance, cm";
    std::printf("%s: %zu frames, %zu joints matched, max %.3g cm from the BVH (%s, frame %zu)\n", c.scene,
                scene.motion.frames, m.joints, m.max_cm, m.worst_joint.c_str(), m.worst_frame);
    // The CMU skeleton is recognised, by its joint set or (Mixamo names) its height; the unit the
    // file declares (Blender: BVH units as metres) makes a 25 m figure, and the reason says so.
    const auto unit = resolve_unit(scene);
    ASSERT_TRUE(unit);
    EXPECT_NEAR(unit->cm_per_unit, kCmuUnitCm, 1e-12);
    EXPECT_EQ(unit->source, c.mixamo ? UnitSource::kRestHeight : UnitSource::kCmuStructure);
    EXPECT_NE(unit->reason.find("not a person's height"), std::string::npos) << unit->reason;
    EXPECT_EQ(scene.scene->declared_cm_per_unit, 100.0);
    EXPECT_EQ(scene.scene->declared_up, "+Y");
  }
}

ExtractOptions optimal_slerp() {
  ExtractOptions o;
  o.method = "optimal";
  o.budget = KeyBudget::max_error(2.0);
  o.reconstruct.interpolation = Interpolation::kSlerp;
  return o;
}

// Blender at test time (tests/blender/export_scene.py): the walk exported without key
// simplification, with CMU and with Mixamo names. Positions within 0.1 mm of the BVH at every
// frame; with slerp (which does not depend on the bones' rest axes) the optimal selection under a
// 2 cm bound gives the BVH's keys, as the shared GLB does.
TEST(SceneBlender, BlenderAtTestTimeMatchesTheBvh) {
  KEYPOSE_REQUIRE_FBX(dir);
  if (std::system("command -v blender >/dev/null 2>&1") != 0) GTEST_SKIP() << "no blender on PATH";
  const std::filesystem::path bvh_path = *data_dir_opt / "cmu" / "02_01.bvh";
  const std::filesystem::path out = test::scratch_dir("scene_blender");
  const std::string command = "blender -b --python '" + std::string(KEYPOSE_SOURCE_DIR) +
                              "/tests/blender/export_scene.py' -- '" + bvh_path.string() + "' '" +
                              out.string() + "' >'" + (out / "blender.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << test::slurp(out / "blender.log");
  const LoadedMotion bvh = must_load(bvh_path);
  auto bvh_keys = extract_keys(bvh, optimal_slerp());
  ASSERT_TRUE(bvh_keys) << bvh_keys.error().located_message();
  struct Case {
    std::filesystem::path file;
    bool mixamo;
  };
  for (const Case& c : {Case{out / "exact.fbx", false}, Case{out / "exact_mixamo_names.fbx", true},
                        Case{dir / "02_01.glb", false}}) {
    SCOPED_TRACE(c.file.string());
    const LoadedMotion scene = must_load(c.file);
    EXPECT_EQ(scene.motion.frames, bvh.motion.frames);
    const Match m = compare_positions(bvh, scene, c.mixamo);
    EXPECT_EQ(m.joints, bvh.motion.skeleton.joints.size());
    EXPECT_LT(m.max_cm, 0.01) << "worst joint distance, cm (" << m.worst_joint << ", frame " << m.worst_frame
                              << ")";
    std::printf("%s: max %.3g cm from the BVH\n", c.file.filename().c_str(), m.max_cm);
    auto keys = extract_keys(scene, optimal_slerp());
    ASSERT_TRUE(keys) << keys.error().located_message();
    EXPECT_EQ(keys->file_keys(), bvh_keys->file_keys());
    EXPECT_EQ(keys->first_frame, bvh_keys->first_frame);
  }
}

// keypose's own glTF read back: the "original" animation (every frame) gives the source motion
// within 0.01 mm; the "keys" animation (the first, read by default) the key poses at the key
// times when read at the source's frame rate.
TEST(SceneGltf, KeyposesOwnGltfReadsBack) {
  KEYPOSE_REQUIRE_DATA(data);
  const LoadedMotion bvh = must_load(data / "cmu" / "02_01.bvh");
  const std::vector<std::size_t> keys = {0, 40, 97, 180, 260, 343};
  GltfOptions g;
  g.include_original = true;
  ReconstructOptions slerp;
  slerp.interpolation = Interpolation::kSlerp;
  auto bytes = gltf_bytes(bvh.motion, keys, slerp, g, GltfContainer::kGlb);
  ASSERT_TRUE(bytes) << bytes.error().located_message();
  const std::span<const char> span(bytes->data(), bytes->size());

  SceneReadOptions original;
  original.animation = "original";
  auto back = parse_scene(span, SceneFormat::kGlb, "walk.glb", original);
  ASSERT_TRUE(back) << back.error().located_message();
  EXPECT_EQ(back->animations.size(), 2u);
  EXPECT_EQ(back->animation, 1u);
  LoadedMotion read;
  read.motion = back->motion;
  read.scene = *back;
  EXPECT_EQ(read.motion.frames, bvh.motion.frames);
  EXPECT_NEAR(read.motion.frame_time, bvh.motion.frame_time, 1e-6);
  const auto unit = resolve_unit(read);
  ASSERT_TRUE(unit);
  EXPECT_EQ(unit->source, UnitSource::kFileUnit) << unit->reason;
  const Match m = compare_positions(bvh, read);
  EXPECT_EQ(m.joints, bvh.motion.skeleton.joints.size());
  EXPECT_LT(m.max_cm, 0.001) << m.worst_joint << " frame " << m.worst_frame;

  SceneReadOptions key_options;
  key_options.fps = bvh.motion.fps();
  auto key_motion = parse_scene(span, SceneFormat::kGlb, "walk.glb", key_options);
  ASSERT_TRUE(key_motion) << key_motion.error().located_message();
  EXPECT_EQ(key_motion->animation, 0u);
  ASSERT_EQ(key_motion->motion.frames, keys.back() - keys.front() + 1);
  // Each key pose at its time: frame k - first key of what was read is the source's frame k.
  LoadedMotion kread;
  kread.motion = key_motion->motion;
  kread.scene = *key_motion;
  const auto pk = world_positions(kread.motion);
  const auto ps = world_positions(bvh.motion);
  ASSERT_TRUE(pk && ps);
  const std::size_t n = fk_point_count(bvh.motion.skeleton);
  double worst = 0;
  for (std::size_t k : keys)
    for (std::size_t j = 0; j < bvh.motion.skeleton.joints.size(); ++j) {
      const auto jk = kread.motion.skeleton.find(bvh.motion.skeleton.joints[j].name);
      ASSERT_TRUE(jk);
      const Vec3& a = (*ps)[k * n + j];
      const Vec3& b = (*pk)[(k - keys.front()) * fk_point_count(kread.motion.skeleton) + *jk];
      const double cm = 100.0 / kCmuUnitCm;  // metres in the glTF, CMU units in the BVH
      worst = std::max({worst, std::abs(a.x - b.x * cm), std::abs(a.y - b.y * cm), std::abs(a.z - b.z * cm)});
    }
  EXPECT_LT(worst * kCmuUnitCm, 0.001) << "cm";
}

}  // namespace
}  // namespace keypose
