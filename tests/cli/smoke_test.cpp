// Smoke suite on the committed fixtures (tests/fixtures, a few kilobytes, hand-written): runs the
// library and every CLI command on a fresh clone without ../shared/data, and asserts values known
// by construction.
//
// tests/fixtures/bvh/canonical.bvh is the motion of canonical_frame() below: 3 joints (Hips,
// Chest, Head with an End Site), 12 channels, 9 frames. Every channel is linear in the frame
// number except Chest's Zrotation, a tent 0, 5, ..., 20 (frame 4), ..., 0. So keys {0, 4, 8}
// rebuild it exactly (E = 0, no position error), and keys {0, 8} miss only the tent:
// E = (5² + 10² + 15² + 20² + 15² + 10² + 5²) / 9 = 1100 / 9, and only Head's joint moves off,
// by the chord 2 × 12 × sin(tent / 2) of its 12-unit bone turned by the tent about z.
// The other files of tests/fixtures/bvh spell the same motion with one quirk of the reader each
// (docs/formats.md, "What the reader accepts"); tests/fixtures/damaged holds files the readers
// must refuse at a stated place; tests/fixtures/asf_amc a two-bone ASF and a 5-frame AMC.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "cli/cli_support.h"
#include "keypose/bvh.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kFixtures;

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::size_t kFrames = 9;
constexpr std::size_t kChannels = 12;
constexpr std::array<double, kFrames> kTent = {0, 5, 10, 15, 20, 15, 10, 5, 0};

// Frame f of canonical.bvh in its channel order: Hips Xposition Yposition Zposition Zrotation
// Xrotation Yrotation, Chest Zrotation Xrotation Yrotation, Head Zrotation Xrotation Yrotation.
std::array<double, kChannels> canonical_frame(std::size_t f) {
  const double t = static_cast<double>(f);
  return {2 * t, 30, -1.5, 0, 0, 10, kTent[f], 0, 0, 0, 3 * t, 0};
}

// The paper's E of keys on the canonical motion, computed here from canonical_frame(): linear
// interpolation of every channel between neighbouring keys, mean over frames of the squared
// distance.
double expected_E(const std::vector<std::size_t>& keys) {
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    const auto a = canonical_frame(keys[k]);
    const auto b = canonical_frame(keys[k + 1]);
    for (std::size_t f = keys[k] + 1; f < keys[k + 1]; ++f) {
      const double w = static_cast<double>(f - keys[k]) / static_cast<double>(keys[k + 1] - keys[k]);
      const auto v = canonical_frame(f);
      for (std::size_t c = 0; c < kChannels; ++c) {
        const double d = v[c] - ((1 - w) * a[c] + w * b[c]);
        sum += d * d;
      }
    }
  }
  return sum / static_cast<double>(kFrames);
}

// Head's position error at frame f for keys {0, 8} (the tent rebuilt as 0), skeleton units.
double head_chord(std::size_t f) { return 2.0 * 12.0 * std::sin(kTent[f] / 2.0 * std::numbers::pi / 180.0); }

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

std::string fixture(const std::string& relative) { return (kFixtures / relative).string(); }

Motion read_ok(const std::string& relative) {
  auto m = read_bvh(kFixtures / relative);
  EXPECT_TRUE(m) << relative << ": " << (m ? "" : m.error().located_message());
  return m ? std::move(*m) : Motion{};
}

// The value of a joint's channel in frame f, by name, whatever the file's column order.
double channel_value(const Motion& m, std::size_t joint, ChannelType type, std::size_t f) {
  const Joint& j = m.skeleton.joints.at(joint);
  for (std::size_t c = 0; c < j.channels.size(); ++c) {
    if (j.channels[c] == type) return m.values.at(f * m.channels() + j.first_channel + c);
  }
  ADD_FAILURE() << "joint " << j.name << " has no channel " << channel_name(type);
  return std::nan("");
}

