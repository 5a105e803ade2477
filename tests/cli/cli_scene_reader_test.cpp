// FBX, glTF and Collada input (keypose/scene.h) against real producers: Blender 3.4's exports of
// shared CMU BVH files (../shared/fbx, its README.md), keypose's own glTF written back, and the
// assimp test models of Debian's assimp-testmodels.
// Its command-line cases, moved here from tests/io/scene_reader_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <zlib.h>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/gltf.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "keypose/scene.h"
#include "keypose/units.h"

#include "cli/cli_support.h"
#include "io/io_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::base64;
using test::parse_text;
using test::put;
using test::two_joint_gltf;

TEST(SceneGltf, InfoListsTheAnimationsAndAnimationPicksOne) {
  const auto dir = test::scratch_dir("scene_info");
  const auto path = dir / "two.gltf";
  std::ofstream(path) << two_joint_gltf({"walk", "run"});
  auto r = test::run_cli({"info", path.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("animation 0:  'walk' (0.200 s, 1 channels)  <- read (the first, by default"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("animation 1:  'run'"), std::string::npos) << r.out;
  r = test::run_cli({"info", path.string(), "--animation", "run", "--json"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"animation\": 1"), std::string::npos) << r.out;
  r = test::run_cli({"info", path.string(), "--animation", "7"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no animation '7'"), std::string::npos) << r.err;
}

// Damaged, truncated and hostile files: a located error and exit 2, never a crash or a hang.
TEST(SceneErrors, DamagedAndHostileFilesGiveLocatedErrors) {
  struct Case {
    std::string what;
    std::string bytes;
    SceneFormat format;
    ErrorCode code;
    std::string message;
  };
  const std::string fbx_magic("Kaydara FBX Binary  \0\x1a\0", 23);
  const auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  // A record "A" holding one compressed double array that claims 10^8 elements from 16 bytes.
  std::string bomb = fbx_magic + u32(7400);
  const std::string props = std::string("d") + u32(100'000'000) + u32(1) + u32(16) + std::string(16, 'x');
  bomb += u32(static_cast<std::uint32_t>(27 + 13 + 1 + props.size())) + u32(1) +
          u32(static_cast<std::uint32_t>(props.size())) + std::string("\x01") + "A" + props;
  // Records nested 300 deep (each holds the next).
  std::string deep;
  {
    // Build nested records with absolute end offsets: record i starts at 27 + 14 i.
    const int depth = 300;
    const std::size_t total =
        27 + static_cast<std::size_t>(depth) * 14 + static_cast<std::size_t>(depth) * 13;
    deep = fbx_magic + u32(7400);
    for (int i = 0; i < depth; ++i)
      deep += u32(static_cast<std::uint32_t>(total - static_cast<std::size_t>(i) * 13)) + u32(0) + u32(0) +
              "\x01" + "N";
    for (int i = 0; i < depth; ++i) deep += std::string(13, '\0');
  }
  const std::string gltf_head = R"({"asset":{"version":"2.0"},)";
  std::string nested_json =
      gltf_head + R"("extras":)" + std::string(5000, '[') + std::string(5000, ']') + "}";
  const std::string walk = two_joint_gltf({"walk"});
  std::string glb = "glTF" + u32(2) + u32(1000) + u32(4) + "JSON" + "{}  ";
  const std::vector<Case> cases = {
      {"empty", "", SceneFormat::kFbx, ErrorCode::kEmpty, "empty file"},
      {"truncated header", fbx_magic, SceneFormat::kFbx, ErrorCode::kSyntax,
       "at byte 23: truncated FBX header"},
      {"deflate bomb", bomb, SceneFormat::kFbx, ErrorCode::kLimit,
       "at byte 42: compressed array of 16 bytes claims"},
      {"deep records", deep, SceneFormat::kFbx, ErrorCode::kLimit, "records nest deeper than 256"},
      {"ascii braces", "; FBX 7.4.0\nA: {\n", SceneFormat::kFbx, ErrorCode::kUnbalanced,
       "file ends inside braces"},
      {"glb length", glb, SceneFormat::kGlb, ErrorCode::kSyntax, "at byte 8: GLB header says 1000 bytes"},
      {"json", gltf_head + "\"nodes\": [", SceneFormat::kGltf, ErrorCode::kSyntax, "not JSON"},
      {"json depth", nested_json, SceneFormat::kGltf, ErrorCode::kLimit, "JSON nests deeper than 64"},
      {"gltf 1", R"({"asset":{"version":"1.0"}})", SceneFormat::kGltf, ErrorCode::kSyntax, "only glTF 2.0"},
      {"node cycle", gltf_head + R"("nodes":[{"children":[1]},{"children":[0]}]})", SceneFormat::kGltf,
       ErrorCode::kSyntax, "is its own ancestor"},
      {"child range", gltf_head + R"("nodes":[{"children":[7]}]})", SceneFormat::kGltf, ErrorCode::kSyntax,
       "not a node index below 1"},
      {"accessor past view",
       gltf_head + R"("buffers":[{"byteLength":4,"uri":"data:,AAAA"}],)"
                   R"("bufferViews":[{"buffer":0,"byteLength":4}],)"
                   R"("accessors":[{"bufferView":0,"componentType":5126,"count":1000,"type":"VEC3"}]})",
       SceneFormat::kGltf, ErrorCode::kSyntax, "accessors[0] needs 12000 bytes of bufferViews[0]"},
      {"external buffer", gltf_head + R"("buffers":[{"byteLength":4,"uri":"/dev/zero"}]})",
       SceneFormat::kGltf, ErrorCode::kIo, "input from memory cannot open"},
      {"no animation", gltf_head + R"("nodes":[{"name":"a"}],"scenes":[{"nodes":[0]}],"scene":0})",
       SceneFormat::kGltf, ErrorCode::kEmpty, "no skeletal animation"},
      {"garbage", std::string(4096, '\x7f'), SceneFormat::kFbx, ErrorCode::kSyntax,
       "assimp cannot read it as fbx"},
      {"truncated glTF buffer", walk.substr(0, walk.find("base64,") + 12) + R"("}]})", SceneFormat::kGltf,
       ErrorCode::kSyntax, "exceeds its data URI's 3 bytes"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    auto r = parse_text(c.bytes, c.format);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, c.code) << r.error().located_message();
    EXPECT_EQ(r.error().file, "t");
    EXPECT_NE(r.error().message.find(c.message), std::string::npos) << r.error().message;
  }
  // From a file, through the CLI: exit 2 with the file named.
  const auto dir = test::scratch_dir("scene_errors");
  std::ofstream(dir / "bomb.fbx", std::ios::binary) << bomb;
  const auto r = test::run_cli({"info", (dir / "bomb.fbx").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bomb.fbx: at byte 42"), std::string::npos) << r.err;
  // An external buffer that is not a regular file is refused before assimp opens it.
  std::ofstream(dir / "zero.gltf") << gltf_head + R"("buffers":[{"byteLength":4,"uri":"/dev/zero"}]})";
  auto zero = read_scene(dir / "zero.gltf");
  ASSERT_FALSE(zero);
  EXPECT_NE(zero.error().message.find("is not a regular file"), std::string::npos) << zero.error().message;
}

// The .x guard's counts: each count that opens a data object is read as assimp's ReadInt reads it
// (-1 is 4294967295) and must fit in the bytes after it (two per number of each element); keys
// are bounded by max_frames, Frame objects by max_nodes. Located by line, exit 2 from the CLI.
TEST(SceneErrors, DirectXCountsBeyondTheFileAreRefused) {
  const std::string head = "xof 0303txt 0032\n";
  const std::string mesh = "Mesh m {\n3;\n0;0;0;,\n1;0;0;,\n0;1;0;;\n1;\n3;0,1,2;;\n";
  struct Case {
    const char* what;
    std::string body;
    std::uint32_t line;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"vertices", "Frame f {\nMesh m {\n-1;\n0;0;0;;\n}\n}\n", 4, "Mesh declares 4294967295 vertices"},
      {"faces", "Mesh m {\n3;\n0;0;0;,\n1;0;0;,\n0;1;0;;\n1000000;\n3;0,1,2;;\n}\n", 7,
       "Mesh declares 1000000 faces, but the"},
      {"face indices", "Mesh m {\n3;\n0;0;0;,\n1;0;0;,\n0;1;0;;\n1;\n99999;0,1,2;;\n}\n", 8,
       "Mesh declares 99999 indices in face 0"},
      {"normals", mesh + "MeshNormals {\n4000000000;\n0;0;1;;\n}\n}\n", 10,
       "MeshNormals declares 4000000000 normals"},
      {"texture coordinates", mesh + "MeshTextureCoords {\n77777;\n0;0;;\n}\n}\n", 10,
       "MeshTextureCoords declares 77777 texture coordinates"},
      {"vertex colours", mesh + "MeshVertexColors {\n-2;\n}\n}\n", 10,
       "MeshVertexColors declares 4294967294"},
      {"material indices", mesh + "MeshMaterialList {\n1;\n123456;\n0;;\n}\n}\n", 11,
       "MeshMaterialList declares 123456 face material indices"},
      {"skin weights", mesh + "SkinWeights {\n\"bone\";\n5000000;\n0;\n}\n}\n", 11,
       "SkinWeights declares 5000000 weights"},
      {"keys", "AnimationSet s {\nAnimation {\n{ f }\nAnimationKey {\n0;\n-1;\n1;4;1,0,0,0;;;\n}\n}\n}\n", 7,
       "AnimationKey declares 4294967295 keys"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    auto r = parse_text(head + c.body, SceneFormat::kDirectX);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::kLimit) << r.error().located_message();
    EXPECT_EQ(r.error().line, c.line) << r.error().located_message();
    EXPECT_NE(r.error().message.find(c.message), std::string::npos) << r.error().message;
  }
  // Counts that fit pass to assimp (which then finds no animation); one in a comment is no count.
  auto honest = parse_text(head + "# Mesh c {\n# -1;\n" + mesh + "}\n", SceneFormat::kDirectX);
  ASSERT_FALSE(honest);
  EXPECT_NE(honest.error().code, ErrorCode::kLimit) << honest.error().located_message();
  // Keys beyond max_frames, Frame objects beyond max_nodes.
  SceneReadOptions small;
  small.max_frames = 2;
  small.max_nodes = 2;
  auto keys = parse_text(head + "AnimationKey {\n0;\n3;\n1;4;1,0,0,0;;,\n2;4;1,0,0,0;;,\n3;4;1,0,0,0;;;\n}\n",
                         SceneFormat::kDirectX, small);
  ASSERT_FALSE(keys);
  EXPECT_EQ(keys.error().code, ErrorCode::kLimit);
  EXPECT_NE(keys.error().message.find("3 keys, more than 2 (SceneReadOptions::max_frames)"),
            std::string::npos)
      << keys.error().message;
  auto frames = parse_text(head + "Frame a {\nFrame b {\nFrame c {\n}\n}\n}\n", SceneFormat::kDirectX, small);
  ASSERT_FALSE(frames);
  EXPECT_EQ(frames.error().code, ErrorCode::kLimit);
  EXPECT_EQ(frames.error().line, 4u) << frames.error().located_message();
  EXPECT_NE(frames.error().message.find("more than 2 Frame objects"), std::string::npos)
      << frames.error().message;
  // From a file through the CLI: exit 2, the file and line named.
  const auto dir = test::scratch_dir("scene_x_counts");
  std::ofstream(dir / "vertices.x") << head + cases[0].body;
  const auto cli = test::run_cli({"info", (dir / "vertices.x").string()});
  EXPECT_EQ(cli.code, 2);
  EXPECT_NE(cli.err.find("vertices.x:4"), std::string::npos) << cli.err;
}

}  // namespace
}  // namespace keypose
