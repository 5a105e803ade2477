// FBX, glTF and Collada input (keypose/scene.h) against real producers: Blender 3.4's exports of
// shared CMU BVH files (../shared/fbx, its README.md), keypose's own glTF written back, and the
// assimp test models of Debian's assimp-testmodels.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <assimp/cexport.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <zlib.h>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>

#include "io/io_support.h"
#include "io/scene_guard.h"
#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/gltf.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "keypose/scene.h"
#include "keypose/units.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::base64;
using test::parse_text;
using test::put;
using test::two_joint_gltf;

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

// What assimp 5.2.5 makes of CUBICSPLINE samplers (issue 28 asked to measure it): keypose's own
// cubic glTF of the walk (CUBICSPLINE rotations and root translation, with the tangents of
// reconstruct's cubic), read back on the source's frame grid. The motion read is the walk's keys
// blended as slerp rebuilds them (within 0.0001 cm): the key values are read and the tangents
// dropped; between keys it lies up to 1.98 cm from the cubic curve the file holds. The reader
// says so in a warning; the key poses at the key times are the source's.
TEST(SceneGltf, CubicSplineIsReadAtItsKeysAndSaidSo) {
  KEYPOSE_REQUIRE_DATA(data);
  const LoadedMotion file = must_load(data / "cmu" / "02_01.bvh");
  // The walk without its T-pose (frame 0), a key every 8 frames (0.067 s) and the last frame.
  auto walk = slice_frames(file.motion, 1, file.motion.frames - 1);
  ASSERT_TRUE(walk) << walk.error().located_message();
  LoadedMotion bvh;
  bvh.motion = std::move(*walk);
  std::vector<std::size_t> keys;
  for (std::size_t k = 0; k < bvh.motion.frames - 1; k += 8) keys.push_back(k);
  keys.push_back(bvh.motion.frames - 1);
  ReconstructOptions cubic;
  cubic.interpolation = Interpolation::kCubic;
  ReconstructOptions slerp;
  slerp.interpolation = Interpolation::kSlerp;
  auto bytes = gltf_bytes(bvh.motion, keys, cubic, GltfOptions{}, GltfContainer::kGlb);
  ASSERT_TRUE(bytes) << bytes.error().located_message();
  SceneReadOptions grid;
  grid.fps = bvh.motion.fps();
  auto back =
      parse_scene(std::span<const char>(bytes->data(), bytes->size()), SceneFormat::kGlb, "cubic.glb", grid);
  ASSERT_TRUE(back) << back.error().located_message();
  ASSERT_EQ(back->motion.frames, bvh.motion.frames);
  LoadedMotion read;
  read.motion = back->motion;
  read.scene = *back;
  auto as_cubic = reconstruct(bvh.motion, keys, cubic);
  auto as_slerp = reconstruct(bvh.motion, keys, slerp);
  ASSERT_TRUE(as_cubic && as_slerp);
  LoadedMotion hermite, blended;
  hermite.motion = std::move(*as_cubic);
  blended.motion = std::move(*as_slerp);
  const Match to_slerp = compare_positions(blended, read);
  const Match to_cubic = compare_positions(hermite, read);
  EXPECT_EQ(to_slerp.joints, bvh.motion.skeleton.joints.size());
  // Printed for docs/formats.md: the figures, and each curve's distance from the source.
  std::printf(
      "CUBICSPLINE read back: %.6f cm from the keys slerped, %.4f cm from the cubic curve (%s, frame %zu); "
      "the cubic curve %.4f cm from the source, the slerped keys %.4f cm\n",
      to_slerp.max_cm, to_cubic.max_cm, to_cubic.worst_joint.c_str(), to_cubic.worst_frame,
      compare_positions(bvh, hermite).max_cm, compare_positions(bvh, blended).max_cm);
  EXPECT_LT(to_slerp.max_cm, 0.001) << to_slerp.worst_joint << " frame " << to_slerp.worst_frame;
  EXPECT_GT(to_cubic.max_cm, 1.0);  // 1.98 cm
  const auto warned =
      std::find_if(back->motion.warnings.begin(), back->motion.warnings.end(), [](const Error& e) {
        return e.message.find("CUBICSPLINE samplers read without their tangents (assimp 5.2.5 drops them)") !=
               std::string::npos;
      });
  EXPECT_NE(warned, back->motion.warnings.end());
  // A LINEAR file carries no such warning.
  auto linear = gltf_bytes(bvh.motion, keys, slerp, GltfOptions{}, GltfContainer::kGlb);
  ASSERT_TRUE(linear);
  auto plain = parse_scene(std::span<const char>(linear->data(), linear->size()), SceneFormat::kGlb,
                           "slerp.glb", grid);
  ASSERT_TRUE(plain) << plain.error().located_message();
  for (const Error& e : plain->motion.warnings) EXPECT_EQ(e.message.find("CUBICSPLINE"), std::string::npos);
}

