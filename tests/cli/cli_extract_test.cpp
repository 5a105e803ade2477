// keypose extract and keypose similarity, run in-process: the same numbers as the library.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli/cli_support.h"
#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "test_support.h"

namespace keypose {
namespace {

namespace fs = std::filesystem;

TEST(CliExtract, JsonMatchesLibrary) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_01.bvh").string();
  auto r = test::run_cli({"extract", file, "--json", "--alpha", "0.9"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);

  auto loaded = load_motion(file);
  ASSERT_TRUE(loaded);
  ExtractOptions o;
  o.selector.cosine.alpha = 0.9;
  auto ex = extract_keys(loaded->motion, o);
  ASSERT_TRUE(ex);

  EXPECT_EQ(j["file"], file);
  EXPECT_EQ(j["frames_in_file"], 344);
  EXPECT_EQ(j["frames"], 343);
  EXPECT_EQ(j["skipped_frames"], nlohmann::json::array({0}));
  EXPECT_EQ(j["channels"], 96);
  EXPECT_EQ(j["feature_dims"], 69);
  EXPECT_EQ(j["feature_preset"], "cgspeed-motionbuilder");
  EXPECT_EQ(j["method"], "cosine");
  EXPECT_EQ(j["params"]["alpha"], 0.9);
  EXPECT_EQ(j["keys"].get<std::vector<std::size_t>>(), ex->file_keys());
  EXPECT_EQ(j["key_count"], ex->selection.keys.size());
  EXPECT_EQ(j["last_key_added"], ex->selection.last_key_added);
  EXPECT_DOUBLE_EQ(j["compression_ratio_pct"].get<double>(), ex->compression_ratio_pct());
  EXPECT_DOUBLE_EQ(j["error"]["paper_E"].get<double>(), ex->paper_E);
  EXPECT_DOUBLE_EQ(j["error"]["feature_E"].get<double>(), ex->feature_E);
  EXPECT_TRUE(j["timing_ms"].contains("total"));
}

// --angles adds the angular error of every rotating joint, equal to position_error's; without it
// the JSON has none of those fields.
TEST(CliExtract, AnglesPerJointMatchLibrary) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_01.bvh").string();
  auto plain = test::run_cli({"extract", file, "--json"});
  ASSERT_EQ(plain.code, 0) << plain.err;
  const auto p = nlohmann::json::parse(plain.out);
  EXPECT_FALSE(p["error"].contains("joint_angles"));
  EXPECT_FALSE(p["error"].contains("angle_mean_deg"));

