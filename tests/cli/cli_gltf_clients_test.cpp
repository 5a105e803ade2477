// keypose's glTF and BVH outputs opened by the programs users open them with: the Khronos glTF
// Validator, three.js (GLTFLoader + AnimationMixer, BVHLoader) under Node, and Blender 3.4.
// Each test writes every shared data file's outputs into a scratch folder, runs the client once
// over all of them (tests/gltf/check.mjs, tests/gltf/blender_check.py) and asserts its answers.
// Skips with "SKIP:" when node, tests/gltf/node_modules (scripts/setup.sh) or blender is absent.

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/cli_support.h"
#include "keypose/gltf.h"
#include "keypose/gltf_export.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kSanitized;

namespace fs = std::filesystem;
using nlohmann::json;

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

fs::path gltf_tools_dir() { return fs::path(KEYPOSE_SOURCE_DIR) / "tests" / "gltf"; }

// Under ASan/UBSan (scripts/sanitize.sh) the writer runs in gltf_test; the external clients
// check the same bytes in the Release suite, so the sanitizer suite spends no minutes on them.
#define KEYPOSE_SKIP_UNDER_SANITIZERS() \
  if (kSanitized) GTEST_SKIP() << "SKIP: the real clients run in the Release suite, not under sanitizers"

#define KEYPOSE_REQUIRE_NODE_CLIENTS()                                                            \
  KEYPOSE_SKIP_UNDER_SANITIZERS();                                                                \
  if (!have_program("node") || !fs::is_directory(gltf_tools_dir() / "node_modules" / "three") ||  \
      !fs::is_directory(gltf_tools_dir() / "node_modules" / "gltf-validator")) {                  \
    GTEST_SKIP() << "SKIP: node or tests/gltf/node_modules (three, gltf-validator) missing: run " \
                    "scripts/setup.sh";                                                           \
  }

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

void write_json(const fs::path& p, const json& j) {
  std::ofstream out(p);
  out << j.dump();
}

// Every motion file of the shared data (BVH, and AMC with its ASF), relative paths.
std::vector<std::string> data_motions(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& row : test::read_manifest(dir)) {
    if (row.file.ends_with(".bvh") || row.file.ends_with(".amc")) files.push_back(row.file);
  }
  return files;
}

// Extraction with a fixed key count (the paper's ~10 %, at least 3) so every file has segments.
Extraction extract(const Motion& motion, Interpolation interpolation) {
  ExtractOptions o;
  o.reconstruct.interpolation = interpolation;
  o.budget = KeyBudget::ratio(10.0);
  auto ex = extract_keys(motion, o);
  EXPECT_TRUE(ex.has_value()) << (ex ? "" : ex.error().located_message());
  return std::move(*ex);
}

// The options the CLI writes with (gltf_export: the skeleton's up axis turned to +Y), at the CMU
// unit.
GltfExport export_of(const Extraction& ex) {
  auto exported =
      gltf_export(ex.analysed, ex.file_keys(), ex.reconstruct.interpolation, kCmuUnitCm, ex.first_frame);
  EXPECT_TRUE(exported.has_value());
  return std::move(*exported);
}

// What keypose says plays: joint world positions of the rebuilt frames, metres, turned so that
// the up axis that `keypose render` draws with is +Y (to_drawing without facing turns).
std::vector<std::vector<Vec3>> rebuilt_positions(const Extraction& ex, UpAxis up) {
  up.turns = 0;
  std::vector<std::vector<Vec3>> out;
  for (std::size_t f = 0; f < ex.reconstructed.frames; ++f) {
    Pose pose = forward_kinematics(ex.reconstructed.skeleton, ex.reconstructed.frame(f)).value();
    for (Vec3& p : pose.joints)
      p = to_drawing(up, {p.x * kCmuUnitCm / 100, p.y * kCmuUnitCm / 100, p.z * kCmuUnitCm / 100});
    out.push_back(std::move(pose.joints));
  }
  return out;
}

// The first joint named *head* (any case), as the up rule's sign looks for it; -1 without one.
int head_joint(const Skeleton& sk) {
  for (std::size_t j = 0; j < sk.joints.size(); ++j) {
    std::string lower = sk.joints[j].name;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower.find("head") != std::string::npos) return static_cast<int>(j);
  }
  return -1;
}