// ---- small scenes written here -----------------------------------------------------------------

TEST(SceneGltf, SeveralAnimationsTheFirstByDefaultOrByNameOrIndex) {
  const std::string gltf = two_joint_gltf({"walk", "run"});
  auto first = parse_text(gltf, SceneFormat::kGltf);
  ASSERT_TRUE(first) << first.error().located_message();
  ASSERT_EQ(first->animations.size(), 2u);
  EXPECT_EQ(first->animations[1].name, "run");
  EXPECT_NEAR(first->animations[0].duration_s, 0.2, 1e-6);
  EXPECT_EQ(first->animation, 0u);
  ASSERT_EQ(first->motion.frames, 3u);  // keys 0.1 s apart: 10 fps
  EXPECT_NEAR(first->motion.frame_time, 0.1, 1e-6);
  ASSERT_FALSE(first->motion.warnings.empty());
  EXPECT_NE(first->motion.warnings[0].message.find("read animation 0 'walk', the first"), std::string::npos);
  // The knee: ZYX channels (Z, Y, X), the X angle 0, 45, 90. The still hip above it is folded
  // into it, as an armature node is: the knee is the root, 0.5 m up.
  const Motion& m = first->motion;
  ASSERT_EQ(m.skeleton.joints.size(), 1u);
  EXPECT_EQ(m.skeleton.joints[0].name, "knee");
  EXPECT_NEAR(m.skeleton.joints[0].offset.y, 0.5, 1e-6);
  const std::size_t x = m.skeleton.joints[0].first_channel + 2;
  EXPECT_EQ(m.skeleton.joints[0].channels[2], ChannelType::kXrotation);
  EXPECT_NEAR(m.values[x], 0.0, 1e-4);
  EXPECT_NEAR(m.values[m.channels() + x], 45.0, 1e-4);
  EXPECT_NEAR(m.values[2 * m.channels() + x], 90.0, 1e-4);
  SceneReadOptions by_name;
  by_name.animation = "run";
  auto run = parse_text(gltf, SceneFormat::kGltf, by_name);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->animation, 1u);
  EXPECT_NEAR(run->motion.values[2 * m.channels() + x], 180.0, 1e-3);  // unwrapped, not -180
  SceneReadOptions by_index;
  by_index.animation = "1";
  ASSERT_TRUE(parse_text(gltf, SceneFormat::kGltf, by_index));
  EXPECT_EQ(parse_text(gltf, SceneFormat::kGltf, by_index)->animation, 1u);
  SceneReadOptions missing;
  missing.animation = "jump";
  auto none = parse_text(gltf, SceneFormat::kGltf, missing);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(none.error().message.find("0 'walk', 1 'run'"), std::string::npos) << none.error().message;
  // --fps chooses the grid: 0.2 s at 50 fps is 11 frames.
  SceneReadOptions fifty;
  fifty.fps = 50.0;
  auto dense = parse_text(gltf, SceneFormat::kGltf, fifty);
  ASSERT_TRUE(dense);
  EXPECT_EQ(dense->motion.frames, 11u);
  EXPECT_NEAR(dense->motion.values[5 * dense->motion.channels() + x], 45.0, 1e-3);  // t = 0.1 s
}

// ---- FBX rotation curves that assimp would split without end ----------------------------------

// A binary FBX 7.4 record with absolute offsets: name, properties (bytes), children (built at
// their offsets by `children`), and the null record that closes a child list.
std::string fbx_record(std::size_t at, const std::string& name, std::uint32_t property_count,
                       const std::string& properties,
                       const std::vector<std::function<std::string(std::size_t)>>& children = {}) {
  const auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  std::string body;
  const std::size_t children_at = at + 13 + name.size() + properties.size();
  for (const auto& child : children) body += child(children_at + body.size());
  if (!children.empty()) body += std::string(13, '\0');
  const std::size_t end = children_at + body.size();
  return u32(static_cast<std::uint32_t>(end)) + u32(property_count) +
         u32(static_cast<std::uint32_t>(properties.size())) + std::string(1, static_cast<char>(name.size())) +
         name + properties + body;
}

// An array property: type byte, length, encoding (1: zlib), stored bytes, data.
template <class T>
std::string fbx_array(char type, const std::vector<T>& values, bool compress) {
  const auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  std::string raw(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  std::string stored = raw;
  if (compress) {
    uLongf size = compressBound(static_cast<uLong>(raw.size()));
    stored.resize(size);
    EXPECT_EQ(::compress(reinterpret_cast<Bytef*>(stored.data()), &size,
                         reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size())),
              Z_OK);
    stored.resize(size);
  }
  return std::string(1, type) + u32(static_cast<std::uint32_t>(values.size())) + u32(compress ? 1 : 0) +
         u32(static_cast<std::uint32_t>(stored.size())) + stored;
}