void expect_canonical(const Motion& m, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(m.skeleton.joints.size(), 3u);
  ASSERT_EQ(m.frames, kFrames);
  ASSERT_EQ(m.channels(), kChannels);
  EXPECT_EQ(m.skeleton.joints[0].parent, -1);
  EXPECT_EQ(m.skeleton.joints[1].parent, 0);
  EXPECT_EQ(m.skeleton.joints[2].parent, 1);
  EXPECT_EQ(m.skeleton.joints[1].offset, (Vec3{0, 10, 0}));
  EXPECT_EQ(m.skeleton.joints[2].offset, (Vec3{0, 12, 0}));
  ASSERT_EQ(m.skeleton.joints[2].end_sites.size(), 1u);
  EXPECT_EQ(m.skeleton.joints[2].end_sites[0], (Vec3{0, 3, 0}));
  using enum ChannelType;
  // canonical_frame()'s columns: the joint and channel of each.
  constexpr std::array<std::size_t, kChannels> kJoint = {0, 0, 0, 0, 0, 0, 1, 1, 1, 2, 2, 2};
  constexpr std::array<ChannelType, kChannels> kType = {kXposition, kYposition, kZposition, kZrotation,
                                                        kXrotation, kYrotation, kZrotation, kXrotation,
                                                        kYrotation, kZrotation, kXrotation, kYrotation};
  for (std::size_t f = 0; f < kFrames; ++f) {
    const auto want = canonical_frame(f);
    for (std::size_t c = 0; c < kChannels; ++c) {
      EXPECT_EQ(channel_value(m, kJoint[c], kType[c], f), want[c]) << "frame " << f << " column " << c;
    }
  }
}

// --- the library -------------------------------------------------------------------------

TEST(SmokeLibrary, CanonicalFixture) {
  const Motion m = read_ok("bvh/canonical.bvh");
  expect_canonical(m, "canonical.bvh");
  EXPECT_EQ(m.skeleton.joints[0].name, "Hips");
  EXPECT_EQ(m.skeleton.joints[1].name, "Chest");
  EXPECT_EQ(m.skeleton.joints[2].name, "Head");
  EXPECT_EQ(m.frame_time, 0.0083333);
  EXPECT_TRUE(m.warnings.empty());
}

TEST(SmokeLibrary, EveryQuirkReadsAsTheCanonicalMotion) {
  for (const char* file :
       {"bvh/crlf.bvh", "bvh/mixed_eol.bvh", "bvh/no_indent.bvh", "bvh/number_spellings.bvh",
        "bvh/rotation_first_root.bvh", "bvh/compact.bvh", "bvh/full_precision_frame_time.bvh",
        "bvh/surplus_frame.bvh", "bvh/names_and_end_sites.bvh"}) {
    const Motion m = read_ok(file);
    if (std::string(file) == "bvh/names_and_end_sites.bvh") {
      // Same motion; the names keep ':', '.' and spaces, and Head.Top has a second End Site.
      ASSERT_EQ(m.skeleton.joints.size(), 3u);
      EXPECT_EQ(m.skeleton.joints[1].name, "mixamorig:Spine 1.2");
      EXPECT_EQ(m.skeleton.joints[2].name, "Head.Top");
      ASSERT_EQ(m.skeleton.joints[2].end_sites.size(), 2u);
      EXPECT_EQ(m.skeleton.joints[2].end_sites[1], (Vec3{1, 2, 0}));
      Motion one_end = m;
      one_end.skeleton.joints[2].end_sites.pop_back();
      expect_canonical(one_end, file);
    } else {
      expect_canonical(m, file);
    }
  }
}

