// glTF writer (include/keypose/gltf.h) on hand-made motions, and --interp cubic
// (reconstruct.h): structure, units, times, samplers, refusals, atomic output, CLI exit codes.
// The real clients (validator, three.js, Blender) are in gltf_clients_test.cpp.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "keypose/gltf.h"
#include "keypose/io.h"
#include "keypose/kinematics.h"
#include "keypose/reconstruct.h"
#include "test_support.h"

namespace keypose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Root (6 channels) + 2 joints, 7 frames, with a smooth motion.
Motion small_motion() {
  Motion m = test::chain_skeleton(2);
  m.frames = 7;
  const std::size_t c = m.skeleton.channel_count();
  m.values.resize(m.frames * c);
  for (std::size_t f = 0; f < m.frames; ++f) {
    const double t = static_cast<double>(f);
    for (std::size_t d = 0; d < c; ++d)
      m.values[f * c + d] = 3.0 * std::sin(0.3 * t + static_cast<double>(d)) + 2.0 * t;
  }
  return m;
}

ReconstructOptions with(Interpolation i) {
  ReconstructOptions o;
  o.interpolation = i;
  return o;
}

json gltf_json(const Motion& m, const std::vector<std::size_t>& keys, Interpolation interp,
               GltfOptions g = {}) {
  auto bytes = gltf_bytes(m, keys, with(interp), g, GltfContainer::kGltf);
  EXPECT_TRUE(bytes.has_value()) << (bytes ? "" : bytes.error().message);
  return json::parse(*bytes);
}

// The float32 values of accessor a of a .gltf whose buffer is a base64 data URI.
std::vector<float> floats(const json& doc, std::size_t a) {
  const std::string uri = doc["buffers"][0]["uri"];
  const std::string b64 = uri.substr(uri.find(',') + 1);
  std::string bin;
  unsigned v = 0;
  int bits = 0;
  for (char ch : b64) {
    if (ch == '=') break;
    const char* p = std::strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/", ch);
    v = (v << 6) |
        static_cast<unsigned>(p - "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/");
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bin.push_back(static_cast<char>((v >> bits) & 0xFF));
    }
  }
  const json& acc = doc["accessors"][a];
  const json& view = doc["bufferViews"][acc["bufferView"].get<std::size_t>()];
  const std::size_t offset = view["byteOffset"];
  const std::size_t bytes = view["byteLength"];
  std::vector<float> out(bytes / 4);
  std::memcpy(out.data(), bin.data() + offset, bytes);
  return out;
}

TEST(Gltf, NodesAreTheJointsWithOffsetsInMetres) {
  const Motion m = small_motion();
  GltfOptions g;
  g.unit_cm = 2.0;  // 1 unit = 2 cm: a 10-unit bone is 0.2 m
  const json doc = gltf_json(m, {0, 3, 6}, Interpolation::kSlerp, g);
  ASSERT_EQ(doc["nodes"].size(), 4u);  // 3 joints + the mesh node
  EXPECT_EQ(doc["nodes"][0]["name"], "root");
  EXPECT_EQ(doc["nodes"][1]["name"], "j0");
  EXPECT_EQ(doc["nodes"][2]["name"], "j1");
  EXPECT_EQ(doc["nodes"][0]["children"], json::array({1}));
  EXPECT_EQ(doc["nodes"][1]["children"], json::array({2}));
  EXPECT_DOUBLE_EQ(doc["nodes"][1]["translation"][1].get<double>(), 0.2);
  EXPECT_EQ(doc["nodes"][3]["mesh"], 0);
  EXPECT_EQ(doc["nodes"][3]["skin"], 0);
  EXPECT_EQ(doc["skins"][0]["joints"], json::array({0, 1, 2}));
  EXPECT_EQ(doc["scenes"][0]["nodes"], json::array({0, 3}));
  // Inverse bind matrix of j1: translation by minus its rest position (0, 0.4, 0).
  const auto ibm = floats(doc, doc["skins"][0]["inverseBindMatrices"].get<std::size_t>());
  ASSERT_EQ(ibm.size(), 48u);
  EXPECT_FLOAT_EQ(ibm[32 + 13], -0.4f);
  EXPECT_FLOAT_EQ(ibm[32 + 15], 1.0f);
  // Boxes: root->j0, j0->j1, j1->end site: 3 boxes x 24 vertices.
  const auto& prim = doc["meshes"][0]["primitives"][0];
  EXPECT_EQ(doc["accessors"][prim["attributes"]["POSITION"].get<std::size_t>()]["count"], 72);
  EXPECT_EQ(doc["accessors"][prim["indices"].get<std::size_t>()]["count"], 108);
}

