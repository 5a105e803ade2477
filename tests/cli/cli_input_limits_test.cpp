// What an input cannot make keypose spend or write: a header that claims more frames than follow
// costs the memory of what is there, a NUL byte (which no motion file holds) stops the reading at
// once, also on standard input, and a frame time no capture can have is refused where it is
// written, before it can reach a glTF as a time of 0 or infinity.
// Its command-line cases, moved here from tests/io/input_limits_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/gltf.h"
#include "keypose/io.h"
#include "keypose/load.h"
#include "keypose/motion.h"

#include "cli/cli_support.h"
#include "io/io_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::one_channel_bvh;
using test::write_text;

namespace fs = std::filesystem;

TEST(InputLimits, FrameTimesNoCaptureCanHaveAreRefusedWhereTheyAreWritten) {
  for (const std::string bad : {"1e-300", "4e-320", "1e300", "5e-7", "3601", "0", "-0.01"}) {
    auto m = parse_bvh(one_channel_bvh("3", bad), "t.bvh");
    ASSERT_FALSE(m.has_value()) << bad;
    EXPECT_EQ(m.error().code, ErrorCode::kBadNumber) << bad;
    EXPECT_EQ(m.error().line, 13u) << bad;
    EXPECT_EQ(m.error().column, 13u) << bad;  // "Frame Time: " is 12 characters
  }
  EXPECT_NE(
      parse_bvh(one_channel_bvh("3", "1e300"), "t.bvh")
          .error()
          .message.find("Frame Time 1e+300 s is not a frame time a capture can have: keypose takes 1e-06 s "
                        "(1 MHz) to 3600 s (one frame an hour)"),
      std::string::npos);
  for (const std::string good : {"1e-6", "3600", "0.0083333"}) {
    auto m = parse_bvh(one_channel_bvh("3", good), "t.bvh");
    ASSERT_TRUE(m.has_value()) << good << ": " << m.error().located_message();
  }
  EXPECT_TRUE(check_frame_time(kMinFrameTime, "t").has_value());
  EXPECT_FALSE(check_frame_time(std::nan(""), "t").has_value());
  EXPECT_FALSE(check_frame_rate(2e6, "fps").has_value());
  EXPECT_FALSE(check_frame_rate(1e-4, "fps").has_value());
  EXPECT_TRUE(check_frame_rate(120, "fps").has_value());

  // An AMC's frame rate: the library and --fps (a usage error before anything is read).
  KEYPOSE_REQUIRE_DATA(data);
  auto amc = load_motion(data / "cmu-asf/02_01.amc", {.skeleton = {}, .fps = 2e6, .animation = {}});
  ASSERT_FALSE(amc.has_value());
  EXPECT_EQ(amc.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(amc.error().message.find("2000000 fps is not a frame rate a capture can have"), std::string::npos)
      << amc.error().message;
  const auto cli = test::run_cli({"info", (data / "cmu-asf/02_01.amc").string(), "--fps", "2e6"});
  EXPECT_EQ(cli.code, 1) << cli.err;
  auto slow = load_motion(data / "cmu-asf/02_01.amc", {.skeleton = {}, .fps = 1.0 / 3600.0, .animation = {}});
  ASSERT_TRUE(slow.has_value()) << slow.error().located_message();
  EXPECT_LE(slow->motion.frame_time, kMaxFrameTime);

  // info --json on such a file: exit 2, no "fps": null.
  const fs::path dir = test::scratch_dir("input_limits_frame_time");
  write_text(dir / "fast.bvh", one_channel_bvh("3", "4e-320"));
  const auto info = test::run_cli({"info", (dir / "fast.bvh").string(), "--json"});
  EXPECT_EQ(info.code, 2);
  EXPECT_EQ(info.out, "");
  EXPECT_NE(info.err.find("fast.bvh:13:13:"), std::string::npos) << info.err;
}

}  // namespace
}  // namespace keypose