// A file holding Objects { AnimationCurve { KeyTime, KeyValueFloat } }: only the checks before
// assimp see it, so it needs nothing else. With `targets`, the curve (id 1) is connected to a
// curve node (id 2) whose property connections to a model (id 3) name those properties.
std::string fbx_curve_file(const std::vector<std::int64_t>& times, const std::vector<float>& values,
                           bool compress, const std::vector<std::string>& targets = {}) {
  const auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const auto i64 = [](std::int64_t v) { return "L" + std::string(reinterpret_cast<const char*>(&v), 8); };
  const auto str = [&](const std::string& v) { return "S" + u32(static_cast<std::uint32_t>(v.size())) + v; };
  const std::string head = std::string("Kaydara FBX Binary  \0\x1a\0", 23) + u32(7400);
  const auto key_time = [&](std::size_t at) {
    return fbx_record(at, "KeyTime", 1, fbx_array('l', times, compress));
  };
  const auto key_value = [&](std::size_t at) {
    return fbx_record(at, "KeyValueFloat", 1, fbx_array('f', values, compress));
  };
  const bool connected = !targets.empty();
  const auto curve = [&](std::size_t at) {
    return fbx_record(at, "AnimationCurve", connected ? 3 : 0,
                      connected ? i64(1) + str("AnimCurve::") + str("") : "", {key_time, key_value});
  };
  std::string file = head + fbx_record(head.size(), "Objects", 0, "", {curve});
  if (connected) {
    std::vector<std::function<std::string(std::size_t)>> links = {
        [&](std::size_t at) { return fbx_record(at, "C", 4, str("OP") + i64(1) + i64(2) + str("d|X")); }};
    for (const std::string& target : targets)
      links.emplace_back([&, target](std::size_t at) {
        return fbx_record(at, "C", 4, str("OP") + i64(2) + i64(3) + str(target));
      });
    file += fbx_record(file.size(), "Connections", 0, "", links);
  }
  return file + std::string(13, '\0');
}

// `bytes` (a binary FBX) with the second key value of one curve set to 1e20: of the curve
// `index` of those whose KeyValueFloat holds uncompressed floats (the value lies in the bytes),
// in file order; empty when there are fewer.
std::string with_huge_key(std::string bytes, std::size_t index) {
  std::size_t record = 0;
  for (std::size_t i = 0; i <= index; ++i) {
    do {
      record = bytes.find("KeyValueFloatf", record == 0 && i == 0 ? 0 : record + 1);
      if (record == std::string::npos) return {};
    } while (bytes.compare(record + 14 + 4, 4, std::string(4, '\0')) != 0);
  }
  const float huge = 1e20f;
  bytes.replace(record + 14 + 12 + 4, 4, reinterpret_cast<const char*>(&huge), 4);
  return bytes;
}

// The first curve of a file whose hostile value (with_huge_key) the guard refuses. The curves
// before it are translation and scale curves, which assimp reads without splitting their jumps:
// they reach assimp and read (the guard checks only what can reach GetRotationKeyframeList).
std::size_t first_guarded_curve(const std::string& bytes, std::string_view name) {
  for (std::size_t i = 0;; ++i) {
    const std::string hostile = with_huge_key(bytes, i);
    if (hostile.empty()) return i;
    auto r = parse_scene(std::span<const char>(hostile.data(), hostile.size()), SceneFormat::kFbx, name);
    if (!r && r.error().code == ErrorCode::kLimit) return i;
    EXPECT_TRUE(r) << i << ": " << r.error().located_message();
  }
}

