// The up axis of the drawings: the rotation into drawing coordinates, the rest-pose rule of
// detect_up_axis on hand-made skeletons (a T-pose as wide as it is tall, Z-up, upside down, flat,
// no head), and on every file of ../shared/data: +Y for the CMU/cgspeed/Daz files, +Z for
// other/bvh_test1.bvh, and the drawn head above the drawn feet in the first frame.
// Its command-line cases, moved here from tests/render/render_up_test.cpp so that only tests/cli links the
// CLI (they run it in-process); the library cases stay there.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <iostream>
#include <limits>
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

// The CLI says which up axis it drew with, and --up overrides.
TEST(UpCli, RenderAndReportNameTheUpAxis) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto file = (data / "other/bvh_test1.bvh").string();
  const auto dir = test::scratch_dir("render_up_cli");
  const auto svg_path = (dir / "keys.svg").string();
  auto r = test::run_cli({"render", file, "-o", svg_path});
  ASSERT_EQ(r.code, 0) << r.err;
  // bvh_test1 faces away from the front camera as its axes stand: turned half round.
  EXPECT_NE(r.out.find("up +Z (auto), turned 180° to face the camera\n"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
  auto svg = read_file(svg_path);
  ASSERT_TRUE(svg);
  EXPECT_NE(svg->find("data-up=\"+Z\""), std::string::npos);
  r = test::run_cli({"render", file, "-o", svg_path, "--up", "y"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("up +Y, turned 180° to face the camera\n"), std::string::npos) << r.out;
  EXPECT_EQ(test::run_cli({"render", file, "-o", svg_path, "--up", "x"}).code, 1);
  const auto html_path = (dir / "r.html").string();
  r = test::run_cli({"report", file, "-o", html_path});
  ASSERT_EQ(r.code, 0) << r.err;
  auto html = read_file(html_path);
  ASSERT_TRUE(html);
  const std::regex row(R"(<tr><th>up axis</th><td>([^<]*)</td></tr>)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(*html, m, row));
  EXPECT_EQ(m[1].str().rfind("+Z (rest pose tallest along Z", 0), 0u) << m[1].str();
  EXPECT_NE(html->find("data-up=\"+Z\""), std::string::npos);
  EXPECT_NE(html->find("\"view\":\"front\",\"up\":\"+Z\""), std::string::npos);  // the player's data
  r = test::run_cli({"report", file, "-o", html_path, "--up", "z"});
  ASSERT_EQ(r.code, 0) << r.err;
  html = read_file(html_path);
  ASSERT_TRUE(html);
  ASSERT_TRUE(std::regex_search(*html, m, row));
  EXPECT_EQ(m[1].str(), "+Z (--up z), turned 180° to face the camera");
  EXPECT_EQ(test::run_cli({"report", file, "-o", html_path, "--up", "sideways"}).code, 1);
}

}  // namespace
}  // namespace keypose