TEST(Gltf, UpRotationIsANodeAboveTheRootJoints) {
  const Motion m = small_motion();
  const std::vector<std::size_t> keys = {0, m.frames - 1};
  // The identity writes the scene as before: the root joint and the figure.
  const json plain = gltf_json(m, keys, Interpolation::kSlerp);
  EXPECT_EQ(plain["scenes"][0]["nodes"], json::array({0, m.skeleton.joints.size()}));
  EXPECT_EQ(plain["nodes"].size(), m.skeleton.joints.size() + 1);
  // A Z-up skeleton turned to +Y: -90 degrees about X on node "keypose_up", the root its child;
  // the joints' own translations and animation are those of the identity.
  GltfOptions g;
  const double h = std::sqrt(0.5);
  g.up_rotation = {h, -h, 0, 0};
  const json up = gltf_json(m, keys, Interpolation::kSlerp, g);
  const std::size_t nj = m.skeleton.joints.size();
  ASSERT_EQ(up["nodes"].size(), nj + 2);
  const json& node = up["nodes"][nj + 1];
  EXPECT_EQ(node["name"], "keypose_up");
  EXPECT_EQ(node["rotation"], json::array({-h, 0.0, 0.0, h}));
  EXPECT_EQ(node["children"], json::array({0}));
  EXPECT_EQ(up["scenes"][0]["nodes"], json::array({nj + 1, nj}));
  EXPECT_EQ(up["skins"][0]["skeleton"], 0);
  for (std::size_t j = 0; j < nj; ++j) EXPECT_EQ(up["nodes"][j], plain["nodes"][j]) << j;
  EXPECT_EQ(up["animations"], plain["animations"]);
}

TEST(Gltf, KeysPlayAtFileFrameTimesWithOneChannelPerAnimatedJoint) {
  const Motion m = small_motion();
  GltfOptions g;
  g.first_frame = 1;  // the motion's row 0 is file frame 1 (a skipped T-pose)
  const json doc = gltf_json(m, {1, 4, 7}, Interpolation::kSlerp, g);
  const json& anim = doc["animations"][0];
  EXPECT_EQ(anim["name"], "keys");
  // root: rotation + translation; j0, j1: rotation.
  ASSERT_EQ(anim["channels"].size(), 4u);
  EXPECT_EQ(anim["channels"][0]["target"]["path"], "rotation");
  EXPECT_EQ(anim["channels"][1]["target"]["path"], "translation");
  EXPECT_EQ(anim["samplers"][0]["interpolation"], "LINEAR");
  const auto times = floats(doc, anim["samplers"][0]["input"].get<std::size_t>());
  ASSERT_EQ(times.size(), 3u);
  EXPECT_FLOAT_EQ(times[0], static_cast<float>(1 * m.frame_time));
  EXPECT_FLOAT_EQ(times[2], static_cast<float>(7 * m.frame_time));
  // Rotation at the second key (row 3) is joint_rotation's quaternion, stored x, y, z, w.
  const auto rot = floats(doc, anim["samplers"][0]["output"].get<std::size_t>());
  const Quat q = joint_rotation(m.skeleton.joints[0], m.frame(3));
  const double s = (rot[7] * q.w > 0) ? 1.0 : -1.0;
  EXPECT_NEAR(rot[4], s * q.x, 1e-7);
  EXPECT_NEAR(rot[7], s * q.w, 1e-7);
  // Root translation in metres (CMU unit by default).
  const auto tr = floats(doc, anim["samplers"][1]["output"].get<std::size_t>());
  EXPECT_NEAR(tr[3], m.frame(3)[0] * (2.54 / 0.45) / 100, 1e-6);
  EXPECT_EQ(doc["animations"].size(), 1u);
}

TEST(Gltf, CubicWritesCubicsplineWithTangentsPerSecond) {
  const Motion m = small_motion();
  const json doc = gltf_json(m, {0, 3, 6}, Interpolation::kCubic);
  const json& anim = doc["animations"][0];
  EXPECT_EQ(anim["samplers"][1]["interpolation"], "CUBICSPLINE");
  const auto tr = floats(doc, anim["samplers"][1]["output"].get<std::size_t>());
  ASSERT_EQ(tr.size(), 3u * 3u * 3u);  // in-tangent, value, out-tangent per key
  const double unit_m = (2.54 / 0.45) / 100;
  // Key 1 (row 3): central difference of Xposition, per second.
  const double expect = channel_tangent(m, 0, 3).value() * unit_m / m.frame_time;
  EXPECT_NEAR(tr[9 + 0], expect, 1e-4 * std::abs(expect));
  EXPECT_NEAR(tr[9 + 6], expect, 1e-4 * std::abs(expect));
  EXPECT_NEAR(tr[9 + 3], m.frame(3)[0] * unit_m, 1e-6);
}