// assimp 5.2.5 inserts a rotation key every 179 degrees between two keys that differ by 180 or
// more (FBXConverter::GetRotationKeyframeList); CI's fuzzing found a Blender export whose one
// key value, changed to 1e20, made it allocate 3 GB, and a jump within one tick never ends. Such
// curves are refused before assimp reads them, compressed or not; ordinary jumps pass.
TEST(SceneErrors, FbxRotationJumpsAssimpWouldSplitWithoutEndAreRefused) {
  constexpr std::int64_t kFrame = 46'186'158'000 / 30;  // FBX ticks per frame at 30 fps
  struct Case {
    const char* what;
    std::vector<std::int64_t> times;
    std::vector<float> values;
    const char* message;  // empty: passes the checks (assimp then refuses the file as incomplete)
  };
  const std::vector<Case> cases = {
      {"huge value", {0, kFrame, 2 * kFrame}, {0.0f, 1e20f, 0.0f}, "assimp would insert keys without end"},
      {"too many steps", {0, 1'000'000'000'000}, {0.0f, 2e7f}, "assimp would add more than 100000 keys"},
      {"jump at one time", {0, 0}, {0.0f, 200.0f}, "while the key time does not increase"},
      {"jump within a tick", {0, 1}, {0.0f, 1000.0f}, "assimp would insert keys without end"},
      {"infinite value", {0, kFrame}, {0.0f, std::numeric_limits<float>::infinity()}, "has the value inf"},
      {"counts differ", {0, kFrame}, {0.0f}, "2 key times but 1 key values"},
      {"a turn and a half", {0, kFrame}, {0.0f, 540.0f}, ""},
  };
  SceneReadOptions options;
  options.max_frames = 100'000;
  for (const bool compress : {false, true}) {
    for (const Case& c : cases) {
      SCOPED_TRACE(std::string(c.what) + (compress ? ", compressed" : ""));
      auto r = parse_text(fbx_curve_file(c.times, c.values, compress), SceneFormat::kFbx, options);
      ASSERT_FALSE(r);
      if (c.message[0] == '\0') {
        EXPECT_EQ(r.error().message.find("animation curve"), std::string::npos) << r.error().message;
        continue;
      }
      EXPECT_EQ(r.error().code, ErrorCode::kLimit) << r.error().located_message();
      EXPECT_NE(r.error().message.find("animation curve: "), std::string::npos) << r.error().message;
      EXPECT_NE(r.error().message.find(c.message), std::string::npos) << r.error().message;
    }
  }
  // Only curves that may reach GetRotationKeyframeList are counted: a curve whose node targets
  // only translations and scales is left to assimp (which reads it without splitting its jumps);
  // under a rotation, any other property, or no node, it is refused.
  const std::vector<std::int64_t> tick{0, 1};
  const std::vector<float> jump{0.0f, 1000.0f};
  for (const auto& [targets, refused] :
       std::vector<std::pair<std::vector<std::string>, bool>>{{{"Lcl Translation"}, false},
                                                              {{"Lcl Scaling", "Lcl Translation"}, false},
                                                              {{"Lcl Rotation"}, true},
                                                              {{"Lcl Translation", "PreRotation"}, true},
                                                              {{"RotationPivot"}, true},
                                                              {{}, true}}) {
    SCOPED_TRACE(fmt::format("targets {}", fmt::join(targets, ", ")));
    auto r = parse_text(fbx_curve_file(tick, jump, true, targets), SceneFormat::kFbx, options);
    ASSERT_FALSE(r);  // the file has no model: assimp refuses what the guard lets through
    EXPECT_EQ(r.error().message.find("animation curve") != std::string::npos, refused) << r.error().message;
  }
  // ASCII FBX: the same count, located by line.
  const std::string ascii =
      "; FBX 7.4.0 project file\nObjects:  {\n\tAnimationCurve: 1, \"AnimCurve::\", \"\" {\n"
      "\t\tKeyTime: *2 {\n\t\t\ta: 0,0\n\t\t}\n\t\tKeyValueFloat: *2 {\n\t\t\ta: 0,+200\n\t\t}\n\t}\n}\n";
  auto text = parse_text(ascii, SceneFormat::kFbx, options);
  ASSERT_FALSE(text);
  EXPECT_EQ(text.error().code, ErrorCode::kLimit) << text.error().located_message();
  EXPECT_EQ(text.error().line, 3u) << text.error().located_message();
  EXPECT_NE(text.error().message.find("while the key time does not increase"), std::string::npos)
      << text.error().message;
  // The fuzzer's find itself: assimp-testmodels' huesitos.fbx (uncompressed arrays) with the second
  // key value of its first animation curve set to 1e20, read from a file with the default limits.
  const std::filesystem::path huesitos = "/usr/share/assimp/models/FBX/huesitos.fbx";
  if (!std::filesystem::is_regular_file(huesitos)) GTEST_SKIP() << "no assimp-testmodels";
  // Its first three curves are the first bone's translation (Lcl Translation), which assimp does
  // not split: the guard leaves them to assimp. The fourth is its rotation.
  const std::string original = test::slurp(huesitos);
  EXPECT_EQ(first_guarded_curve(original, "huesitos.fbx"), 3u);
  const std::string bytes = with_huge_key(original, 3);
  ASSERT_FALSE(bytes.empty());
  const auto dir = test::scratch_dir("scene_rotation_jump");
  std::ofstream(dir / "huesitos_1e20.fbx", std::ios::binary) << bytes;
  auto scene = read_scene(dir / "huesitos_1e20.fbx");
  ASSERT_FALSE(scene);
  EXPECT_EQ(scene.error().code, ErrorCode::kLimit);
  EXPECT_NE(scene.error().message.find("animation curve: keys 0 and 1 jump by 1e+20"), std::string::npos)
      << scene.error().located_message();
}

