// Bad BVH input (issue 2 point 4): every case gives an ErrorCode and the exact 1-based line and
// column, never a crash, a hang or a silent guess. Plus the CLI form of such an error.
// Its command-line cases, moved here from tests/io/bvh_errors_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <new>
#include <random>
#include <string>

#include "keypose/bvh.h"

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

// Line numbers of this fixture are used below:
//  1 HIERARCHY / 2 ROOT Hips / 3 { / 4 OFFSET / 5 CHANNELS 6 / 6 JOINT Head / 7 { / 8 OFFSET /
//  9 CHANNELS 3 / 10 End Site / 11 { / 12 OFFSET / 13 } / 14 } / 15 } / 16 MOTION / 17 Frames /
// 18 Frame Time / 19 frame 0 / 20 frame 1
const std::string kGood =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "\tJOINT Head\n"
    "\t{\n"
    "\t\tOFFSET 0 12 0\n"
    "\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 3 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0083333\n"
    "1 2 3 4 5 6 7 8 9\n"
    "-1 -2 -3 -4 -5 -6 -7 -8 -9\n";

// kGood with the first occurrence of from replaced by to.
std::string edit(const std::string& from, const std::string& to, std::string text = kGood) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(BvhErrors, CliPrintsOneLocatedLineAndExits2) {
  const auto dir = test::scratch_dir("bvh_errors_cli");
  const std::string path = (dir / "bad.bvh").string();
  std::ofstream(path, std::ios::binary) << edit("4 5 6 7", "4 0.0-7.5 6 7");
  const auto r = test::run_cli({"info", path});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "keypose: error: " + path + ":19:9: malformed number \"0.0-7.5\"\n");
  const auto j = test::run_cli({"info", "--json", path});
  EXPECT_EQ(j.code, 2);
  EXPECT_EQ(j.err, r.err);
}

}  // namespace
}  // namespace keypose
