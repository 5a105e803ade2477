// Faults at the edges of the program (issue 16): outputs that are links, devices or FIFOs;
// inputs that are not regular files, or standard input; files that declare more than they hold;
// names too long to be names; one-line messages; exit codes of several files and of a merge.
// Every fixture is written here, a few bytes each; nothing depends on ../shared/data.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "io/io_support.h"
#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/io.h"
#include "keypose/load.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::is_char_device;
using test::lines;
using test::small_bvh;
using test::write_text;

namespace fs = std::filesystem;

// ---- 1. Outputs: links, devices, FIFOs ------------------------------------------------------

TEST(OutputFaults, ASymlinkIsWrittenThroughToItsTargetAndStaysALink) {
  const auto dir = test::scratch_dir("io_out_link");
  fs::create_directories(dir / "real");
  write_text(dir / "real/target.json", "old");
  fs::create_symlink("real/target.json", dir / "link.json");  // relative, resolved from the link's folder
  ASSERT_TRUE(write_file_atomic(dir / "link.json", "new"));
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_EQ(fs::read_symlink(dir / "link.json"), fs::path("real/target.json"));
  EXPECT_EQ(test::slurp(dir / "real/target.json"), "new");
  // No temporary left beside the link or the target.
  std::size_t entries = 0;
  std::size_t temporaries = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    ++entries;
    temporaries += e.path().filename().string().starts_with(".") ? 1 : 0;
  }
  EXPECT_EQ(entries, 3u);  // real/, real/target.json, link.json
  EXPECT_EQ(temporaries, 0u);
}

TEST(OutputFaults, ADanglingSymlinkCreatesItsTarget) {
  const auto dir = test::scratch_dir("io_out_dangling");
  fs::create_symlink(dir / "made.json", dir / "link.json");
  ASSERT_TRUE(write_file_atomic(dir / "link.json", "content"));
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_EQ(test::slurp(dir / "made.json"), "content");
}

TEST(OutputFaults, ALinkLoopIsAnErrorAndNothingIsWritten) {
  const auto dir = test::scratch_dir("io_out_loop");
  fs::create_symlink(dir / "b", dir / "a");
  fs::create_symlink(dir / "a", dir / "b");
  auto r = write_file_atomic(dir / "a", "x");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  EXPECT_NE(r.error().message.find("symbolic links"), std::string::npos) << r.error().message;
  EXPECT_TRUE(fs::is_symlink(dir / "a"));
  EXPECT_TRUE(fs::is_symlink(dir / "b"));
}

TEST(OutputFaults, AReplacedFileKeepsItsPermissions) {
  const auto dir = test::scratch_dir("io_out_mode");
  write_text(dir / "private.json", "old");
  fs::permissions(dir / "private.json", fs::perms::owner_read | fs::perms::owner_write);
  ASSERT_TRUE(write_file_atomic(dir / "private.json", "new"));
  EXPECT_EQ(test::slurp(dir / "private.json"), "new");
  EXPECT_EQ(fs::status(dir / "private.json").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
}

TEST(OutputFaults, DevNullIsWrittenInPlaceAndStaysACharacterDevice) {
  ASSERT_TRUE(is_char_device("/dev/null"));
  struct stat before{};
  ASSERT_EQ(::stat("/dev/null", &before), 0);
  ASSERT_TRUE(write_file_atomic("/dev/null", "discarded"));
  struct stat after{};
  ASSERT_EQ(::stat("/dev/null", &after), 0);
  EXPECT_TRUE(is_char_device("/dev/null"));
  EXPECT_EQ(after.st_rdev, before.st_rdev);
  EXPECT_EQ(after.st_ino, before.st_ino);  // the same node, not a new file in its place
}

TEST(OutputFaults, AFullDeviceIsAWriteError) {
  if (!is_char_device("/dev/full")) GTEST_SKIP() << "/dev/full is not on this system";
  auto r = write_file_atomic("/dev/full", std::string(1 << 16, 'x'));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  EXPECT_NE(r.error().message.find("No space left"), std::string::npos) << r.error().message;
  EXPECT_TRUE(is_char_device("/dev/full"));
}

TEST(OutputFaults, AFifoIsWrittenInPlaceForItsReader) {
  const auto dir = test::scratch_dir("io_out_fifo");
  const fs::path fifo = dir / "out.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = test::slurp(fifo); });
  auto r = write_file_atomic(fifo, "through the pipe");
  reader.join();
  ASSERT_TRUE(r) << r.error().located_message();
  EXPECT_EQ(received, "through the pipe");
  struct stat st{};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST(OutputFaults, ADirectoryIsRefused) {
  const auto dir = test::scratch_dir("io_out_dir");
  fs::create_directories(dir / "out.json");
  auto r = write_file_atomic(dir / "out.json", "x");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("a directory"), std::string::npos) << r.error().message;
  EXPECT_TRUE(fs::is_directory(dir / "out.json"));
}

// ---- 8. Inputs that are not regular files; standard input -----------------------------------

TEST(InputFaults, ALinkToDevZeroIsRefusedBeforeReading) {
  if (!is_char_device("/dev/zero")) GTEST_SKIP() << "/dev/zero is not on this system";
  const auto dir = test::scratch_dir("io_in_zero");
  fs::create_symlink("/dev/zero", dir / "endless.bvh");
  auto m = read_bvh(dir / "endless.bvh");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kIo);
  EXPECT_NE(m.error().message.find("character device"), std::string::npos) << m.error().message;
  // The same for the AMC path, whose skeleton is read first.
  write_text(dir / "s.asf", ":bonedata\n:hierarchy\n");
  fs::create_symlink("/dev/zero", dir / "s.amc");
  auto a = load_motion(dir / "s.amc");
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message.find("character device"), std::string::npos) << a.error().message;
}