bool all_three_axes(const Skeleton& sk) {
  for (const Joint& j : sk.joints) {
    std::size_t r = 0;
    for (ChannelType t : j.channels) r += is_rotation(t) ? 1 : 0;
    if (r != 0 && r != 3) return false;
  }
  return true;
}

json run_node_checks(const fs::path& dir, const json& jobs) {
  write_json(dir / "jobs.json", jobs);
  const std::string cmd = "cd '" + gltf_tools_dir().string() + "' && node check.mjs '" +
                          (dir / "jobs.json").string() + "' '" + (dir / "out.json").string() + "' > '" +
                          (dir / "node.log").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(dir / "node.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << text;
  if (rc != 0) return json::object();
  return read_json(dir / "out.json");
}

struct Written {
  std::string source;
  fs::path glb;
  Interpolation interpolation;
  fs::path expected;          // float64 x, y, z per joint per analysed frame, metres (rebuilt_positions)
  std::vector<double> times;  // of the analysed frames, seconds
  std::vector<std::string> joints;
  bool exact = true;  // every rotating joint has three axes (glTF plays what keypose rebuilds)
  int head = -1;      // the joint named *head*
  std::string up;     // the skeleton's up axis, turned to glTF's +Y
};

// The glTF of every shared data file with slerp (.glb) and cubic (.gltf), keys + original.
std::vector<Written> write_all(const fs::path& data, const fs::path& dir) {
  std::vector<Written> out;
  int n = 0;
  for (const std::string& file : data_motions(data)) {
    auto loaded = load_motion(data / file);
    EXPECT_TRUE(loaded.has_value()) << file;
    if (!loaded) continue;
    for (Interpolation interp : {Interpolation::kSlerp, Interpolation::kCubic}) {
      const Extraction ex = extract(loaded->motion, interp);
      Written w;
      w.source = file;
      w.interpolation = interp;
      w.glb = dir / (std::to_string(n++) + (interp == Interpolation::kSlerp ? ".glb" : ".gltf"));
      const GltfExport exported = export_of(ex);
      GltfOptions g = exported.options;
      g.include_original = true;
      auto ok = write_gltf(ex.analysed, ex.file_keys(), ex.reconstruct, g, w.glb);
      EXPECT_TRUE(ok.has_value()) << file << ": " << (ok ? "" : ok.error().located_message());
      w.expected = w.glb;
      w.expected.replace_extension(".f64");
      std::ofstream bin(w.expected, std::ios::binary);
      for (const auto& frame : rebuilt_positions(ex, exported.up.up)) {
        for (const Vec3& p : frame) {
          const double xyz[3] = {p.x, p.y, p.z};
          bin.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
        }
      }
      for (std::size_t f = 0; f < ex.analysed.frames; ++f)
        w.times.push_back(static_cast<double>(ex.file_frame(f)) * ex.analysed.frame_time);
      for (const Joint& j : ex.analysed.skeleton.joints) w.joints.push_back(j.name);
      w.exact = all_three_axes(ex.analysed.skeleton);
      w.head = head_joint(ex.analysed.skeleton);
      w.up = up_axis_name(exported.up.up);
      out.push_back(std::move(w));
    }
  }
  return out;
}

TEST(GltfClients, ValidatorAndThreeJsPlayWhatKeyposeRebuilds) {
  KEYPOSE_REQUIRE_DATA(data);
  KEYPOSE_REQUIRE_NODE_CLIENTS();
  const fs::path dir = test::scratch_dir("gltf_clients_three");
  const std::vector<Written> written = write_all(data, dir);
  ASSERT_GE(written.size(), 60u);
  json jobs = {{"validate", json::array()}, {"gltf", json::array()}, {"bvh", json::array()}};
  for (std::size_t i = 0; i < written.size(); ++i) {
    const Written& w = written[i];
    jobs["validate"].push_back(w.glb.string());
    jobs["gltf"].push_back({{"file", w.glb.string()},
                            {"animation", "keys"},
                            {"times", w.times},
                            {"joints", w.joints.size()},
                            {"head", w.head},
                            {"expected", w.expected.string()}});
  }
  const json result = run_node_checks(dir, jobs);
  ASSERT_EQ(result["validate"].size(), written.size());
  ASSERT_EQ(result["gltf"].size(), written.size());
  double worst_exact_m = 0;
  double worst_ratio = 0;
  double head_ratio_min = 1;
  for (std::size_t i = 0; i < written.size(); ++i) {
    const Written& w = written[i];
    const json& v = result["validate"][i];
    EXPECT_EQ(v["errors"].get<int>(), 0) << w.source << " " << v["messages"].dump(1);
    EXPECT_EQ(v["warnings"].get<int>(), 0) << w.source << " " << v["messages"].dump(1);
    const json& g = result["gltf"][i];
    EXPECT_EQ(g["samples"].get<std::size_t>(), w.times.size()) << w.source;
    const double worst = g["worst_m"].get<double>();
    const double ratio = g["worst_ratio"].get<double>();
    const std::string what = w.source + " " + interpolation_name(w.interpolation) +
                             " (worst at t = " + std::to_string(g["worst_time"].get<double>()) + " s, " +
                             w.joints[g["worst_joint"].get<std::size_t>()] + ")";
    // The figure stands in three.js: at the first key the head is well above the lowest joint (a
    // foot) along glTF's +Y, by most of the figure's largest extent along any axis (the root
    // joint left out: the Bandai files' stays at the origin while the body walks away). Lying on its
    // back (other/bvh_test1.bvh written unturned) it was 3 cm above the feet.
    ASSERT_GE(w.head, 0) << w.source;
    const double head_above = g["head_above_lowest_m"].get<double>();
    const double extent = g["extent_m"].get<double>();
    EXPECT_GT(head_above, 0.6 * extent) << w.source << " (up " << w.up << "): head " << head_above
                                        << " m above the lowest joint, figure " << extent << " m across";
    head_ratio_min = std::min(head_ratio_min, head_above / extent);
    if (w.exact) {
      // 0.01 mm plus what float32 times and positions allow (check.mjs float32Tolerance,
      // docs/formats.md): the playback differs from keypose by rounding only.
      EXPECT_LT(ratio, 1.0) << what << ": " << worst * 1000 << " mm";
      worst_exact_m = std::max(worst_exact_m, worst);
      worst_ratio = std::max(worst_ratio, ratio);
    } else {
      std::cout << "note: " << what << ", joints with one or two rotation axes, plays within " << worst * 1000
                << " mm\n";
    }
  }
  std::cout << "three.js: head above the lowest joint at the first key, at least " << head_ratio_min
            << " of the figure's largest extent\n";
  std::cout << "three.js vs keypose, joints with three rotation axes: worst " << worst_exact_m * 1000
            << " mm, worst / float32 tolerance " << worst_ratio << "\n";
}

TEST(GltfClients, ThreeJsBvhLoaderReadsEveryBvhKeyposeWrites) {
  KEYPOSE_REQUIRE_DATA(data);
  KEYPOSE_REQUIRE_NODE_CLIENTS();
  const fs::path dir = test::scratch_dir("gltf_clients_bvh");
  struct Expect {
    fs::path file;
    std::vector<std::string> joints;
    std::size_t frames;
    double frame_time;
  };
  std::vector<Expect> expects;
  int n = 0;
  for (const std::string& file : data_motions(data)) {
    const std::string base = (dir / std::to_string(n++)).string();
    auto loaded = load_motion(data / file);
    ASSERT_TRUE(loaded.has_value()) << file;
    const Motion& m = loaded->motion;
    std::vector<std::string> names;
    for (const Joint& j : m.skeleton.joints) names.push_back(j.name);
    auto run = test::run_cli({"convert", (data / file).string(), base + "_convert.bvh"});
    ASSERT_EQ(run.code, 0) << file << run.err;
    expects.push_back({base + "_convert.bvh", names, m.frames, m.frame_time});
    run = test::run_cli({"extract", (data / file).string(), "--ratio", "10", "--json", "--write-keys",
                         base + "_keys.bvh", "--write-reconstruction", base + "_rec.bvh"});
    ASSERT_EQ(run.code, 0) << file << run.err;
    const json j = json::parse(run.out);
    expects.push_back({base + "_keys.bvh", names, j["key_count"].get<std::size_t>(), m.frame_time});
    expects.push_back(
        {base + "_rec.bvh", names, j["frames_in_file"].get<std::size_t>(), m.frame_time});  // file frames
  }
  json jobs = {{"bvh", json::array()}};
  for (const Expect& e : expects) jobs["bvh"].push_back(e.file.string());
  const json result = run_node_checks(dir, jobs);
  ASSERT_EQ(result["bvh"].size(), expects.size());
  for (std::size_t i = 0; i < expects.size(); ++i) {
    const json& r = result["bvh"][i];
    EXPECT_EQ(r["joints"].get<std::vector<std::string>>(), expects[i].joints) << expects[i].file;
    EXPECT_EQ(r["frames"].get<std::size_t>(), expects[i].frames) << expects[i].file;
    // BVHLoader keeps times in float32; the frame time is their difference.
    EXPECT_NEAR(r["frame_time"].get<double>(), expects[i].frame_time, 1e-6) << expects[i].file;
  }
}

// Blender starts slowly (~10 s on an idle machine): one run for a sample of glTF files and every
// BVH keypose writes of a few files, so the test stays within a few minutes.
TEST(GltfClients, Blender34ImportsArmatureKeysAndPoses) {
  KEYPOSE_REQUIRE_DATA(data);
  KEYPOSE_SKIP_UNDER_SANITIZERS();
  if (!have_program("blender"))
    GTEST_SKIP() << "SKIP: blender missing (Debian blender 3.4: scripts/setup.sh)";
  const fs::path dir = test::scratch_dir("gltf_clients_blender");
  const std::vector<std::string> sample = {"cmu/02_01.bvh", "cmu-variants/daz/13_11.bvh", "cmu-asf/02_01.amc",
                                           "other/bvh_test1.bvh"};
  struct Case {
    std::string source;
    fs::path file;
    Interpolation interpolation;
    std::vector<double> key_times;
    std::vector<std::size_t> frames;  // analysed rows sampled
    std::vector<double> times;
    std::vector<std::vector<Vec3>> expected;
    std::vector<std::string> bones;
  };
  std::vector<Case> cases;
  json jobs = {{"gltf", json::array()}, {"bvh", json::array()}};
  struct BvhExpect {
    fs::path file;
    std::size_t joints, frames;
    double frame_time;
  };
  std::vector<BvhExpect> bvh;
  int n = 0;
  for (const std::string& file : sample) {
    auto loaded = load_motion(data / file);
    ASSERT_TRUE(loaded.has_value()) << file;
    for (Interpolation interp : {Interpolation::kSlerp, Interpolation::kCubic}) {
      const Extraction ex = extract(loaded->motion, interp);
      Case c;
      c.source = file;
      c.interpolation = interp;
      c.file = dir / (std::to_string(n++) + ".glb");
      const GltfExport exported = export_of(ex);
      ASSERT_TRUE(
          write_gltf(ex.analysed, ex.file_keys(), ex.reconstruct, exported.options, c.file).has_value());
      for (std::size_t k : ex.file_keys())
        c.key_times.push_back(static_cast<double>(k) * ex.analysed.frame_time);
      // Every key, and the frame halfway between the first two keys and between the last two.
      const auto& keys = ex.selection.keys;
      for (std::size_t k : keys) c.frames.push_back(k);
      c.frames.push_back((keys[0] + keys[1]) / 2);
      c.frames.push_back((keys[keys.size() - 2] + keys.back()) / 2);
      const auto all = rebuilt_positions(ex, exported.up.up);
      for (std::size_t f : c.frames) {
        c.times.push_back(static_cast<double>(ex.file_frame(f)) * ex.analysed.frame_time);
        c.expected.push_back(all[f]);
      }
      for (const Joint& j : ex.analysed.skeleton.joints) c.bones.push_back(j.name);
      jobs["gltf"].push_back({{"file", c.file.string()}, {"times", c.times}, {"bones", c.bones}});
      cases.push_back(std::move(c));
    }
    if (!file.ends_with(".bvh")) continue;
    const std::string base = (dir / std::to_string(n++)).string();
    const Motion& m = loaded->motion;
    ASSERT_EQ(test::run_cli({"convert", (data / file).string(), base + "_convert.bvh"}).code, 0);
    auto run = test::run_cli({"extract", (data / file).string(), "--ratio", "10", "--json", "--write-keys",
                              base + "_keys.bvh", "--write-reconstruction", base + "_rec.bvh"});
    ASSERT_EQ(run.code, 0) << run.err;
    const json j = json::parse(run.out);
    bvh.push_back({base + "_convert.bvh", m.skeleton.joints.size(), m.frames, m.frame_time});
    bvh.push_back(
        {base + "_keys.bvh", m.skeleton.joints.size(), j["key_count"].get<std::size_t>(), m.frame_time});
    bvh.push_back(
        {base + "_rec.bvh", m.skeleton.joints.size(), j["frames_in_file"].get<std::size_t>(), m.frame_time});
  }
  for (const BvhExpect& b : bvh) jobs["bvh"].push_back(b.file.string());
  write_json(dir / "jobs.json", jobs);
  const std::string cmd = "blender -b --factory-startup --python '" +
                          (gltf_tools_dir() / "blender_check.py").string() + "' -- '" +
                          (dir / "jobs.json").string() + "' '" + (dir / "out.json").string() + "' > '" +
                          (dir / "blender.log").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_EQ(rc, 0) << "see " << (dir / "blender.log");
  const json result = read_json(dir / "out.json");
  ASSERT_EQ(result["gltf"].size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const json& r = result["gltf"][i];
    const std::string what = c.source + " " + interpolation_name(c.interpolation);
    EXPECT_EQ(r["armatures"].get<int>(), 1) << what;
    EXPECT_EQ(r["bones"].get<std::vector<std::string>>().size(), c.bones.size()) << what;
    // Keyframes only at the key times (Blender frames = seconds x scene fps, 24 here).
    const double fps = r["fps"].get<double>();
    const auto frames = r["key_frames"].get<std::vector<double>>();
    ASSERT_EQ(frames.size(), c.key_times.size()) << what;
    for (std::size_t k = 0; k < frames.size(); ++k)
      EXPECT_NEAR(frames[k], c.key_times[k] * fps, 1e-3) << what;
    const json& pos = r["positions"];
    ASSERT_EQ(pos.size(), c.expected.size());
    double at_keys = 0;
    double between = 0;
    for (std::size_t f = 0; f < c.expected.size(); ++f) {
      double worst = 0;
      for (std::size_t j = 0; j < c.expected[f].size(); ++j) {
        const Vec3& e = c.expected[f][j];
        worst = std::max(worst, std::hypot(pos[f][j][0].get<double>() - e.x, pos[f][j][1].get<double>() - e.y,
                                           pos[f][j][2].get<double>() - e.z));
      }
      (f + 2 < c.expected.size() ? at_keys : between) =
          std::max(f + 2 < c.expected.size() ? at_keys : between, worst);
    }
    // At the keys Blender's pose is keypose's (float32 and Blender's bone-space round trip).
    EXPECT_LT(at_keys, 1e-5) << what;
    // Between keys Blender 3.4 blends quaternion components linearly (not slerp): measured at
    // most 0.024 mm at these two frames of these files, bounded at 0.1 mm (at every frame of
    // every shared file it is up to 46.7 mm: bench/blender_gltf_deviation.py, docs/formats.md). Its importer
    // drops CUBICSPLINE tangents (AUTO Bezier handles instead; io_scene_gltf2 "TODO manage tangent?"), so a
    // cubic file plays other in-betweens in Blender: printed, not bounded (docs/formats.md).
    if (c.interpolation == Interpolation::kSlerp) {
      EXPECT_LT(between, 1e-4) << what;
    }
    std::cout << what << ": Blender vs keypose at keys " << at_keys * 1000 << " mm, between keys "
              << between * 1000 << " mm\n";
  }
  ASSERT_EQ(result["bvh"].size(), bvh.size());
  for (std::size_t i = 0; i < bvh.size(); ++i) {
    const json& r = result["bvh"][i];
    EXPECT_EQ(r["bones"].size(), bvh[i].joints) << bvh[i].file;
    EXPECT_EQ(r["keyframes"].get<std::size_t>(), bvh[i].frames) << bvh[i].file;
    EXPECT_NEAR(r["frame_end"].get<double>() - r["frame_start"].get<double>() + 1,
                static_cast<double>(bvh[i].frames), 1e-9)
        << bvh[i].file;
    EXPECT_NEAR(r["frame_time"].get<double>(), bvh[i].frame_time, 1e-6) << bvh[i].file;
  }
}

}  // namespace
}  // namespace keypose
