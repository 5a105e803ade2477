// Progress on a terminal (docs/cli.md, "Progress"): extract's stage line on a pseudo-terminal and
// nothing on a file; the stage line itself (src/cli/progress.h). Runs on the committed fixtures.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "progress.h"
#include "test_support.h"

extern char** environ;

namespace keypose {
namespace {

namespace fs = std::filesystem;

// Runs the keypose executable with args, stdout to out and stderr to err_fd (a terminal) or the
// file err; returns the wait status.
int run_keypose(const std::vector<std::string>& args, const fs::path& out, int err_fd, const fs::path& err,
                std::string* terminal) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  int master = -1;
  if (terminal != nullptr) {
    int slave = -1;
    if (openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) return -1;
    posix_spawn_file_actions_adddup2(&actions, slave, STDERR_FILENO);
    err_fd = slave;
  } else {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
  }
  std::vector<std::string> argv = {KEYPOSE_BINARY_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c_args;
  for (std::string& a : argv) c_args.push_back(a.data());
  c_args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, c_args[0], &actions, nullptr, c_args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (terminal != nullptr) close(err_fd);
  if (rc != 0) return -1;
  if (terminal != nullptr) {
    char buffer[4096];
    for (;;) {
      pollfd p{master, POLLIN, 0};
      if (poll(&p, 1, 120000) <= 0) break;  // a guard against a hang, not a measurement
      const ssize_t n = read(master, buffer, sizeof buffer);
      if (n <= 0) break;  // EIO once the child has closed the terminal
      terminal->append(buffer, static_cast<std::size_t>(n));
    }
    close(master);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// On a terminal extract shows its stage and the seconds; on a pipe or a file nothing.
TEST(CliProgress, ExtractShowsItsStagesOnATerminalOnly) {
  const fs::path dir = test::scratch_dir("progress_terminal");
  const fs::path canonical = fs::path(KEYPOSE_SOURCE_DIR) / "tests" / "fixtures" / "bvh" / "canonical.bvh";
  std::string terminal;
  const int status =
      run_keypose({"extract", canonical.string(), "--unit-cm", "1"}, dir / "stdout.txt", -1, "", &terminal);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << terminal;
  // One stage: extract_keys selects, rebuilds and measures the position error in one call.
  EXPECT_NE(terminal.find("\r\033[Kkeypose extract: selecting keys (cosine) and measuring the error... "),
            std::string::npos)
      << terminal;
  // The line is cleared after the last stage, before anything else (the fixture's unit warning).
  const auto last_stage = terminal.rfind("keypose extract: ");
  ASSERT_NE(last_stage, std::string::npos);
  EXPECT_NE(terminal.find("\r\033[K", last_stage), std::string::npos) << terminal;
  EXPECT_LT(terminal.find("\r\033[K", last_stage), terminal.find("keypose: warning: ", last_stage))
      << terminal;
  EXPECT_NE(test::slurp(dir / "stdout.txt").find("key frames:"), std::string::npos);

  const int piped = run_keypose({"extract", canonical.string(), "--unit-cm", "1"}, dir / "stdout.txt", -1,
                                dir / "err.txt", nullptr);
  ASSERT_TRUE(WIFEXITED(piped) && WEXITSTATUS(piped) == 0);
  const std::string err = test::slurp(dir / "err.txt");  // the unit warning alone
  EXPECT_EQ(err.find("keypose extract:"), std::string::npos) << err;
  EXPECT_EQ(err.find('\r'), std::string::npos) << err;
  EXPECT_EQ(err.rfind("keypose: warning: ", 0), 0u) << err;
  EXPECT_NE(test::slurp(dir / "stdout.txt").find("key frames:"), std::string::npos);
}

// compare shows its stage on one line: the key count first, then each method as its row starts
// (CompareOptions::before_row), cleared before the table; nothing on a file.
TEST(CliProgress, CompareShowsItsStageOnATerminalOnly) {
  const fs::path dir = test::scratch_dir("progress_compare");
  const fs::path canonical = fs::path(KEYPOSE_SOURCE_DIR) / "tests" / "fixtures" / "bvh" / "canonical.bvh";
  const std::vector<std::string> args = {"compare",        canonical.string(), "--methods",
                                         "uniform,greedy", "--unit-cm",        "1"};
  std::string terminal;
  const int status = run_keypose(args, dir / "stdout.txt", -1, "", &terminal);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << terminal;
  const auto stage = terminal.find("\r\033[Kkeypose compare: 2 methods, keys from the cosine method... ");
  ASSERT_NE(stage, std::string::npos) << terminal;
  const auto first = terminal.find("\r\033[Kkeypose compare: uniform (1 of 2)... ", stage);
  ASSERT_NE(first, std::string::npos) << terminal;
  const auto second = terminal.find("\r\033[Kkeypose compare: greedy (2 of 2)... ", first);
  ASSERT_NE(second, std::string::npos) << terminal;
  EXPECT_NE(terminal.find(" s\r\033[K", second), std::string::npos) << terminal;  // cleared when done
  EXPECT_NE(test::slurp(dir / "stdout.txt").find("uniform"), std::string::npos);

  const int piped = run_keypose(args, dir / "stdout.txt", -1, dir / "err.txt", nullptr);
  ASSERT_TRUE(WIFEXITED(piped) && WEXITSTATUS(piped) == 0);
  const std::string err = test::slurp(dir / "err.txt");
  EXPECT_EQ(err.find("keypose compare:"), std::string::npos) << err;
  EXPECT_EQ(err.find('\r'), std::string::npos) << err;
}

// The stage line itself: drawn and cleared on a terminal, nothing otherwise.
TEST(CliProgress, ElapsedStageDrawsOnATerminalOnly) {
  std::ostringstream out;
  std::ostringstream err;
  cli::Context terminal{out, err, {}, true, {}};
  {
    cli::ElapsedStage stage(terminal, "keypose test: working");
    stage.start("keypose test: next");
  }
  const std::string drawn = err.str();
  EXPECT_TRUE(drawn.starts_with("\r\033[Kkeypose test: working... ")) << drawn;
  EXPECT_NE(drawn.find(" s\r\033[Kkeypose test: next... "), std::string::npos) << drawn;
  EXPECT_TRUE(drawn.ends_with(" s\r\033[K")) << drawn;
  std::ostringstream quiet_err;
  cli::Context pipe{out, quiet_err, {}, false, {}};
  { cli::ElapsedStage stage(pipe, "keypose test: working"); }
  EXPECT_EQ(quiet_err.str(), "");
}

// The stage line and the files bar themselves (src/cli/progress.h: render, report, batch), moved
// here from tests/select/shared_helpers_test.cpp.
TEST(Progress, NothingWhenStderrIsNotATerminal) {
  std::ostringstream out;
  std::ostringstream err;
  cli::Context ctx{out, err, {}, false, {}};
  EXPECT_FALSE(static_cast<bool>(cli::frame_progress(ctx, "x")));
  cli::show_stage(ctx, "keypose report: writing...");
  cli::show_files_bar(ctx, 1, 2, 0);
  cli::finish_files_bar(ctx);
  EXPECT_EQ(err.str(), "");
  EXPECT_EQ(out.str(), "");
}

TEST(Progress, LinesOnATerminal) {
  std::ostringstream out;
  std::ostringstream err;
  cli::Context ctx{out, err, {}, true, {}};
  auto progress = cli::frame_progress(ctx, "poses");
  ASSERT_TRUE(static_cast<bool>(progress));
  progress(3, 10);
  EXPECT_EQ(err.str(), "\rposes 3/10 frames");
  progress(10, 10);  // the last call clears the line
  EXPECT_EQ(err.str(), "\rposes 3/10 frames\rposes 10/10 frames\r\033[K");
  err.str("");
  cli::show_stage(ctx, "writing...");
  cli::show_stage(ctx, "");
  EXPECT_EQ(err.str(), "\r\033[Kwriting...\r\033[K");
  err.str("");
  cli::show_files_bar(ctx, 1, 3, 1);
  cli::finish_files_bar(ctx);
  EXPECT_EQ(err.str(), "\r[##########....................] 1/3 files, 1 failed\n");
  EXPECT_EQ(out.str(), "");
}

TEST(Progress, FilesBarWidth) {
  EXPECT_EQ(cli::files_bar(0, 4, 0), "\r[..............................] 0/4 files");
  EXPECT_EQ(cli::files_bar(4, 4, 0), "\r[##############################] 4/4 files");
  EXPECT_EQ(cli::files_bar(0, 0, 0), "\r[##############################] 0/0 files");
}

}  // namespace
}  // namespace keypose