TEST(InputFaults, AStreamIsReadToItsEndWithinItsLimit) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const std::string text = small_bvh(5);
  std::thread writer([&] {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fds[1], text.data() + done, text.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    ::close(fds[1]);
  });
  auto r = read_stream(fds[0], "<stdin>");
  writer.join();
  ::close(fds[0]);
  ASSERT_TRUE(r) << r.error().located_message();
  EXPECT_EQ(*r, text);

  ASSERT_EQ(::pipe(fds), 0);
  std::thread big([&] {
    const std::string chunk(4096, 'x');
    for (int i = 0; i < 4; ++i) {
      if (::write(fds[1], chunk.data(), chunk.size()) < 0) break;
    }
    ::close(fds[1]);
  });
  auto limited = read_stream(fds[0], "<stdin>", 10000);
  // 16 KiB fit in a pipe's buffer (64 KiB on Linux), so the writer never blocks: join it before
  // closing the read end, or its last write could meet a closed pipe (SIGPIPE).
  big.join();
  ::close(fds[0]);
  ASSERT_FALSE(limited);
  EXPECT_EQ(limited.error().code, ErrorCode::kLimit);
  EXPECT_EQ(limited.error().file, "<stdin>");
  EXPECT_NE(limited.error().message.find("10000"), std::string::npos);
}

// Runs the keypose executable with its standard input from a file; returns exit code and stdout.
std::pair<int, std::string> run_with_stdin(const std::string& args, const fs::path& input,
                                           const fs::path& dir) {
  const fs::path out = dir / "stdout.txt";
  const std::string command = std::string("'") + KEYPOSE_BINARY_PATH + "' " + args + " < '" + input.string() +
                              "' > '" + out.string() + "' 2> '" + (dir / "stderr.txt").string() + "'";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, test::slurp(out)};
}

TEST(InputFaults, StandardInputIsReadAsBvhOrAsAmcWithItsSkeleton) {
  const auto dir = test::scratch_dir("io_in_stdin");
  write_text(dir / "walk.bvh", small_bvh(7));
  auto [code, out] = run_with_stdin("info - --json", dir / "walk.bvh", dir);
  ASSERT_EQ(code, 0) << test::slurp(dir / "stderr.txt");
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["file"], "-");
  EXPECT_EQ(j["frames"], 7);
  EXPECT_EQ(j["joints"], 2);

  // AMC needs its skeleton; without one, a clear error.
  write_text(dir / "s.asf",
             ":bonedata\n begin\n name a\n direction 0 1 0\n length 1\n axis 0 0 0 XYZ\n dof rx\n end\n"
             ":hierarchy\n begin\n root a\n end\n");
  write_text(dir / "m.amc", ":DEGREES\n1\nroot 0 0 0 0 0 0\na 5\n2\nroot 0 0 0 0 0 0\na 6\n");
  auto [amc_code, amc_out] =
      run_with_stdin("info - --json --skeleton '" + (dir / "s.asf").string() + "'", dir / "m.amc", dir);
  ASSERT_EQ(amc_code, 0) << test::slurp(dir / "stderr.txt");
  EXPECT_EQ(nlohmann::json::parse(amc_out)["frames"], 2);
  auto [bare_code, bare_out] = run_with_stdin("info -", dir / "m.amc", dir);
  EXPECT_EQ(bare_code, 2);
  EXPECT_EQ(bare_out, "");
  const std::string err = test::slurp(dir / "stderr.txt");
  EXPECT_EQ(lines(err), 1) << err;
  EXPECT_NE(err.find("<stdin>: standard input is not BVH"), std::string::npos) << err;
}