// CI's fuzzing found that assimp 5.2.5 frees memory twice on huesitos.fbx with one bone renamed
// to another's name ("Bone.003" to "Bone.002"): two Model objects of one name are refused, located
// at the second.
TEST(SceneErrors, FbxModelsOfOneNameAreRefused) {
  const std::filesystem::path huesitos = "/usr/share/assimp/models/FBX/huesitos.fbx";
  if (!std::filesystem::is_regular_file(huesitos)) GTEST_SKIP() << "no assimp-testmodels";
  std::string bytes = test::slurp(huesitos);
  const std::size_t bone = bytes.find(std::string("Bone.003\0\x01Model", 15));
  ASSERT_NE(bone, std::string::npos);
  bytes[bone + 7] = '2';
  auto r = parse_text(bytes, SceneFormat::kFbx);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kSyntax);
  EXPECT_NE(r.error().message.find(
                "at byte 38029: two skeleton Model objects are named 'Bone.002' (the first at byte 35481)"),
            std::string::npos)
      << r.error().message;
  EXPECT_TRUE(read_scene(huesitos)) << "the file itself reads";
}

// ---- names of rigs -------------------------------------------------------------------------------

// A flat rig: the first name is the root (positions and rotations), the others its children
// (rotations), two frames of zeros.
Motion flat_rig(const std::vector<std::string>& names) {
  Motion m;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Joint j;
    j.name = names[i];
    j.parent = i == 0 ? -1 : 0;
    j.offset = {0, i == 0 ? 0.0 : 1.0, 0};
    if (i == 0) j.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
    j.channels.insert(j.channels.end(),
                      {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation});
    j.first_channel = m.skeleton.channel_count();
    m.skeleton.joints.push_back(j);
  }
  m.frames = 2;
  m.frame_time = 1.0 / 30;
  m.values.assign(2 * m.skeleton.channel_count(), 0.0);
  return m;
}

TEST(SceneRigNames, MixamoNamedCmuWalkGetsTheCmuPreset) {
  KEYPOSE_REQUIRE_FBX(dir);
  const LoadedMotion walk = must_load(dir / "02_01_mixamo_names.fbx");
  auto fm = extract_features(walk.motion, std::vector<std::size_t>{0, 1});
  ASSERT_TRUE(fm) << fm.error().located_message();
  EXPECT_EQ(fm->preset, "cgspeed-motionbuilder");
  EXPECT_EQ(fm->dims, 69u);  // the paper's 69, as the BVH
  EXPECT_NE(std::find(fm->excluded_joints.begin(), fm->excluded_joints.end(), "mixamorig:LeftToeBase"),
            fm->excluded_joints.end());
}

