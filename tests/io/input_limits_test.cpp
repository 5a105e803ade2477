// What an input cannot make keypose spend or write: a header that claims more frames than follow
// costs the memory of what is there, a NUL byte (which no motion file holds) stops the reading at
// once, also on standard input, and a frame time no capture can have is refused where it is
// written, before it can reach a glTF as a time of 0 or infinity.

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

#include "io/io_support.h"
#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/gltf.h"
#include "keypose/io.h"
#include "keypose/load.h"
#include "keypose/motion.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kSanitized;
using test::one_channel_bvh;
using test::write_text;

namespace fs = std::filesystem;

// A field of /proc/self/status, kB ("VmRSS", "VmHWM"); -1 when missing.
long status_kb(const std::string& field) {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.starts_with(field + ":")) return std::stol(line.substr(field.size() + 1));
  return -1;
}

// How far body raises the peak resident set above the resident set it starts at, kB, measured
// in a forked child whose peak (VmHWM) is first reset to its current size (clear_refs 5), so
// that nothing this process did before counts. -1 when it cannot be measured.
long peak_growth_kb(const std::function<void()>& body) {
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(fds[0]);
    long growth = -1;
    if (std::ofstream("/proc/self/clear_refs") << "5") {
      const long before = status_kb("VmRSS");
      body();
      growth = status_kb("VmHWM") - before;
    }
    (void)!::write(fds[1], &growth, sizeof growth);
    ::_exit(0);
  }
  ::close(fds[1]);
  long growth = -1;
  if (::read(fds[0], &growth, sizeof growth) != static_cast<ssize_t>(sizeof growth)) growth = -1;
  ::close(fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  return growth;
}

TEST(InputLimits, AHeaderThatClaimsTooManyFramesCostsTheBytesNotTheClaim) {
  const fs::path dir = test::scratch_dir("input_limits_claim");
  // 10^7 frames of one channel claimed, 3 values there, then 20 MB of spaces: the bytes could
  // hold the claim (a value takes 2 bytes), so only the values read may take memory.
  const fs::path file = dir / "claims.bvh";
  write_text(file, one_channel_bvh("10000000", "0.008333") + std::string(20'000'010, ' '));
  auto m = read_bvh(file);
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().code, ErrorCode::kFrameCount);
  EXPECT_EQ(m.error().line, 17u);
  EXPECT_NE(m.error().message.find("file ends after 3 of 10000000 values"), std::string::npos)
      << m.error().message;
  if (kSanitized) GTEST_SKIP() << "SKIP: peak memory is not measured under the sanitizers";
  // The text (20 MB) and little more; 10^7 values would be 80 MB.
  const long growth = peak_growth_kb([&] { (void)read_bvh(file); });
  ASSERT_GE(growth, 0);
  EXPECT_LT(growth, 45'000) << "peak memory grew by " << growth << " kB";
}

TEST(InputLimits, ZerosAfterTheTextAreRefusedAtTheFirst) {
  const fs::path dir = test::scratch_dir("input_limits_zeros");
  // The file: a header claiming 10^7 frames, then `truncate -s 2G` (zeros, sparse).
  const fs::path file = dir / "truncated.bvh";
  const std::string text = one_channel_bvh("10000000", "0.008333");
  write_text(file, text);
  fs::resize_file(file, kSanitized ? std::uintmax_t{64} << 20 : std::uintmax_t{2} << 30);
  auto m = read_bvh(file);
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().code, ErrorCode::kSyntax);
  EXPECT_EQ(m.error().line, 17u);  // the line after the last value
  EXPECT_EQ(m.error().column, 1u);
  EXPECT_NE(m.error().message.find(fmt::format("a NUL byte (byte {} of the input)", text.size() + 1)),
            std::string::npos)
      << m.error().message;
  if (kSanitized) GTEST_SKIP() << "SKIP: peak memory is not measured under the sanitizers";
  const long growth = peak_growth_kb([&] { (void)read_bvh(file); });
  ASSERT_GE(growth, 0);
  EXPECT_LT(growth, 20'000) << "peak memory grew by " << growth << " kB";
}

