// BVH writer (issue 2 point 5): write -> read gives the same skeleton and the values to the
// written precision; writes are atomic and never replace an input.
// Its command-line cases, moved here from tests/io/bvh_writer_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "input_guard.h"
#include "keypose/bvh.h"
#include "keypose/io.h"

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

namespace fs = std::filesystem;

TEST(BvhWriter, RefusesToOverwriteAnInputUnderAnySpelling) {
  const auto dir = test::scratch_dir("bvh_writer_refuse");
  fs::create_directories(dir / "a");
  const fs::path input = dir / "a" / "x.bvh";
  std::ofstream(input) << "x";
  const std::vector<fs::path> inputs = {dir / "other.bvh", input};
  // Same path, a different spelling, a relative spelling, and a symlink to it.
  EXPECT_FALSE(cli::refuse_overwriting_inputs(input, inputs));
  auto spelled = cli::refuse_overwriting_inputs(dir / "." / "a" / ".." / "a" / "x.bvh", inputs);
  ASSERT_FALSE(spelled);
  EXPECT_EQ(spelled.error().code, ErrorCode::kInvalidArgument);
  fs::create_symlink(input, dir / "link.bvh");
  auto linked = cli::refuse_overwriting_inputs(dir / "link.bvh", inputs);
  ASSERT_FALSE(linked);
  EXPECT_EQ(linked.error().code, ErrorCode::kInvalidArgument);
  // A symlinked folder, and a hard link.
  fs::create_directory_symlink(dir / "a", dir / "b");
  EXPECT_FALSE(cli::refuse_overwriting_inputs(dir / "b" / "x.bvh", inputs));
  fs::create_hard_link(input, dir / "hard.bvh");
  EXPECT_FALSE(cli::refuse_overwriting_inputs(dir / "hard.bvh", inputs));
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  EXPECT_FALSE(cli::refuse_overwriting_inputs("./a/../a/x.bvh", inputs));
  EXPECT_FALSE(cli::refuse_overwriting_inputs("a/x.bvh", std::vector<fs::path>{"./a/../a/x.bvh"}));
  fs::current_path(cwd);
  // Other files, existing or not, are fine.
  EXPECT_TRUE(cli::refuse_overwriting_inputs(dir / "a" / "y.bvh", inputs));
  EXPECT_TRUE(cli::refuse_overwriting_inputs(dir / "out.bvh", inputs));
  EXPECT_TRUE(cli::refuse_overwriting_inputs(dir / "out.bvh", std::vector<fs::path>{}));
}

}  // namespace
}  // namespace keypose