TEST(Gltf, OriginalMotionIsASecondAnimationWithEveryFrame) {
  const Motion m = small_motion();
  GltfOptions g;
  g.include_original = true;
  const json doc = gltf_json(m, {0, 6}, Interpolation::kCubic, g);
  ASSERT_EQ(doc["animations"].size(), 2u);
  EXPECT_EQ(doc["animations"][1]["name"], "original");
  EXPECT_EQ(doc["animations"][1]["samplers"][0]["interpolation"], "LINEAR");
  EXPECT_EQ(doc["accessors"][doc["animations"][1]["samplers"][0]["input"].get<std::size_t>()]["count"], 7);
}

TEST(Gltf, GlbHasHeaderJsonAndBinChunks) {
  const Motion m = small_motion();
  auto bytes =
      gltf_bytes(m, std::vector<std::size_t>{0, 6}, with(Interpolation::kSlerp), {}, GltfContainer::kGlb);
  ASSERT_TRUE(bytes.has_value());
  const std::string& b = *bytes;
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  EXPECT_EQ(b.substr(0, 4), "glTF");
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), b.size());
  const std::uint32_t json_len = u32(12);
  EXPECT_EQ(json_len % 4, 0u);
  EXPECT_EQ(b.substr(16, 4), "JSON");
  const json doc = json::parse(b.substr(20, json_len));
  EXPECT_FALSE(doc["buffers"][0].contains("uri"));
  EXPECT_EQ(b.substr(20 + json_len + 4, 4), std::string("BIN\0", 4));
  EXPECT_GE(u32(20 + json_len), doc["buffers"][0]["byteLength"].get<std::uint32_t>());
}

// The one rule of which interpolations glTF holds (gltf_form), and the one text of the refusal that
// gltf_bytes, the CLI and the report give (gltf_form_refusal).
TEST(Gltf, FormOfEveryInterpolation) {
  EXPECT_EQ(gltf_form(Interpolation::kSlerp).sampler, "LINEAR");
  EXPECT_EQ(gltf_form(Interpolation::kCubic).sampler, "CUBICSPLINE");
  EXPECT_EQ(gltf_form(Interpolation::kLinear).sampler, "");
  EXPECT_EQ(gltf_form(Interpolation::kNlerp).sampler, "");
  for (Interpolation i : kInterpolations) {
    EXPECT_EQ(gltf_form(i).why_none.empty(), !gltf_form(i).sampler.empty()) << interpolation_name(i);
    EXPECT_EQ(gltf_form_refusal(i).has_value(), gltf_form(i).sampler.empty()) << interpolation_name(i);
  }
  EXPECT_EQ(
      gltf_form_refusal(Interpolation::kLinear),
      "glTF has no form for linear interpolation (Euler angles lerped per channel: no glTF sampler plays "
      "that): choose slerp (LINEAR samplers) or cubic (CUBICSPLINE samplers), so that the error reported is "
      "the error of what plays");
  EXPECT_EQ(
      gltf_form_refusal(Interpolation::kNlerp, "--interp "),
      "glTF has no form for nlerp interpolation (quaternion components blended and normalised: glTF's "
      "LINEAR samplers play rotations by slerp, glTF 2.0 Appendix C): choose --interp slerp (LINEAR "
      "samplers) or --interp cubic (CUBICSPLINE samplers), so that the error reported is the error of what "
      "plays");
}