TEST(InputLimits, ANulByteInAnyMotionFileIsRefusedWhereItIs) {
  KEYPOSE_REQUIRE_DATA(data);
  const fs::path dir = test::scratch_dir("input_limits_nul");
  const std::string asf_text = test::slurp(data / "cmu-asf/02.asf");
  ASSERT_FALSE(asf_text.empty());
  // ASF: a NUL at the start of line 3.
  const std::size_t line3 = asf_text.find('\n', asf_text.find('\n') + 1) + 1;
  const fs::path asf = dir / "02.asf";
  write_text(asf, asf_text.substr(0, line3) + std::string(1, '\0') + asf_text.substr(line3));
  auto skeleton = read_asf(asf);
  ASSERT_FALSE(skeleton.has_value());
  EXPECT_EQ(skeleton.error().line, 3u);
  EXPECT_EQ(skeleton.error().column, 1u);
  EXPECT_NE(skeleton.error().message.find("NUL byte"), std::string::npos);
  // AMC: the real file, its third line ending in a NUL.
  write_text(asf, asf_text);
  const std::string amc_text = test::slurp(data / "cmu-asf/02_01.amc");
  const std::size_t end3 = amc_text.find('\n', amc_text.find('\n', amc_text.find('\n') + 1) + 1);
  const fs::path amc = dir / "02_01.amc";
  write_text(amc, amc_text.substr(0, end3) + std::string(1, '\0') + amc_text.substr(end3));
  auto motion = load_motion(amc, {.skeleton = asf, .fps = std::nullopt, .animation = {}});
  ASSERT_FALSE(motion.has_value());
  EXPECT_EQ(motion.error().code, ErrorCode::kSyntax);
  EXPECT_EQ(motion.error().line, 3u);
  EXPECT_EQ(motion.error().column, end3 - amc_text.rfind('\n', end3 - 1));
  // A pipe: "HI", a NUL, more: refused at line 1, column 3.
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  ASSERT_EQ(::write(fds[1], "HI\0more", 7), 7);
  ::close(fds[1]);
  auto piped = read_text_stream(fds[0], "<pipe>");
  ::close(fds[0]);
  ASSERT_FALSE(piped.has_value());
  EXPECT_EQ(piped.error().line, 1u);
  EXPECT_EQ(piped.error().column, 3u);
}

TEST(InputLimits, ZerosOnStandardInputAreRefusedAtTheFirstByte) {
  // 200 MB of zeros: refused after the first read, not after reading them all (or 1 GiB).
  const std::string command =
      fmt::format("head -c 200000000 /dev/zero | \"{}\" info - 2>&1; echo \"exit $?\"", KEYPOSE_BINARY_PATH);
  FILE* p = ::popen(command.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  for (std::size_t n = 0; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  ::pclose(p);
  EXPECT_NE(out.find("<stdin>:1:1: a NUL byte (byte 1 of the input)"), std::string::npos) << out;
  EXPECT_NE(out.find("exit 2"), std::string::npos) << out;
}

// The glTF writer's last guard: a frame time outside the range, or key times that float32
// cannot tell apart, are refused before a byte is written.
TEST(InputLimits, NoGltfTheValidatorWouldRefuse) {
  Motion m = test::keyed_motion({0, 2}, 1, 3);
  ReconstructOptions slerp;
  slerp.interpolation = Interpolation::kSlerp;
  const std::vector<std::size_t> keys = {0, 1, 2};
  ASSERT_TRUE(gltf_bytes(m, keys, slerp, {}, GltfContainer::kGlb).has_value());
  m.frame_time = 1e-300;
  auto tiny = gltf_bytes(m, keys, slerp, {}, GltfContainer::kGlb);
  ASSERT_FALSE(tiny.has_value());
  EXPECT_EQ(tiny.error().code, ErrorCode::kInvalidArgument);
  // At 1 µs a frame, frame 2^25 is 33.55 s, where float32 steps by 3.8 µs.
  m.frame_time = 1e-6;
  GltfOptions late;
  late.first_frame = std::size_t{1} << 25;
  const std::vector<std::size_t> late_keys = {late.first_frame, late.first_frame + 1, late.first_frame + 2};
  auto collide = gltf_bytes(m, late_keys, slerp, late, GltfContainer::kGlb);
  ASSERT_FALSE(collide.has_value());
  EXPECT_EQ(collide.error().code, ErrorCode::kLimit);
  EXPECT_NE(collide.error().message.find("have the same time in glTF's 32-bit floats"), std::string::npos)
      << collide.error().message;
}

}  // namespace
}  // namespace keypose
