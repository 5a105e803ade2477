// Faults at the edges of the program (issue 16): outputs that are links, devices or FIFOs;
// inputs that are not regular files, or standard input; files that declare more than they hold;
// names too long to be names; one-line messages; exit codes of several files and of a merge.
// Every fixture is written here, a few bytes each; nothing depends on ../shared/data.
// Its command-line cases, moved here from tests/io/io_faults_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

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

#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/io.h"
#include "keypose/load.h"

#include "cli/cli_support.h"
#include "io/io_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::is_char_device;
using test::lines;
using test::small_bvh;
using test::write_text;

namespace fs = std::filesystem;

TEST(OutputFaults, TheCliWritesThroughALinkAndToDevNull) {
  const auto dir = test::scratch_dir("io_out_cli");
  write_text(dir / "in.bvh", small_bvh(12));
  write_text(dir / "target.bvh", "old");
  fs::create_symlink(dir / "target.bvh", dir / "link.bvh");
  auto c = test::run_cli({"convert", (dir / "in.bvh").string(), (dir / "link.bvh").string()});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_TRUE(fs::is_symlink(dir / "link.bvh"));
  auto back = read_bvh(dir / "target.bvh");
  ASSERT_TRUE(back) << back.error().located_message();
  EXPECT_EQ(back->frames, 12u);

  auto e = test::run_cli({"extract", (dir / "in.bvh").string(), "-o", "/dev/null"});
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_TRUE(is_char_device("/dev/null"));
}