TEST(SceneRigNames, MixamoAndRigifyFingersAndToesAreMinorJoints) {
  std::vector<std::string> mixamo = {"mixamorig:Hips", "mixamorig:Spine", "mixamorig:Head",
                                     "mixamorig:HeadTop_End"};
  std::vector<std::string> rigify = {"spine", "spine.006", "thigh.L", "thigh.R"};
  std::size_t mixamo_minor = 1;  // HeadTop_End
  for (const char* side : {"Left", "Right"}) {
    for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
      for (int k = 1; k <= 4; ++k) mixamo.push_back(fmt::format("mixamorig:{}Hand{}{}", side, finger, k));
    mixamo.push_back(fmt::format("mixamorig:{}ToeBase", side));
    mixamo.push_back(fmt::format("mixamorig:{}Arm", side));
    mixamo_minor += 21;
  }
  std::size_t rigify_minor = 0;
  for (const char* side : {"L", "R"}) {
    for (const char* finger : {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"})
      for (int k = 1; k <= 3; ++k) rigify.push_back(fmt::format("{}.0{}.{}", finger, k, side));
    rigify.push_back(fmt::format("toe.{}", side));
    rigify.push_back(fmt::format("palm.01.{}", side));
    rigify_minor += 17;
  }
  struct Case {
    std::vector<std::string> names;
    const char* preset;
    std::size_t minor;
  };
  for (const Case& c : {Case{mixamo, "mixamo", mixamo_minor}, Case{rigify, "blender-rigify", rigify_minor}}) {
    SCOPED_TRACE(c.preset);
    const Motion m = flat_rig(c.names);
    auto fm = extract_features(m, std::vector<std::size_t>{0, 1});
    ASSERT_TRUE(fm) << fm.error().located_message();
    EXPECT_EQ(fm->preset, c.preset);
    EXPECT_EQ(fm->excluded_joints.size(), c.minor);
    EXPECT_EQ(fm->dims, 3 * (c.names.size() - c.minor));  // rotations of the rest (root translation dropped)
  }
  // Without its toes a Mixamo rig is none of the presets: every joint stays.
  std::vector<std::string> no_toes;
  for (const auto& n : mixamo)
    if (n.find("ToeBase") == std::string::npos) no_toes.push_back(n);
  auto fm = extract_features(flat_rig(no_toes), std::vector<std::size_t>{0, 1});
  ASSERT_TRUE(fm);
  EXPECT_EQ(fm->preset, "none");
}

// read_scene reads an FBX file whole and takes parse_scene's path (src/io/scene_reader.cpp,
// import_fbx): the motion is the one parse_scene makes of the same bytes, to the bit, and a
// hostile file is refused with the same error.
TEST(SceneBlender, FbxReadFromItsFileEqualsItsBytesParsed) {
  KEYPOSE_REQUIRE_FBX(dir);
  const std::string bytes = test::slurp(dir / "02_01.fbx");
  ASSERT_GT(bytes.size(), 4096u);
  auto from_file = read_scene(dir / "02_01.fbx");
  auto from_bytes = parse_scene(std::span<const char>(bytes.data(), bytes.size()), SceneFormat::kFbx,
                                (dir / "02_01.fbx").string());
  ASSERT_TRUE(from_file && from_bytes);
  EXPECT_EQ(from_file->motion.values, from_bytes->motion.values);
  EXPECT_EQ(from_file->motion.skeleton.channel_count(), from_bytes->motion.skeleton.channel_count());
  EXPECT_EQ(from_file->declared_cm_per_unit, from_bytes->declared_cm_per_unit);
  // A key value of 1e20 in the first rotation curve (uncompressed arrays: the value lies in the
  // bytes; Blender writes each bone's translation curves, then its rotation's).
  const std::size_t rotation = first_guarded_curve(bytes, "02_01.fbx");
  EXPECT_EQ(rotation, 3u);
  const std::string hostile = with_huge_key(bytes, rotation);
  ASSERT_FALSE(hostile.empty());
  const auto scratch = test::scratch_dir("scene_guarded_read");
  std::ofstream(scratch / "hostile.fbx", std::ios::binary) << hostile;
  auto refused_file = read_scene(scratch / "hostile.fbx");
  auto refused_bytes = parse_scene(std::span<const char>(hostile.data(), hostile.size()), SceneFormat::kFbx,
                                   (scratch / "hostile.fbx").string());
  ASSERT_FALSE(refused_file);
  ASSERT_FALSE(refused_bytes);
  EXPECT_EQ(refused_file.error().located_message(), refused_bytes.error().located_message());
  EXPECT_EQ(refused_file.error().code, ErrorCode::kLimit);
}

// ---- The rule for a translation that moves -------------------------------------------------------

// 1e-5 x (1 + |first|) in some component: |first| = 5 gives 6e-5.
TEST(SceneChannels, TranslationMovesPastAHundredThousandthOfOnePlusItsLength) {
  const Vec3 first{3.0, 4.0, 0.0};
  EXPECT_FALSE(translation_moves(std::vector<Vec3>{}));
  EXPECT_FALSE(translation_moves(std::vector<Vec3>{first}));
  EXPECT_FALSE(translation_moves(std::vector<Vec3>{first, first, first}));
  // float32 jitter: 5.9e-5 in one component, then in all three, is still.
  EXPECT_FALSE(
      translation_moves(std::vector<Vec3>{first, {3.0 + 5.9e-5, 4.0, 0.0}, {3.0, 4.0 - 5.9e-5, 0.0}}));
  EXPECT_FALSE(translation_moves(std::vector<Vec3>{first, {3.0 - 5.9e-5, 4.0 + 5.9e-5, 5.9e-5}}));
  // 6.1e-5 in any component, at any frame, moves.
  EXPECT_TRUE(translation_moves(std::vector<Vec3>{first, first, {3.0, 4.0, -6.1e-5}}));
  EXPECT_TRUE(translation_moves(std::vector<Vec3>{first, {3.0 + 6.1e-5, 4.0, 0.0}, first}));
  // At the origin the bound is 1e-5.
  EXPECT_FALSE(translation_moves(std::vector<Vec3>{{}, {0.0, 0.9e-5, 0.0}}));
  EXPECT_TRUE(translation_moves(std::vector<Vec3>{{}, {0.0, 1.1e-5, 0.0}}));
}

// ---- Debian's assimp-testmodels -------------------------------------------------------------------

// The animated test models: keypose's joints are the bones `assimp info` reports (Bones:), plus
// animated nodes that skin nothing (animation_with_skeleton.fbx: its Armature, animated in
// scale, and one unskinned bone, which `assimp info` counts among its 15 Animation Channels);
// the frames cover the animation's duration at its frame rate.
TEST(SceneAssimpModels, JointAndFrameCountsAsAssimpInfoReports) {
  const std::filesystem::path models = "/usr/share/assimp/models";
  if (!std::filesystem::is_directory(models)) GTEST_SKIP() << "no assimp-testmodels";
  struct Case {
    const char* file;
    std::size_t joints;  // from `assimp info FILE`: Bones (or Animation Channels, see above)
    std::size_t frames;  // duration x fps + 1, keypose info
  };
  // X/anim_test.x: its 4 Animation Channels (pCylinder1, joint1, joint2, ikHandle1, siblings) and
  // the $dummy_root above them that assimp's .x importer adds, which they hang from (5 Nodes).
  for (const Case& c : {Case{"FBX/animation_with_skeleton.fbx", 15, 21}, Case{"FBX/huesitos.fbx", 9, 40},
                        Case{"glTF2/simple_skin/simple_skin.gltf", 2, 12}, Case{"X/anim_test.x", 5, 24}}) {
    SCOPED_TRACE(c.file);
    auto scene = read_scene(models / c.file);
    ASSERT_TRUE(scene) << scene.error().located_message();
    EXPECT_EQ(scene->motion.skeleton.joints.size(), c.joints);
    EXPECT_EQ(scene->motion.frames, c.frames);
    EXPECT_EQ(scene->animations.size(), 1u);
    const double duration = static_cast<double>(scene->motion.frames - 1) * scene->motion.frame_time;
    EXPECT_NEAR(duration, scene->animations[0].duration_s, 1e-6);
  }
  // DirectX .x: AnimTicksPerSecond 24 gives the grid; the format states no unit (0: the rule decides).
  auto x = read_scene(models / "X/anim_test.x");
  ASSERT_TRUE(x) << x.error().located_message();
  EXPECT_EQ(x->format, SceneFormat::kDirectX);
  EXPECT_EQ(x->motion.format, SourceFormat::kDirectX);
  EXPECT_NEAR(x->motion.frame_time, 1.0 / 24, 1e-12);
  EXPECT_EQ(x->declared_cm_per_unit, 0.0);
  EXPECT_EQ(x->motion.skeleton.joints[2].name, "joint1");
}

// The .x guard: text only, brace nesting bounded.
TEST(SceneErrors, DirectXBinaryCompressedAndDeepFilesAreRefused) {
  const std::filesystem::path models = "/usr/share/assimp/models/X";
  if (std::filesystem::is_directory(models)) {
    for (const char* file : {"test_cube_binary.x", "test_cube_compressed.x"}) {
      SCOPED_TRACE(file);
      auto r = read_scene(models / file);
      ASSERT_FALSE(r);
      EXPECT_EQ(r.error().code, ErrorCode::kSyntax);
      EXPECT_NE(r.error().message.find("only text .x files"), std::string::npos) << r.error().message;
    }
  }
  std::string deep = "xof 0303txt 0032\n";
  for (int i = 0; i < 300; ++i) deep += "Frame f {\n";
  auto r = parse_text(deep, SceneFormat::kDirectX);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kLimit);
  EXPECT_EQ(r.error().line, 258u) << r.error().located_message();  // the 257th brace; 256 levels pass
  // A `}` after a comment mark does not close (assimp skips it): the depth still counts.
  std::string hidden = "xof 0303txt 0032\n";
  for (int i = 0; i < 300; ++i) hidden += "Frame f { # }\n";
  auto h = parse_text(hidden, SceneFormat::kDirectX);
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().code, ErrorCode::kLimit);
  auto header = parse_text("xif 0303txt 0032\nFrame f {}\n", SceneFormat::kDirectX);
  ASSERT_FALSE(header);
  EXPECT_NE(header.error().message.find("not a DirectX .x file"), std::string::npos);
}

