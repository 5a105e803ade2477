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
#include "io/io_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::edit_bvh;

TEST(BvhErrors, CliPrintsOneLocatedLineAndExits2) {
  const auto dir = test::scratch_dir("bvh_errors_cli");
  const std::string path = (dir / "bad.bvh").string();
  std::ofstream(path, std::ios::binary) << edit_bvh("4 5 6 7", "4 0.0-7.5 6 7");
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