  auto r = test::run_cli({"extract", file, "--json", "--angles"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  auto loaded = load_motion(file);
  ASSERT_TRUE(loaded);
  auto ex = extract_keys(loaded->motion);
  ASSERT_TRUE(ex);
  auto e = position_error(ex->analysed, ex->reconstructed);
  ASSERT_TRUE(e);
  const auto& joints = j["error"]["joint_angles"];
  ASSERT_EQ(joints.size(), 31u);  // every CMU joint has rotation channels
  double worst = 0.0;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    EXPECT_EQ(joints[k]["joint"], ex->analysed.skeleton.joints[k].name);
    EXPECT_DOUBLE_EQ(joints[k]["mean_deg"].get<double>(), e->joint_mean_deg[k]);
    EXPECT_DOUBLE_EQ(joints[k]["max_deg"].get<double>(), e->joint_max_deg[k]);
    EXPECT_LE(joints[k]["mean_deg"].get<double>(), joints[k]["max_deg"].get<double>());
    worst = std::max(worst, joints[k]["max_deg"].get<double>());
  }
  EXPECT_DOUBLE_EQ(j["error"]["angle_max_deg"].get<double>(), worst);
  EXPECT_DOUBLE_EQ(j["error"]["angle_mean_deg"].get<double>(), e->angle_mean_deg);
  EXPECT_GT(worst, 1.0);  // the walk's reconstruction is not exact
  // Keys are rebuilt exactly, so the root's error at a key frame is 0 and its mean is below max.
  EXPECT_LT(joints[0]["mean_deg"].get<double>(), joints[0]["max_deg"].get<double>());
  // The positions are unchanged by --angles.
  EXPECT_EQ(j["error"]["position_mean_cm"], p["error"]["position_mean_cm"]);

  auto text = test::run_cli({"extract", file, "--angles"});
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("angles:       mean "), std::string::npos) << text.out;
}

TEST(CliExtract, WalkSummaryAndOutputs) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto tmp = test::scratch_dir("cli_extract");
  const std::string file = (dir / "cmu/02_01.bvh").string();
  auto r = test::run_cli({"extract", file, "-o", (tmp / "r.json").string(), "--csv", (tmp / "k.csv").string(),
                          "--write-keys", (tmp / "k.bvh").string(), "--write-reconstruction",
                          (tmp / "rec.bvh").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("key frames:   20 (5.83 %"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames:       343 analysed of 344 in the file (skipped frame 0, T-pose)\n"),
            std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(test::slurp(tmp / "r.json"));
  // The summary's centimetres are the JSON's, rounded for print.
  EXPECT_NE(r.out.find(fmt::format(
                "position:     mean {:.3f} cm, max {:.3f} cm (frame {}, {})",
                j["error"]["position_mean_cm"].get<double>(), j["error"]["position_max_cm"].get<double>(),
                j["error"]["worst_frame"].get<std::size_t>(), j["error"]["worst_joint"].get<std::string>())),
            std::string::npos)
      << r.out;
  EXPECT_EQ(j["key_count"], 20);
  const std::string csv = test::slurp(tmp / "k.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "key,frame,time_s");
  EXPECT_NE(csv.find("\n1,22,"), std::string::npos);
  auto keys = load_motion(tmp / "k.bvh");
  ASSERT_TRUE(keys) << keys.error().located_message();
  EXPECT_EQ(keys->motion.frames, 20u);
  // The reconstruction in the file's frames: the skipped T-pose frame 0 as in the file, then the
  // 343 rebuilt frames; frame i is file frame i, so every key frame equals the file's frame.
  auto rec = load_motion(tmp / "rec.bvh");
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->motion.frames, 344u);
  auto original = load_motion(file);
  ASSERT_TRUE(original);
  auto same_frame = [&](std::size_t f) {
    const auto a = rec->motion.frame(f);
    const auto b = original->motion.frame(f);
    for (std::size_t c = 0; c < a.size(); ++c) {
      if (std::abs(a[c] - b[c]) > 1e-6) return false;  // the writer keeps 6 decimals; the file has 4
    }
    return true;
  };
  EXPECT_TRUE(same_frame(0));  // the T-pose
  for (std::size_t k : j["keys"].get<std::vector<std::size_t>>()) EXPECT_TRUE(same_frame(k)) << "key " << k;
  EXPECT_FALSE(same_frame(2));  // between keys 1 and 22: rebuilt, not copied
  ASSERT_EQ(j["keys"][0], 1);
}

// Two all-zero bind poses in front of the fixture motion: skipped by default and written back as
// they are, so --write-reconstruction has the file's 11 frames and frame i is file frame i; with
// --keep-tpose they are analysed and rebuilt like any frame. No ../shared/data needed.
TEST(CliExtract, ReconstructionKeepsTheFileFrameNumbering) {
  const auto tmp = test::scratch_dir("cli_extract_rec_frames");
  const fs::path fixture = fs::path(KEYPOSE_SOURCE_DIR) / "tests" / "fixtures" / "bvh" / "canonical.bvh";
  auto canonical = load_motion(fixture);
  ASSERT_TRUE(canonical);
  Motion padded = canonical->motion;
  const std::size_t c = padded.channels();
  padded.values.insert(padded.values.begin(), 2 * c, 0.0);
  padded.frames += 2;
  ASSERT_TRUE(write_bvh(padded, tmp / "padded.bvh"));

  auto r = test::run_cli({"extract", (tmp / "padded.bvh").string(), "--json", "--method", "uniform", "--keys",
                          "2", "--write-reconstruction", (tmp / "rec.bvh").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["first_frame"], 2);
  EXPECT_EQ(j["keys"], nlohmann::json::array({2, 10}));
  auto rec = load_motion(tmp / "rec.bvh");
  ASSERT_TRUE(rec) << rec.error().located_message();
  ASSERT_EQ(rec->motion.frames, 11u);
  for (std::size_t f = 0; f < 2; ++f)
    for (double v : rec->motion.frame(f)) EXPECT_EQ(v, 0.0) << "frame " << f;
  // Keys {2, 10} (file frames) rebuild the fixture's frames 0 and 8 exactly, and between them
  // Hips' Xposition, linear in the frame (2 per frame from 0), exactly too: file frame f holds
  // 2 (f - 2). Chest's Zrotation (a tent, channel 6) is interpolated as 0 between the keys.
  for (std::size_t f = 2; f < 11; ++f) {
    EXPECT_NEAR(rec->motion.frame(f)[0], 2.0 * static_cast<double>(f - 2), 1e-9) << "frame " << f;
    EXPECT_NEAR(rec->motion.frame(f)[6], 0.0, 1e-9) << "frame " << f;
  }

  r = test::run_cli({"extract", (tmp / "padded.bvh").string(), "--json", "--keep-tpose", "--method",
                     "uniform", "--keys", "2", "--write-reconstruction", (tmp / "kept.bvh").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["first_frame"], 0);
  auto kept = load_motion(tmp / "kept.bvh");
  ASSERT_TRUE(kept);
  ASSERT_EQ(kept->motion.frames, 11u);
  EXPECT_NE(kept->motion.frame(1)[0], 0.0);  // rebuilt between the keys 0 and 10, not the zero pose
}

// The counts among the params are JSON integers ("keys": 2, not 2.0); the others stay numbers as
// they were (alpha 0.95). In extract, its -o file, and compare's rows.
TEST(CliExtract, ParamsCountsAreIntegers) {
  const auto tmp = test::scratch_dir("cli_extract_params");
  const std::string fixture = std::string(KEYPOSE_SOURCE_DIR) + "/tests/fixtures/bvh/canonical.bvh";
  auto r = test::run_cli({"extract", fixture, "--json", "--method", "uniform", "--keys", "3", "--unit-cm",
                          "1", "-o", (tmp / "r.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"params\": {\n    \"keys\": 3\n  }"), std::string::npos) << r.out;
  EXPECT_NE(test::slurp(tmp / "r.json").find("\"keys\": 3\n"), std::string::npos);
  EXPECT_TRUE(nlohmann::json::parse(r.out)["params"]["keys"].is_number_integer());

  r = test::run_cli({"extract", fixture, "--json", "--keys", "3", "--unit-cm", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto params = nlohmann::json::parse(r.out)["params"];
  EXPECT_TRUE(params["requested_keys"].is_number_integer()) << params;
  EXPECT_EQ(params["requested_keys"], 3);
  EXPECT_TRUE(params["alpha"].is_number_float()) << params;

  r = test::run_cli({"extract", fixture, "--json", "--method", "qpso", "--keys", "3", "--iterations", "5",
                     "--unit-cm", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  params = nlohmann::json::parse(r.out)["params"];
  for (const char* count : {"keys", "seed", "swarm_size", "iterations"}) {
    EXPECT_TRUE(params[count].is_number_integer()) << count << " " << params;
  }
  EXPECT_EQ(params["iterations"], 5);
  EXPECT_TRUE(params["E"].is_number_float()) << params;

  r = test::run_cli(
      {"compare", fixture, "--json", "--keys", "3", "--methods", "uniform,optimal", "--unit-cm", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  // Held in a variable: a range-for over a member of a temporary reads freed memory before C++23's
  // lifetime extension (P2718, not in GCC 12).
  const nlohmann::json compared = nlohmann::json::parse(r.out);
  for (const auto& row : compared["methods"]) {
    EXPECT_TRUE(row["params"]["keys"].is_number_integer()) << row["params"];
    EXPECT_EQ(row["params"]["keys"], 3);
  }
}

TEST(CliExtract, Errors) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_01.bvh").string();
  auto bad_alpha = test::run_cli({"extract", file, "--alpha", "1"});
  EXPECT_EQ(bad_alpha.code, 1);
  EXPECT_EQ(bad_alpha.err.rfind("keypose: error:", 0), 0u) << bad_alpha.err;
  EXPECT_EQ(test::run_cli({"extract", file, "--method", "nope"}).code, 1);
  EXPECT_EQ(test::run_cli({"extract", file, "--keys", "5", "--ratio", "3"}).code, 1);
  EXPECT_EQ(test::run_cli({"extract", file, "-o", file}).code, 1);
  EXPECT_EQ(test::run_cli({"extract", file, "--exclude", "NoSuchJoint"}).code, 2);
  EXPECT_EQ(test::run_cli({"extract", (dir / "missing.bvh").string()}).code, 2);
  auto keys = test::run_cli({"extract", file, "--keys", "10", "--json"});
  ASSERT_EQ(keys.code, 0) << keys.err;
  EXPECT_EQ(nlohmann::json::parse(keys.out)["key_count"], 10);
}

TEST(CliSimilarity, MatrixMatchesLibrary) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_04.bvh").string();
  auto r = test::run_cli({"similarity", file, "--frames", "1,45,75,140", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], nlohmann::json::array({1, 45, 75, 140}));
  auto loaded = load_motion(file);
  ASSERT_TRUE(loaded);
  const std::vector<std::size_t> frames{1, 45, 75, 140};
  auto fm = extract_features(loaded->motion, frames);
  ASSERT_TRUE(fm);
  ASSERT_EQ(j["matrix"].size(), 4u);
  for (std::size_t a = 0; a < 4; ++a) {
    EXPECT_DOUBLE_EQ(j["matrix"][a][a].get<double>(), 1.0);
    for (std::size_t b = 0; b < 4; ++b) {
      EXPECT_DOUBLE_EQ(j["matrix"][a][b].get<double>(), cosine_similarity(fm->row(a), fm->row(b)).value());
      EXPECT_DOUBLE_EQ(j["matrix"][a][b].get<double>(), j["matrix"][b][a].get<double>());
    }
  }
  EXPECT_EQ(test::run_cli({"similarity", file, "--frames", "1,99999"}).code, 2);
  EXPECT_EQ(test::run_cli({"similarity", file, "--frames", "1,x"}).code, 1);
}

// --interp nlerp: the interpolation is named in the JSON and the text; glTF cannot hold it (its
// LINEAR samplers slerp), so --write-gltf with it is a usage error naming what glTF plays.
TEST(CliExtract, NlerpRunsAndHasNoGltfForm) {
  const auto tmp = test::scratch_dir("cli_extract_nlerp");
  const std::string fixture = std::string(KEYPOSE_SOURCE_DIR) + "/tests/fixtures/bvh/canonical.bvh";
  auto r = test::run_cli({"extract", fixture, "--json", "--method", "uniform", "--keys", "3", "--unit-cm",
                          "1", "--interp", "nlerp"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["error"]["interpolation"], "nlerp");
  const auto glb = tmp / "keys.glb";
  r = test::run_cli({"extract", fixture, "--interp", "nlerp", "--write-gltf", glb.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("glTF has no form for nlerp interpolation"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--interp slerp"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(glb));
}

}  // namespace
}  // namespace keypose
