// SVG figures: the key-pose strip (one pose group per key, labels, one scale, ground, camera),
// the plots, PNG through rsvg-convert, and `keypose render` on real data.
// Its command-line cases, moved here from tests/render/render_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "keypose/io.h"
#include "keypose/load.h"
#include "keypose/render.h"

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

// The centring joint: the CMU hips (the root, which branches), the Bandai pelvis below its
// static joint_Root, and the root of a plain chain (the two-joint parser fixture).
TEST(KeyStrip, CentringJointIsThePelvis) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto joint_of = [&](const std::string& file) {
    auto loaded = load_motion(data / file);
    EXPECT_TRUE(loaded) << file;
    return loaded ? loaded->motion.skeleton.joints[centring_joint(loaded->motion.skeleton).value()].name
                  : std::string();
  };
  EXPECT_EQ(joint_of("cmu/02_01.bvh"), "Hips");
  EXPECT_EQ(joint_of("other/dataset-1_walk_normal_001.bvh"), "Hips");  // below joint_Root
  EXPECT_EQ(joint_of("other/full_precision_frame_time.bvh"), "Hips");  // Hips -> Head, no branch

  // The Bandai joint_Root stays at the origin: its bone to the walking Hips is not drawn, and the
  // strip of 6 keys is as wide as a CMU one (it was 5713 px with that bone).
  const auto tmp = test::scratch_dir("render_centring");
  auto r = test::run_cli({"render", (data / "other/dataset-1_walk_normal_001.bvh").string(), "--keys", "6",
                          "-o", (tmp / "bandai.svg").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(tmp / "bandai.svg");
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("width=\"([0-9.]+)\"")));
  EXPECT_LT(std::stod(m[1].str()), 6 * 200.0);
}

}  // namespace
}  // namespace keypose