TEST(InputFaults, AFifoNamedBvhIsRefusedAtOnce) {
  const auto dir = test::scratch_dir("io_in_fifo");
  const fs::path fifo = dir / "stuck.bvh";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No writer ever opens it: a reader that opened it would block here for ever.
  auto m = read_bvh(fifo);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kIo);
  EXPECT_EQ(m.error().file, fifo.string());
  EXPECT_NE(m.error().message.find("FIFO"), std::string::npos) << m.error().message;
  auto r = test::run_cli({"info", fifo.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
}

std::string zero_channel_bvh(const std::string& frames, const std::string& data) {
  return "HIERARCHY\nROOT r\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n\tJOINT j\n\t{\n\t\tOFFSET 0 1 0\n\t\tCHANNELS 0\n"
         "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n}\nMOTION\nFrames: " +
         frames + "\nFrame Time: 0.1\n" + data;
}

TEST(DeclaredSizes, InfoAndBatchReportTheHugeDeclarationAsBadInput) {
  const auto dir = test::scratch_dir("io_declared");
  fs::create_directories(dir / "in");
  write_text(dir / "in/empty_frames.bvh", zero_channel_bvh("1000000000000", "\n"));
  write_text(dir / "in/good.bvh", small_bvh(20));
  auto info = test::run_cli({"info", (dir / "in/empty_frames.bvh").string()});
  EXPECT_EQ(info.code, 2);
  EXPECT_EQ(info.out.find("1000000000000"), std::string::npos) << info.out;
  EXPECT_EQ(lines(info.err), 1) << info.err;

  auto batch = test::run_cli({"batch", (dir / "in").string(), "-o", (dir / "out").string(), "-j", "1"});
  EXPECT_EQ(batch.code, 2) << batch.err;
  EXPECT_TRUE(fs::exists(dir / "out/in/empty_frames.bvh.error.json"));
  EXPECT_TRUE(fs::exists(dir / "out/in/good.bvh.json"));
  auto merge = test::run_cli({"batch", "--merge", (dir / "out").string(), "-o", (dir / "merged").string()});
  EXPECT_EQ(merge.code, 2) << merge.out << merge.err;  // the merged results hold a failure
  const auto summary = nlohmann::json::parse(test::slurp(dir / "merged/summary.json"));
  EXPECT_EQ(summary["ok"], 1);
  EXPECT_EQ(summary["failed"], 1);
  // Without the failure the merge exits 0.
  fs::remove(dir / "out/in/empty_frames.bvh.error.json");
  auto clean = test::run_cli({"batch", "--merge", (dir / "out").string(), "-o", (dir / "merged2").string()});
  EXPECT_EQ(clean.code, 0) << clean.err;
}

TEST(OneLineMessages, UsageErrorsAreOneLine) {
  for (const auto& args : std::vector<std::vector<std::string>>{{"extract", "--no-such-option"},
                                                                {"extract"},
                                                                {"info", "x.bvh", "--fps", "-3"},
                                                                {"frobnicate"},
                                                                {"extract", "f.bvh", "--alpha", "1\n2"}}) {
    auto r = test::run_cli(args);
    EXPECT_EQ(r.code, 1) << args[0];
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("keypose: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("--help' for usage)"), std::string::npos) << r.err;
  }
}

TEST(OneLineMessages, FileNamesAndJointNamesAreEscapedInText) {
  const auto dir = test::scratch_dir("io_escape");
  const fs::path odd = dir / "two\nlines\x1b[2J.bvh";
  auto missing = test::run_cli({"info", odd.string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(lines(missing.err), 1) << missing.err;
  EXPECT_EQ(missing.err.find('\x1b'), std::string::npos);
  EXPECT_NE(missing.err.find("two\\x0alines\\x1b[2J.bvh"), std::string::npos) << missing.err;

  write_text(odd, small_bvh(4, "Sp\x1b]0;owned\x07ine"));
  auto info = test::run_cli({"info", odd.string()});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(info.out.find('\x1b'), std::string::npos);
  EXPECT_EQ(info.out.find('\x07'), std::string::npos);
  EXPECT_NE(info.out.find("joint names:  Hips, Sp\\x1b]0;owned\\x07ine\n"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("file:         " + (dir / "two\\x0alines\\x1b[2J.bvh").string() + "\n"),
            std::string::npos)
      << info.out;
  // The JSON keeps the names exact (JSON escapes them itself).
  auto json_run = test::run_cli({"info", odd.string(), "--json"});
  ASSERT_EQ(json_run.code, 0);
  EXPECT_EQ(nlohmann::json::parse(json_run.out)["joint_names"][1], "Sp\x1b]0;owned\x07ine");
}

TEST(ExitCodes, InfoDescribesTheGoodFilesAndReportsTheBadOne) {
  const auto dir = test::scratch_dir("io_info_several");
  write_text(dir / "a.bvh", small_bvh(3));
  write_text(dir / "bad.bvh", "HIERARCHY\nROOT r\n{\n");
  write_text(dir / "c.bvh", small_bvh(5));
  auto r =
      test::run_cli({"info", (dir / "a.bvh").string(), (dir / "bad.bvh").string(), (dir / "c.bvh").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("file:         " + (dir / "a.bvh").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("file:         " + (dir / "c.bvh").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames:       5\n"), std::string::npos) << r.out;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find((dir / "bad.bvh").string() + ":"), std::string::npos) << r.err;
  auto j = test::run_cli(
      {"info", (dir / "a.bvh").string(), (dir / "bad.bvh").string(), (dir / "c.bvh").string(), "--json"});
  EXPECT_EQ(j.code, 2);
  EXPECT_EQ(nlohmann::json::parse(j.out).size(), 2u);
  // Several files given: an array, even when only one of them reads.
  auto one = test::run_cli({"info", (dir / "a.bvh").string(), (dir / "bad.bvh").string(), "--json"});
  EXPECT_EQ(one.code, 2);
  const auto parsed = nlohmann::json::parse(one.out);
  ASSERT_TRUE(parsed.is_array());
  EXPECT_EQ(parsed.size(), 1u);
  EXPECT_EQ(parsed[0]["frames"], 3);
}

TEST(ExitCodes, ConvertRefusingToOverwriteItsInputIsAUsageError) {
  const auto dir = test::scratch_dir("io_convert_self");
  const std::string text = small_bvh(3);
  write_text(dir / "in.bvh", text);
  auto r = test::run_cli({"convert", (dir / "in.bvh").string(), (dir / "in.bvh").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("refusing to overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(test::slurp(dir / "in.bvh"), text);
}

}  // namespace
}  // namespace keypose