// ---- 7. Files that declare more than they hold ----------------------------------------------

std::string zero_channel_bvh(const std::string& frames, const std::string& data) {
  return "HIERARCHY\nROOT r\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n\tJOINT j\n\t{\n\t\tOFFSET 0 1 0\n\t\tCHANNELS 0\n"
         "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n}\nMOTION\nFrames: " +
         frames + "\nFrame Time: 0.1\n" + data;
}

TEST(DeclaredSizes, FramesWithoutValuesAreBoundedByTheLinesLeft) {
  auto huge = parse_bvh(zero_channel_bvh("1000000000000", "\n\n\n"), "z.bvh");
  ASSERT_FALSE(huge);
  EXPECT_EQ(huge.error().code, ErrorCode::kFrameCount);
  EXPECT_EQ(huge.error().line, 17u);  // the Frames: line
  EXPECT_EQ(huge.error().column, 9u);
  EXPECT_NE(huge.error().message.find("no joint has channels"), std::string::npos) << huge.error().message;
  // As many empty frame lines as declared: fine, and the writer's output reads back.
  auto fine = parse_bvh(zero_channel_bvh("3", "\n\n\n"), "z.bvh");
  ASSERT_TRUE(fine) << fine.error().located_message();
  EXPECT_EQ(fine->frames, 3u);
  EXPECT_TRUE(fine->values.empty());
  auto again = parse_bvh(format_bvh(*fine).value(), "again.bvh");
  ASSERT_TRUE(again) << again.error().located_message();
  EXPECT_EQ(again->frames, 3u);
}

// ---- 9. Names longer than a name --------------------------------------------------------------

TEST(NameLimits, ABvhJointNameLongerThanOneKibIsALocatedError) {
  auto at_limit = parse_bvh(small_bvh(3, std::string(1024, 'n')), "n.bvh");
  ASSERT_TRUE(at_limit) << at_limit.error().located_message();
  EXPECT_EQ(at_limit->skeleton.joints[1].name.size(), 1024u);
  auto over = parse_bvh(small_bvh(3, std::string(1025, 'n')), "n.bvh");
  ASSERT_FALSE(over);
  EXPECT_EQ(over.error().code, ErrorCode::kLimit);
  EXPECT_EQ(over.error().line, 6u);
  EXPECT_EQ(over.error().column, 8u);
  EXPECT_NE(over.error().message.find("1025 bytes"), std::string::npos) << over.error().message;
  EXPECT_LT(over.error().message.size(), 200u);  // the name is shown cut short
}

TEST(NameLimits, AnAsfBoneNameOrSkeletonNameLongerThanOneKibIsALocatedError) {
  const std::string bones =
      ":bonedata\n begin\n name NAME\n direction 0 1 0\n length 1\n axis 0 0 0 XYZ\n dof rx\n end\n"
      ":hierarchy\n begin\n root NAME\n end\n";
  auto with = [&](const std::string& name) {
    std::string s = bones;
    for (std::size_t at = s.find("NAME"); at != std::string::npos; at = s.find("NAME", at + name.size()))
      s.replace(at, 4, name);
    return s;
  };
  ASSERT_TRUE(parse_asf(with(std::string(1024, 'b')), "s.asf"));
  auto over = parse_asf(with(std::string(1025, 'b')), "s.asf");
  ASSERT_FALSE(over);
  EXPECT_EQ(over.error().code, ErrorCode::kLimit);
  EXPECT_EQ(over.error().line, 3u);
  EXPECT_EQ(over.error().column, 7u);
  auto skeleton_name =
      parse_asf(":name " + std::string(600, 's') + " " + std::string(600, 't') + "\n" + with("a"), "s.asf");
  ASSERT_FALSE(skeleton_name);
  EXPECT_EQ(skeleton_name.error().code, ErrorCode::kLimit);
  EXPECT_EQ(skeleton_name.error().line, 1u);
}