TEST(SmokeLibrary, QuirkDetails) {
  // The frame time at full precision is kept exactly; without a leading zero it reads as usual.
  EXPECT_EQ(read_ok("bvh/full_precision_frame_time.bvh").frame_time, 0.0417083750417);
  EXPECT_EQ(read_ok("bvh/no_indent.bvh").frame_time, 0.0083333);
  // "-0.0000" keeps the sign of zero.
  const Motion spelled = read_ok("bvh/number_spellings.bvh");
  EXPECT_TRUE(std::signbit(spelled.values[0]));  // frame 0, Hips Xposition: "-0.0000"
  // Rotation channels first: the file's column order is kept.
  const Motion rf = read_ok("bvh/rotation_first_root.bvh");
  ASSERT_EQ(rf.skeleton.joints[0].channels.size(), 6u);
  EXPECT_EQ(rf.skeleton.joints[0].channels[0], ChannelType::kZrotation);
  EXPECT_EQ(rf.skeleton.joints[0].channels[3], ChannelType::kXposition);
  // A whole surplus frame is ignored with a located warning.
  const Motion surplus = read_ok("bvh/surplus_frame.bvh");
  ASSERT_EQ(surplus.warnings.size(), 1u);
  EXPECT_EQ(surplus.warnings[0].code, ErrorCode::kFrameCount);
  EXPECT_EQ(surplus.warnings[0].line, 33u);  // the first value after the 9 frames
  EXPECT_EQ(surplus.warnings[0].column, 1u);
  BvhReadOptions strict;
  strict.allow_surplus_frames = false;
  auto refused = read_bvh(kFixtures / "bvh/surplus_frame.bvh", strict);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kFrameCount);
}

TEST(SmokeLibrary, DamagedFilesAreRefusedWhereTheyBreak) {
  auto truncated = read_bvh(kFixtures / "damaged/truncated.bvh");
  ASSERT_FALSE(truncated);
  EXPECT_EQ(truncated.error().code, ErrorCode::kFrameCount);
  EXPECT_EQ(truncated.error().line, 33u);  // at the end of the file
  EXPECT_EQ(truncated.error().column, 1u);
  EXPECT_NE(truncated.error().message.find("107 of 108 values"), std::string::npos)
      << truncated.error().message;

  auto bad = read_bvh(kFixtures / "damaged/bad_number.bvh");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kBadNumber);
  EXPECT_EQ(bad.error().line, 28u);  // frame 4: "8 30cm -1.5 ..."
  EXPECT_EQ(bad.error().column, 3u);
  EXPECT_NE(bad.error().message.find("\"30cm\""), std::string::npos) << bad.error().message;

  LoadOptions with_skeleton;
  with_skeleton.skeleton = kFixtures / "asf_amc/tiny.asf";
  auto unknown = load_motion(kFixtures / "damaged/unknown_bone.amc", with_skeleton);
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, ErrorCode::kMismatch);
  EXPECT_EQ(unknown.error().line, 14u);  // frame 3's bone line
  EXPECT_EQ(unknown.error().column, 1u);
}

// tiny.asf: root, chest and head bones with identity axes and dof in x, y, z order, so the
// Motion's channels are the AMC values themselves (docs/formats.md, "What the Motion holds").
TEST(SmokeLibrary, AsfAmcPair) {
  auto loaded = load_motion(kFixtures / "asf_amc/tiny_01.amc");
  ASSERT_TRUE(loaded) << loaded.error().located_message();
  EXPECT_EQ(loaded->skeleton_file.filename(), "tiny.asf");  // found beside the AMC
  EXPECT_TRUE(loaded->fps_defaulted);
  const Motion& m = loaded->motion;
  ASSERT_EQ(m.skeleton.joints.size(), 3u);
  EXPECT_EQ(m.skeleton.joints[0].name, "root");
  EXPECT_EQ(m.skeleton.joints[1].name, "chest");
  EXPECT_EQ(m.skeleton.joints[2].name, "head");
  EXPECT_EQ(m.skeleton.joints[1].offset, (Vec3{0, 0, 0}));   // children of the root sit at it
  EXPECT_EQ(m.skeleton.joints[2].offset, (Vec3{0, 10, 0}));  // chest: direction (0 1 0) x 10
  ASSERT_EQ(m.skeleton.joints[2].end_sites.size(), 1u);
  EXPECT_EQ(m.skeleton.joints[2].end_sites[0], (Vec3{0, 12, 0}));
  ASSERT_EQ(m.frames, 5u);
  ASSERT_EQ(m.channels(), 12u);
  EXPECT_DOUBLE_EQ(m.frame_time, 1.0 / 120.0);
  constexpr std::array<double, 5> kChestZ = {0, 10, 20, 10, 0};
  for (std::size_t f = 0; f < 5; ++f) {
    const double t = static_cast<double>(f);
    // root X Y Z position, Z Y X rotation; chest Z Y X; head Z Y X
    const std::array<double, 12> want = {2 * t, 30, -1.5, 0, 10, 0, kChestZ[f], 0, 0, 0, 0, 3 * t};
    for (std::size_t c = 0; c < 12; ++c)
      EXPECT_EQ(m.values[f * 12 + c], want[c]) << "frame " << f << " column " << c;
  }
}

