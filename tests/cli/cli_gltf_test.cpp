// glTF writer (include/keypose/gltf.h) on hand-made motions, and --interp cubic
// (reconstruct.h): structure, units, times, samplers, refusals, atomic output, CLI exit codes.
// The real clients (validator, three.js, Blender) are in gltf_clients_test.cpp.
// Its command-line cases, moved here from tests/io/gltf_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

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

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(Cubic, ExactSelectorsAndBudgetsTakeIt) {
  KEYPOSE_REQUIRE_DATA(data);
  const std::string run = (data / "cmu/02_03.bvh").string();
  // optimal --objective position judges segments with the cubic rebuild: its optimum is the error
  // of the keys it returns, and no worse than uniform keys rebuilt the same way.
  auto r = test::run_cli({"extract", run, "--method", "optimal", "--objective", "position", "--interp",
                          "cubic", "--keys", "12", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json opt = json::parse(r.out);
  EXPECT_EQ(opt["error"]["interpolation"], "cubic");
  const double optimum = opt["params"]["position_mean_cm"].get<double>();
  EXPECT_NEAR(optimum, opt["error"]["position_mean_cm"].get<double>(), 1e-9 * optimum);
  r = test::run_cli({"extract", run, "--method", "uniform", "--interp", "cubic", "--keys", "12", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LE(optimum, json::parse(r.out)["error"]["position_mean_cm"].get<double>());
  // --max-error with cubic keeps every joint within the budget.
  r = test::run_cli({"extract", run, "--interp", "cubic", "--max-error", "2", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LE(json::parse(r.out)["error"]["position_max_cm"].get<double>(), 2.0);
}

TEST(GltfCli, ExtractWritesGltfAndRefusesLinearAndZeroUnit) {
  KEYPOSE_REQUIRE_DATA(data);
  const fs::path dir = test::scratch_dir("gltf_cli");
  const std::string walk = (data / "cmu/02_01.bvh").string();
  auto r = test::run_cli(
      {"extract", walk, "--interp", "slerp", "--write-gltf", (dir / "k.glb").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  // The export's record: the CMU walk is +Y up (nothing turned); Blender's slerp warning, also
  // on standard error.
  EXPECT_EQ(j["gltf"]["up"], "+Y");
  EXPECT_EQ(j["gltf"]["up_rotation"], json::array({0.0, 0.0, 0.0, 1.0}));
  ASSERT_EQ(j["gltf"]["warnings"].size(), 1u);
  EXPECT_NE(j["gltf"]["warnings"][0].get<std::string>().find("Blender 3.4 blends quaternion components"),
            std::string::npos);
  EXPECT_NE(r.err.find("keypose: warning: " + (dir / "k.glb").string() + ": Blender 3.4 blends"),
            std::string::npos)
      << r.err;
  auto bytes = read_file(dir / "k.glb");
  ASSERT_TRUE(bytes.has_value());
  const std::uint32_t json_len = static_cast<unsigned char>((*bytes)[12]) |
                                 (static_cast<unsigned char>((*bytes)[13]) << 8) |
                                 (static_cast<unsigned char>((*bytes)[14]) << 16);
  const json doc = json::parse(bytes->substr(20, json_len));
  EXPECT_EQ(doc["accessors"][doc["animations"][0]["samplers"][0]["input"].get<std::size_t>()]["count"],
            j["key_count"]);
  // The paper's linear has no glTF form: a usage error naming slerp, and nothing written.
  r = test::run_cli({"extract", walk, "--write-gltf", (dir / "lin.glb").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--interp slerp"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "lin.glb"));
  r = test::run_cli(
      {"extract", walk, "--interp", "cubic", "--unit-cm", "0", "--write-gltf", (dir / "u.glb").string()});
  EXPECT_EQ(r.code, 1);
  r = test::run_cli({"extract", walk, "--interp", "cubic", "--write-gltf", (dir / "k.fbx").string()});
  EXPECT_EQ(r.code, 1);
  // An output that cannot be written: exit 3, no partial file.
  r = test::run_cli({"extract", walk, "--interp", "cubic", "--write-gltf", (dir / "no" / "k.gltf").string()});
  EXPECT_EQ(r.code, 3);
  EXPECT_FALSE(fs::exists(dir / "no"));
  // --gltf-original adds the second animation.
  r = test::run_cli(
      {"extract", walk, "--interp", "cubic", "--write-gltf", (dir / "o.gltf").string(), "--gltf-original"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("drops the CUBICSPLINE tangents"), std::string::npos) << r.err;
  auto text = read_file(dir / "o.gltf");
  ASSERT_TRUE(text.has_value());
  EXPECT_EQ(json::parse(*text)["animations"].size(), 2u);
  // A Z-up file (render: "up +Z (auto)") is turned to glTF's +Y, and the JSON says so.
  r = test::run_cli({"extract", (data / "other/bvh_test1.bvh").string(), "--interp", "slerp", "--write-gltf",
                     (dir / "z.gltf").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json z = json::parse(r.out)["gltf"];
  EXPECT_EQ(z["up"], "+Z");
  EXPECT_EQ(z["up_source"], "auto");
  EXPECT_NEAR(z["up_rotation"][0].get<double>(), -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(z["up_rotation"][3].get<double>(), std::sqrt(0.5), 1e-12);
  text = read_file(dir / "z.gltf");
  ASSERT_TRUE(text.has_value());
  const json zdoc = json::parse(*text);
  EXPECT_EQ(zdoc["nodes"][zdoc["scenes"][0]["nodes"][0].get<std::size_t>()]["name"], "keypose_up");
  // Without --write-gltf there is no record.
  r = test::run_cli({"extract", walk, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(json::parse(r.out).contains("gltf"));
}

TEST(GltfCli, ConvertAndBatchWriteGltf) {
  KEYPOSE_REQUIRE_DATA(data);
  const fs::path dir = test::scratch_dir("gltf_cli_convert");
  const std::string walk = (data / "cmu/02_01.bvh").string();
  auto r = test::run_cli({"convert", walk, (dir / "walk.gltf").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  auto text = read_file(dir / "walk.gltf");
  ASSERT_TRUE(text.has_value());
  const json doc = json::parse(*text);
  EXPECT_EQ(doc["accessors"][doc["animations"][0]["samplers"][0]["input"].get<std::size_t>()]["count"], 344);
  EXPECT_EQ(test::run_cli({"convert", walk, (dir / "w.glb").string(), "--unit-cm", "0"}).code, 1);
  r = test::run_cli({"batch", walk, "-o", (dir / "out").string(), "--gltf", "--interp", "slerp"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "02_01.bvh.glb"));
  EXPECT_TRUE(fs::exists(dir / "out" / "02_01.bvh.json"));
  EXPECT_EQ(test::run_cli({"batch", walk, "-o", (dir / "out2").string(), "--gltf"}).code, 1);
}

}  // namespace
}  // namespace keypose
