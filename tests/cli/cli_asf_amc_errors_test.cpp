// Bad ASF and AMC input: every rejection has a code, the file, a 1-based line and column, and a
// message; nothing crashes, also on every prefix of the real files.
// Its command-line cases, moved here from tests/io/asf_amc_errors_test.cpp so that only tests/cli links the
// CLI (they run it in-process); the library cases stay there.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "keypose/asf_amc.h"
#include "keypose/io.h"

#include "cli/cli_support.h"
#include "io/io_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kTwoBoneAsf;

TEST(AsfAmcErrors, CliReportsFileLineAndColumn) {
  const auto dir = test::scratch_dir("asf_errors_cli");
  {
    std::ofstream(dir / "s.asf") << kTwoBoneAsf;
    std::ofstream(dir / "s_01.amc") << "1\nroot 0 0 0 0 0 0\na 1 2 3\nb 4 x\n";
  }
  const auto r = test::run_cli({"info", (dir / "s_01.amc").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            fmt::format("keypose: error: {}:4:5: bone \"b\" has 1 dof in the skeleton but 2 values here\n",
                        (dir / "s_01.amc").string()));
  const auto bad_asf =
      test::run_cli({"info", (dir / "s_01.amc").string(), "--skeleton", (dir / "nope.asf").string()});
  EXPECT_EQ(bad_asf.code, 2);
  EXPECT_NE(bad_asf.err.find("nope.asf"), std::string::npos) << bad_asf.err;
}

}  // namespace
}  // namespace keypose