// ---- 10. One line per error, names escaped -----------------------------------------------------

TEST(OneLineMessages, LocatedMessagesEscapeControlBytes) {
  const Error e{ErrorCode::kIo, "a\nb\x1b[31m.bvh", 0, 0, "cannot open"};
  EXPECT_EQ(e.located_message(), "a\\x0ab\\x1b[31m.bvh: cannot open");
  const Error at{ErrorCode::kSyntax, "f.bvh", 2, 3, "joint \"x\ty\" has no OFFSET"};
  EXPECT_EQ(at.located_message(), "f.bvh:2:3: joint \"x\\x09y\" has no OFFSET");
}

// ---- 11. Exit codes and the readers' remaining gaps ------------------------------------------------

constexpr const char* kOneBoneAsf =
    ":bonedata\n"          // 1
    " begin\n"             // 2
    "  name a\n"           // 3
    "  direction 0 1 0\n"  // 4
    "  length 1\n"         // 5
    "  axis 0 0 0 XYZ\n"   // 6
    "  dof rx\n"           // 7
    " end\n"               // 8
    ":hierarchy\n"         // 9
    " begin\n"             // 10
    "  root a\n"           // 11
    " end\n";              // 12

TEST(ReaderGaps, AnAmcFrameNumberBeyondInt64IsRefusedAsInBvh) {
  auto skel = parse_asf(kOneBoneAsf, "s.asf");
  ASSERT_TRUE(skel) << skel.error().located_message();
  auto over = parse_amc("9223372036854775808\nroot 0 0 0 0 0 0\na 1\n", "m.amc", *skel);
  ASSERT_FALSE(over);
  EXPECT_EQ(over.error().code, ErrorCode::kBadNumber);
  EXPECT_EQ(over.error().line, 1u);
  auto bvh_over = parse_bvh(zero_channel_bvh("9223372036854775808", "\n"), "z.bvh");
  ASSERT_FALSE(bvh_over);
  EXPECT_EQ(bvh_over.error().code, ErrorCode::kBadNumber);
  auto at_max = parse_amc("9223372036854775807\nroot 0 0 0 0 0 0\na 1\n", "m.amc", *skel);
  ASSERT_TRUE(at_max) << at_max.error().located_message();
  EXPECT_EQ(at_max->first_frame, 9223372036854775807u);
}

TEST(ReaderGaps, AnAsfBoneWithoutAxisIsALocatedError) {
  std::string text = kOneBoneAsf;
  text.replace(text.find("  axis 0 0 0 XYZ\n"), 17, "");
  auto r = parse_asf(text, "s.asf");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kSyntax);
  EXPECT_EQ(r.error().line, 7u);  // the bone's end
  EXPECT_NE(r.error().message.find("bone \"a\" has no axis"), std::string::npos) << r.error().message;
  std::string twice = kOneBoneAsf;
  twice.insert(twice.find("  dof"), "  axis 0 0 0 XYZ\n");
  auto second = parse_asf(twice, "s.asf");
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().line, 7u);
}

TEST(ReaderGaps, AsfAndAmcNumbersRefuseASignAfterPlusAsBvhDoes) {
  std::string asf = kOneBoneAsf;
  asf.replace(asf.find("length 1"), 8, "length +-5");
  auto a = parse_asf(asf, "s.asf");
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().code, ErrorCode::kBadNumber);
  EXPECT_EQ(a.error().line, 5u);
  EXPECT_EQ(a.error().column, 10u);
  auto skel = parse_asf(kOneBoneAsf, "s.asf");
  ASSERT_TRUE(skel);
  for (const char* bad : {"+-5", "++5", "+"}) {
    auto m = parse_amc(std::string("1\nroot 0 0 0 0 0 0\na ") + bad + "\n", "m.amc", *skel);
    ASSERT_FALSE(m) << bad;
    EXPECT_EQ(m.error().code, ErrorCode::kBadNumber) << bad;
    EXPECT_EQ(m.error().line, 3u) << bad;
  }
  auto plus = parse_amc("1\nroot 0 0 0 0 0 0\na +5\n", "m.amc", *skel);
  ASSERT_TRUE(plus) << plus.error().located_message();
  EXPECT_DOUBLE_EQ(plus->values.back(), 5.0);
}

}  // namespace
}  // namespace keypose