TEST(SmokeLibrary, ExtractOnTheCanonicalMotion) {
  const Motion m = read_ok("bvh/canonical.bvh");
  auto ex = extract_keys(m);
  ASSERT_TRUE(ex) << ex.error().located_message();
  const auto& keys = ex->selection.keys;
  ASSERT_FALSE(keys.empty());
  EXPECT_EQ(keys.front(), 0u);
  EXPECT_EQ(keys.back(), kFrames - 1);
  EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
  EXPECT_NEAR(ex->paper_E, expected_E(keys), 1e-9);
}

TEST(SmokeLibrary, WriteReadBackIsExact) {
  const Motion m = read_ok("bvh/canonical.bvh");
  auto again = parse_bvh(format_bvh(m, {kBvhExactDecimals}).value(), "again.bvh");
  ASSERT_TRUE(again) << again.error().located_message();
  expect_canonical(*again, "format_bvh -> parse_bvh");
}

// --- the command line ----------------------------------------------------------------------

TEST(SmokeCli, InfoJson) {
  auto r = test::run_cli({"info", fixture("bvh/canonical.bvh"), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["format"], "bvh");
  EXPECT_EQ(j["frames"], 9);
  EXPECT_EQ(j["channels"], 12);
  EXPECT_EQ(j["joints"], 3);
  EXPECT_EQ(j["end_sites"], 1);
  EXPECT_EQ(j["joint_names"], json::array({"Hips", "Chest", "Head"}));
  EXPECT_EQ(j["frame_time"], 0.0083333);
  EXPECT_TRUE(j["tpose_frame"].is_null());
  EXPECT_EQ(j["warnings"], json::array());

  auto amc = test::run_cli({"info", fixture("asf_amc/tiny_01.amc"), "--json"});
  ASSERT_EQ(amc.code, 0) << amc.err;
  const auto a = json::parse(amc.out);
  EXPECT_EQ(a["frames"], 5);
  EXPECT_EQ(a["joints"], 3);
  EXPECT_EQ(a["fps"], 120.0);
  EXPECT_EQ(a["fps_defaulted"], true);
  EXPECT_EQ(a["joint_names"], json::array({"root", "chest", "head"}));
}

TEST(SmokeCli, InfoRefusesDamagedFilesWithTheirPlace) {
  auto r = test::run_cli({"info", fixture("damaged/bad_number.bvh")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad_number.bvh:28:3: malformed number \"30cm\""), std::string::npos) << r.err;
  auto t = test::run_cli({"info", fixture("damaged/truncated.bvh")});
  EXPECT_EQ(t.code, 2);
  EXPECT_NE(t.err.find("truncated.bvh:33:1: file ends after 107 of 108 values"), std::string::npos) << t.err;
}

TEST(SmokeCli, ExtractUniformKeysKnownByConstruction) {
  auto exact = test::run_cli({"extract", fixture("bvh/canonical.bvh"), "--method", "uniform", "--keys", "3",
                              "--unit-cm", "1", "--json"});
  ASSERT_EQ(exact.code, 0) << exact.err;
  const auto e = json::parse(exact.out);
  EXPECT_EQ(e["frames"], 9);
  EXPECT_EQ(e["skipped_frames"], json::array());
  EXPECT_EQ(e["keys"], json::array({0, 4, 8}));
  EXPECT_EQ(e["error"]["paper_E"], 0.0);
  EXPECT_EQ(e["error"]["position_max_cm"], 0.0);

  auto two = test::run_cli({"extract", fixture("bvh/canonical.bvh"), "--method", "uniform", "--keys", "2",
                            "--unit-cm", "1", "--json"});
  ASSERT_EQ(two.code, 0) << two.err;
  const auto t = json::parse(two.out);
  EXPECT_EQ(t["keys"], json::array({0, 8}));
  EXPECT_NEAR(t["error"]["paper_E"].get<double>(), 1100.0 / 9.0, 1e-9);
  EXPECT_NEAR(t["error"]["position_max_cm"].get<double>(), head_chord(4), 1e-9);
  EXPECT_EQ(t["error"]["worst"]["frame"], 4);
  EXPECT_EQ(t["error"]["worst"]["joint"], "Head");
  double chord_sum = 0.0;
  for (std::size_t f = 0; f < kFrames; ++f) chord_sum += head_chord(f);
  EXPECT_NEAR(t["error"]["position_mean_cm"].get<double>(), chord_sum / (3.0 * kFrames), 1e-9);
}

TEST(SmokeCli, ExtractCosineMatchesTheIndependentE) {
  auto r = test::run_cli({"extract", fixture("bvh/crlf.bvh"), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = json::parse(r.out);
  const auto keys = j["keys"].get<std::vector<std::size_t>>();
  ASSERT_GE(keys.size(), 2u);
  EXPECT_EQ(keys.back(), 8u);
  EXPECT_EQ(j["method"], "cosine");
  EXPECT_NEAR(j["error"]["paper_E"].get<double>(), expected_E(keys), 1e-9);
}

TEST(SmokeCli, CompareRowsAtThreeKeys) {
  auto r = test::run_cli({"compare", fixture("bvh/canonical.bvh"), "--keys", "3", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["keys"], 3);
  EXPECT_EQ(j["frames"], 9);
  ASSERT_GE(j["methods"].size(), 3u);
  bool saw_optimal = false;
  for (const auto& row : j["methods"]) {
    SCOPED_TRACE(row["method"].get<std::string>());
    const auto keys = row["keys"].get<std::vector<std::size_t>>();
    EXPECT_EQ(row["key_count"], keys.size());
    if (row["method"] != "cosine") {
      EXPECT_EQ(keys.size(), 3u);  // cosine may miss by one key
    }
    EXPECT_NEAR(row["paper_E"].get<double>(), expected_E(keys), 1e-9);
    if (row["method"] == "optimal" || row["method"] == "uniform") {
      EXPECT_EQ(keys, (std::vector<std::size_t>{0, 4, 8}));
      EXPECT_EQ(row["paper_E"], 0.0);
      saw_optimal = saw_optimal || row["method"] == "optimal";
    }
  }
  EXPECT_TRUE(saw_optimal);
}

TEST(SmokeCli, RenderDrawsOnePosePerKey) {
  const auto dir = test::scratch_dir("smoke_render");
  const auto svg = dir / "keys.svg";
  auto r = test::run_cli(
      {"render", fixture("bvh/canonical.bvh"), "-o", svg.string(), "--method", "uniform", "--keys", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = test::slurp(svg);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_EQ(count_of(text, "class=\"pose\""), 3u);
  for (const char* frame : {"data-frame=\"0\"", "data-frame=\"4\"", "data-frame=\"8\""})
    EXPECT_EQ(count_of(text, frame), 1u) << frame;
  EXPECT_NE(r.out.find("3 key poses"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(SmokeCli, ReportEmbedsTheExtraction) {
  const auto dir = test::scratch_dir("smoke_report");
  const auto html = dir / "report.html";
  auto r = test::run_cli(
      {"report", fixture("bvh/canonical.bvh"), "-o", html.string(), "--method", "uniform", "--keys", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = test::slurp(html);
  EXPECT_EQ(text.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(text.find("\"keys\":[0,4,8]"), std::string::npos);
  EXPECT_EQ(count_of(text, "<script src="), 0u);  // everything inline
  EXPECT_NE(r.out.find("3 key frames of 9 frames"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(SmokeCli, ConvertAmcToBvhAndBack) {
  const auto dir = test::scratch_dir("smoke_convert");
  const auto out = dir / "tiny.bvh";
  auto r = test::run_cli({"convert", fixture("asf_amc/tiny_01.amc"), out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("5 frames, 3 joints, 12 channels, 120 fps"), std::string::npos) << r.out;
  auto written = read_bvh(out);
  ASSERT_TRUE(written) << written.error().located_message();
  auto amc = load_motion(kFixtures / "asf_amc/tiny_01.amc");
  ASSERT_TRUE(amc);
  ASSERT_EQ(written->frames, 5u);
  ASSERT_EQ(written->values.size(), amc->motion.values.size());
  for (std::size_t i = 0; i < written->values.size(); ++i)
    EXPECT_NEAR(written->values[i], amc->motion.values[i], 5e-7);
  // An output that names the input is refused.
  auto self = test::run_cli({"convert", fixture("bvh/canonical.bvh"), fixture("bvh/canonical.bvh")});
  EXPECT_NE(self.code, 0);
  EXPECT_EQ(test::slurp(kFixtures / "bvh/canonical.bvh").size(), 623u);
  fs::remove_all(dir);
}

TEST(SmokeCli, BatchOverTheFixtures) {
  const auto dir = test::scratch_dir("smoke_batch");
  auto r = test::run_cli({"batch", (kFixtures / "bvh").string(), fixture("asf_amc/tiny_01.amc"), "-o",
                          (dir / "out").string(), "--jobs", "2", "--method", "uniform", "--keys", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = json::parse(test::slurp(dir / "out" / "summary.json"));
  EXPECT_EQ(summary["files"], 11);
  EXPECT_EQ(summary["ok"], 11);
  EXPECT_EQ(summary["failed"], 0);
  const auto canonical = json::parse(test::slurp(dir / "out" / "bvh" / "canonical.bvh.json"));
  EXPECT_EQ(canonical["keys"], json::array({0, 4, 8}));
  EXPECT_EQ(canonical["error"]["paper_E"], 0.0);
  const auto amc = json::parse(test::slurp(dir / "out" / "tiny_01.amc.json"));
  EXPECT_EQ(amc["frames"], 5);
  EXPECT_EQ(amc["keys"], json::array({0, 2, 4}));

  // The damaged files: each fails with its code, the run goes on and exits 2.
  auto bad = test::run_cli({"batch", (kFixtures / "damaged").string(), "-o", (dir / "bad").string(),
                            "--skeleton", fixture("asf_amc/tiny.asf")});
  EXPECT_EQ(bad.code, 2) << bad.err;
  const auto failed = json::parse(test::slurp(dir / "bad" / "summary.json"));
  EXPECT_EQ(failed["files"], 3);
  EXPECT_EQ(failed["failed"], 3);
  EXPECT_EQ(json::parse(test::slurp(dir / "bad" / "damaged" / "truncated.bvh.error.json"))["error_code"],
            "frame_count");
  EXPECT_EQ(json::parse(test::slurp(dir / "bad" / "damaged" / "bad_number.bvh.error.json"))["error_code"],
            "bad_number");
  EXPECT_EQ(json::parse(test::slurp(dir / "bad" / "damaged" / "unknown_bone.amc.error.json"))["error_code"],
            "mismatch");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace keypose