// ---- The FBX file assimp is handed (issue 28's speed) -------------------------------------------

// A binary FBX file reaches assimp with its compressed arrays inflated by the guard
// (detail::FbxForAssimp): the image is a binary FBX file without compressed arrays, written the
// same in pieces as whole, and assimp reads from it the motion it reads from the file. A damaged
// Adler-32 trailer is refused at the array. An ASCII FBX file with two Model objects of one name
// (assimp 5.2.5 frees memory twice on it, as on the binary one) is refused at the second's line.
TEST(SceneFbxImage, CompressedArraysReachAssimpInflatedAndDuplicateAsciiModelsAreRefused) {
  KEYPOSE_REQUIRE_FBX(dir);
  const std::string bytes = test::slurp(dir / "02_01.fbx");
  const std::span<const char> file(bytes.data(), bytes.size());
  auto image = detail::check_fbx_for_assimp(file, "02_01.fbx", {});
  ASSERT_TRUE(image) << image.error().located_message();
  // Blender compresses 140 of its arrays (70 KeyTime, 70 KeyValueFloat): 195 712 stored bytes
  // that inflate to 268 260 (the arrays headers of the file: their stored and declared sizes).
  EXPECT_EQ(image->size(), bytes.size() + 268'260 - 195'712);
  std::string whole(image->size(), '\0');
  image->write(std::span<char>(whole.data(), whole.size()));
  std::string pieces(image->size(), '\0');
  for (std::size_t at = 0; at < pieces.size(); at += 4093)
    image->write(std::span<char>(pieces.data() + at, std::min<std::size_t>(4093, pieces.size() - at)), at);
  EXPECT_TRUE(whole == pieces);
  auto again = detail::check_fbx_for_assimp(std::span<const char>(whole.data(), whole.size()), "image", {});
  ASSERT_TRUE(again) << again.error().located_message();
  EXPECT_EQ(again->size(), 0u) << "the image holds no compressed array";
  const auto scratch = test::scratch_dir("scene_fbx_image");
  std::ofstream(scratch / "image.fbx", std::ios::binary) << whole;
  auto from_file = read_scene(dir / "02_01.fbx");
  auto from_image = read_scene(scratch / "image.fbx");
  ASSERT_TRUE(from_file && from_image);
  EXPECT_EQ(from_file->motion.frames, 344u);
  EXPECT_EQ(from_file->motion.values, from_image->motion.values);

  // The first compressed array's Adler-32 trailer (its last four bytes) changed.
  const std::size_t key_time = bytes.find(std::string("\x07KeyTime", 8));
  ASSERT_NE(key_time, std::string::npos);
  std::size_t array = std::string::npos;
  for (std::size_t at = key_time; at + 13 < bytes.size();
       at = bytes.find(std::string("\x07KeyTime", 8), at + 1)) {
    if (at == std::string::npos) break;
    std::uint32_t encoding = 0;
    std::memcpy(&encoding, bytes.data() + at + 8 + 5, 4);
    if (bytes[at + 8] == 'l' && encoding == 1) {
      array = at + 8;
      break;
    }
  }
  ASSERT_NE(array, std::string::npos);
  std::uint32_t stored = 0;
  std::memcpy(&stored, bytes.data() + array + 9, 4);
  std::string damaged = bytes;
  damaged[array + 13 + stored - 1] = static_cast<char>(damaged[array + 13 + stored - 1] ^ 0x01);
  auto refused = parse_text(damaged, SceneFormat::kFbx);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kSyntax);
  EXPECT_NE(refused.error().message.find(
                fmt::format("at byte {}: compressed array does not inflate to its", array)),
            std::string::npos)
      << refused.error().message;

  // ASCII: huesitos.fbx as assimp's own ASCII FBX exporter writes it, then its bone "Bone.003"
  // renamed "Bone.002" (the binary test's change, FbxModelsOfOneNameAreRefused).
  const std::filesystem::path huesitos = "/usr/share/assimp/models/FBX/huesitos.fbx";
  if (!std::filesystem::is_regular_file(huesitos)) GTEST_SKIP() << "no assimp-testmodels";
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(huesitos.string(), 0);
  ASSERT_NE(scene, nullptr);
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene, "fbxa");
  ASSERT_NE(blob, nullptr) << exporter.GetErrorString();
  std::string ascii(static_cast<const char*>(blob->data), blob->size);
  ASSERT_TRUE(ascii.starts_with("; FBX"));
  auto honest = parse_text(ascii, SceneFormat::kFbx);
  ASSERT_TRUE(honest) << honest.error().located_message();
  auto binary = read_scene(huesitos);
  ASSERT_TRUE(binary);
  // The same skeleton (the exporter writes no frame rate, so the frame grids differ).
  ASSERT_EQ(honest->motion.skeleton.joints.size(), binary->motion.skeleton.joints.size());
  for (std::size_t j = 0; j < binary->motion.skeleton.joints.size(); ++j)
    EXPECT_EQ(honest->motion.skeleton.joints[j].name, binary->motion.skeleton.joints[j].name);
  const std::size_t second = ascii.find("\"Model::Bone.003\"");
  const std::size_t first = ascii.find("\"Model::Bone.002\"");
  ASSERT_NE(second, std::string::npos);
  ASSERT_NE(first, std::string::npos);
  ascii[second + 15] = '2';
  const auto line_of = [&](std::size_t at) {
    return static_cast<std::uint32_t>(
        1 + std::count(ascii.begin(), ascii.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  };
  auto duplicate = parse_text(ascii, SceneFormat::kFbx);
  ASSERT_FALSE(duplicate);
  EXPECT_EQ(duplicate.error().code, ErrorCode::kSyntax);
  EXPECT_EQ(duplicate.error().line, line_of(second)) << duplicate.error().located_message();
  EXPECT_NE(duplicate.error().message.find(fmt::format(
                "two skeleton Model objects are named 'Bone.002' (the first at line {})", line_of(first))),
            std::string::npos)
      << duplicate.error().message;
}

// A glTF number beyond a double (1e999) is the JSON parser's out_of_range, not its parse_error:
// refused as not JSON like any other malformed text, never an exception out of the reader (found
// by scene_fuzz).
TEST(SceneErrors, GltfNumberBeyondADoubleIsNotJson) {
  const std::string gltf = R"({"asset": {"version": "2.0"}, "nodes": [{"translation": [1e999, 0, 0]}]})";
  auto r = parse_text(gltf, SceneFormat::kGltf);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kSyntax) << r.error().located_message();
  EXPECT_NE(r.error().message.find("not JSON"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("number overflow"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace keypose