TEST(Gltf, RefusesWhatItCannotPlayOrPlace) {
  const Motion m = small_motion();
  const std::vector<std::size_t> keys{0, 3, 6};
  auto linear = gltf_bytes(m, keys, with(Interpolation::kLinear), {}, GltfContainer::kGlb);
  ASSERT_FALSE(linear.has_value());
  EXPECT_EQ(linear.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(linear.error().message, gltf_form_refusal(Interpolation::kLinear));
  EXPECT_EQ(linear.error().message.find("--interp"), std::string::npos)
      << "a library message names no CLI flag";
  // nlerp: glTF's LINEAR samplers slerp, which would play another motion between the keys.
  auto nlerp = gltf_bytes(m, keys, with(Interpolation::kNlerp), {}, GltfContainer::kGlb);
  ASSERT_FALSE(nlerp.has_value());
  EXPECT_EQ(nlerp.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(nlerp.error().message.find("LINEAR samplers play rotations by slerp"), std::string::npos)
      << nlerp.error().message;
  GltfOptions zero;
  zero.unit_cm = 0;
  EXPECT_FALSE(gltf_bytes(m, keys, with(Interpolation::kSlerp), zero, GltfContainer::kGlb).has_value());
  // Keys must span the motion and increase.
  EXPECT_FALSE(
      gltf_bytes(m, std::vector<std::size_t>{0, 3}, with(Interpolation::kSlerp), {}, GltfContainer::kGlb));
  EXPECT_FALSE(gltf_bytes(m, std::vector<std::size_t>{0, 3, 3, 6}, with(Interpolation::kSlerp), {},
                          GltfContainer::kGlb));
  EXPECT_FALSE(gltf_container_for("x.fbx").has_value());
  EXPECT_EQ(*gltf_container_for("X.GLB"), GltfContainer::kGlb);
}

TEST(Gltf, FailedWriteLeavesNoFile) {
  const fs::path dir = test::scratch_dir("gltf_write_fail");
  const fs::path out = dir / "missing" / "k.glb";
  auto r = write_gltf(small_motion(), std::vector<std::size_t>{0, 6}, with(Interpolation::kSlerp), {}, out);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_empty(dir));
}

// ---- --interp cubic ---------------------------------------------------------------------------

TEST(Cubic, KeysExactAndPositionsLinearInTimeReproduced) {
  Motion m = test::chain_skeleton(1);
  m.frames = 21;
  const std::size_t c = m.skeleton.channel_count();
  m.values.assign(m.frames * c, 0.0);
  for (std::size_t f = 0; f < m.frames; ++f) {
    m.values[f * c + 0] = 1.5 * static_cast<double>(f) - 4;              // Xposition linear in time
    m.values[f * c + 6] = 5.0 * std::sin(0.2 * static_cast<double>(f));  // j0 Zrotation
  }
  const std::vector<std::size_t> keys{0, 7, 20};
  const Motion r = reconstruct(m, keys, with(Interpolation::kCubic)).value();
  for (std::size_t k : keys)
    for (std::size_t d = 0; d < c; ++d) EXPECT_EQ(r.frame(k)[d], m.frame(k)[d]);
  // Central (and one-sided) differences of a linear channel are its slope: Hermite is exact.
  for (std::size_t f = 0; f < m.frames; ++f) EXPECT_NEAR(r.frame(f)[0], m.frame(f)[0], 1e-12) << f;
  // The rotation follows the sine closer than linear interpolation does.
  const Motion lin = reconstruct(m, keys, with(Interpolation::kSlerp)).value();
  double cubic_err = 0;
  double slerp_err = 0;
  for (std::size_t f = 0; f < m.frames; ++f) {
    cubic_err += std::abs(r.frame(f)[6] - m.frame(f)[6]);
    slerp_err += std::abs(lin.frame(f)[6] - m.frame(f)[6]);
  }
  EXPECT_LT(cubic_err, 0.25 * slerp_err);
}

TEST(Cubic, ASegmentDependsOnlyOnItsTwoKeys) {
  const Motion m = small_motion();
  const Motion a = reconstruct(m, std::vector<std::size_t>{0, 3, 6}, with(Interpolation::kCubic)).value();
  const Motion b = reconstruct(m, std::vector<std::size_t>{0, 3, 4, 6}, with(Interpolation::kCubic)).value();
  for (std::size_t f = 0; f <= 3; ++f)
    for (std::size_t d = 0; d < m.channels(); ++d) EXPECT_EQ(a.frame(f)[d], b.frame(f)[d]);
}

TEST(Cubic, TangentsAreCentralDifferencesOneSidedAtTheEnds) {
  const Motion m = small_motion();
  EXPECT_DOUBLE_EQ(channel_tangent(m, 2, 0).value(), m.frame(1)[2] - m.frame(0)[2]);
  EXPECT_DOUBLE_EQ(channel_tangent(m, 2, 3).value(), 0.5 * (m.frame(4)[2] - m.frame(2)[2]));
  EXPECT_DOUBLE_EQ(channel_tangent(m, 2, 6).value(), m.frame(6)[2] - m.frame(5)[2]);
  // hermite_rotation at the ends is the key rotation.
  const Quat q0 = joint_rotation(m.skeleton.joints[1], m.frame(0));
  const Quat q1 = joint_rotation(m.skeleton.joints[1], m.frame(6));
  const Quat m0 = rotation_tangent(m, m.skeleton.joints[1], 0).value();
  const Quat m1 = rotation_tangent(m, m.skeleton.joints[1], 6).value();
  const Quat start = hermite_rotation(q0, m0, q1, m1, 0.0, 6.0);
  EXPECT_NEAR(angle_between_deg(start, q0), 0.0, 1e-6);
  EXPECT_NEAR(angle_between_deg(hermite_rotation(q0, m0, q1, m1, 1.0, 6.0), q1), 0.0, 1e-6);
  EXPECT_EQ(parse_interpolation("cubic"), Interpolation::kCubic);
  EXPECT_STREQ(interpolation_name(Interpolation::kCubic), "cubic");
  EXPECT_FALSE(parse_interpolation("spline").has_value());
}

// ---- command line -----------------------------------------------------------------------------

}  // namespace
}  // namespace keypose
