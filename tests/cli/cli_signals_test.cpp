// Ctrl-C (docs/cli.md, "Interrupting"): the keypose executable run as a child process and sent a
// real SIGINT during extract and batch; the hold-back of output sections (src/cli/interrupt.h) in
// death tests. Runs on generated motions (no ../shared/data needed).

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "interrupt.h"
#include "keypose/bvh.h"
#include "test_support.h"

extern char** environ;

namespace keypose {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// A chain motion of `frames` frames whose channels move smoothly and differently (so that no
// selector finds a shortcut): root position and rotations, `chain` rotating joints.
void write_long_motion(const fs::path& path, std::size_t frames, int chain) {
  Motion m = test::chain_skeleton(chain);
  const std::size_t c = m.skeleton.channel_count();
  m.frames = frames;
  m.values.resize(frames * c);
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t d = 0; d < c; ++d) {
      const double t = static_cast<double>(f) / 120.0;
      m.values[f * c + d] =
          40.0 * std::sin(t * (0.7 + 0.37 * static_cast<double>(d)) + static_cast<double>(d));
    }
  }
  ASSERT_TRUE(write_bvh(m, path));
}

// Starts argv with stdout and stderr to the given files (or stderr to the descriptor err_fd).
pid_t spawn(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err, int err_fd = -1) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (err_fd >= 0) {
    posix_spawn_file_actions_adddup2(&actions, err_fd, STDERR_FILENO);
  } else {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// The wait status of pid. A guard, not a measurement: a child still running after `limit` is
// killed and the test fails (it would otherwise hang the suite).
int wait_status(pid_t pid, std::chrono::seconds limit = std::chrono::seconds(120)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ADD_FAILURE() << "child " << pid << " did not end within " << limit.count() << " s";
      return status;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return status;
}

// The child of parent (from /proc), waiting up to a few seconds for it to appear.
std::optional<pid_t> child_of(pid_t parent) {
  for (int attempt = 0; attempt < 500; ++attempt) {
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string name = e.path().filename().string();
      if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
      const std::string stat = test::slurp(e.path() / "stat");
      const auto close = stat.rfind(')');  // the command name may hold spaces; the fields follow it
      if (close == std::string::npos) continue;
      std::istringstream fields(stat.substr(close + 2));
      char state = 0;
      pid_t ppid = 0;
      fields >> state >> ppid;
      if (ppid == parent) return static_cast<pid_t>(std::stol(name));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::nullopt;
}

// Every file under dir, relative, sorted.
std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out.push_back(e.path().lexically_relative(dir).generic_string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// --- The hold-back of output sections, in-process (each case in a child: the signal is real) ---

class InterruptDeathTest : public ::testing::Test {
 protected:
  void SetUp() override { GTEST_FLAG_SET(death_test_style, "threadsafe"); }
};

TEST_F(InterruptDeathTest, SignalOutsideASectionEndsAtOnce) {
  EXPECT_EXIT(
      {
        cli::install_interrupt_handler(std::cout, false);
        std::raise(SIGINT);
        std::_Exit(0);  // not reached
      },
      ::testing::KilledBySignal(SIGINT), "");
  EXPECT_EXIT(
      {
        cli::install_interrupt_handler(std::cout, false);
        std::raise(SIGTERM);
        std::_Exit(0);
      },
      ::testing::KilledBySignal(SIGTERM), "");
}

TEST_F(InterruptDeathTest, SectionHoldsTheSignalBackUntilItCloses) {
  const fs::path marks = test::scratch_dir("interrupt_hold") / "marks.txt";
  EXPECT_EXIT(
      {
        cli::install_interrupt_handler(std::cout, false);
        {
          const cli::OutputSection outer;
          {
            const cli::OutputSection inner;  // sections nest
            std::raise(SIGINT);
            std::ofstream(marks, std::ios::app) << "inner written\n";
          }
          std::ofstream(marks, std::ios::app) << "outer written " << cli::pending_interrupt() << "\n";
        }
        std::ofstream(marks, std::ios::app) << "after the section\n";  // not reached
        std::_Exit(0);
      },
      ::testing::KilledBySignal(SIGINT), "");
  EXPECT_EQ(test::slurp(marks), "inner written\nouter written " + std::to_string(SIGINT) + "\n");
}

TEST_F(InterruptDeathTest, SecondSignalInASectionEndsAtOnce) {
  const fs::path marks = test::scratch_dir("interrupt_second") / "marks.txt";
  EXPECT_EXIT(
      {
        cli::install_interrupt_handler(std::cout, false);
        const cli::OutputSection section;
        std::raise(SIGINT);
        std::ofstream(marks, std::ios::app) << "held back\n";
        std::raise(SIGINT);  // a write that blocks: the user presses Ctrl-C again
        std::ofstream(marks, std::ios::app) << "not reached\n";
        std::_Exit(0);
      },
      ::testing::KilledBySignal(SIGINT), "");
  EXPECT_EQ(test::slurp(marks), "held back\n");
}

// A batch worker that starts writing after the signal came does not write; the process ends when
// the section already open (another worker's) closes.
TEST_F(InterruptDeathTest, SectionOpenedAfterTheSignalDoesNotRun) {
  const fs::path marks = test::scratch_dir("interrupt_late") / "marks.txt";
  EXPECT_EXIT(
      {
        cli::install_interrupt_handler(std::cout, false);
        std::atomic<bool> open{false};
        std::atomic<bool> signalled{false};
        std::thread writer([&] {
          const cli::OutputSection section;
          open = true;
          while (!signalled) std::this_thread::yield();
          std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the late section waits meanwhile
          std::ofstream(marks, std::ios::app) << "open section finished\n";
        });
        while (!open) std::this_thread::yield();
        std::raise(SIGINT);
        signalled = true;
        {
          const cli::OutputSection late;
          std::ofstream(marks, std::ios::app) << "late section wrote\n";  // not reached
        }
        writer.join();
        std::_Exit(0);
      },
      ::testing::KilledBySignal(SIGINT), "");
  EXPECT_EQ(test::slurp(marks), "open section finished\n");
}

// nohup and the background jobs of a script start keypose with SIGINT ignored: it stays so.
TEST_F(InterruptDeathTest, IgnoredSignalStaysIgnored) {
  EXPECT_EXIT(
      {
        std::signal(SIGINT, SIG_IGN);
        cli::install_interrupt_handler(std::cout, false);
        std::raise(SIGINT);
        std::_Exit(7);
      },
      ::testing::ExitedWithCode(7), "");
}

// --- The executable ---

// Ctrl-C during a long extract (the exact optimal selector on 4000 frames runs for minutes): the
// process ends by SIGINT, the shell reports 130, and none of the outputs (nor a temporary) exists.
TEST(CliSignals, CtrlCDuringExtractExits130WithNoOutput) {
  const fs::path dir = test::scratch_dir("signals_extract");
  write_long_motion(dir / "long.bvh", 4000, 6);
  fs::create_directories(dir / "out");
  const std::string script =
      "\"$0\" extract \"$1\" --method optimal --keys 400 --unit-cm 1 -o \"$2/r.json\" --csv \"$2/k.csv\" "
      "--write-reconstruction \"$2/rec.bvh\"; echo $? > \"$3\"";
  const pid_t shell = spawn({"/bin/sh", "-c", script, KEYPOSE_BINARY_PATH, (dir / "long.bvh").string(),
                             (dir / "out").string(), (dir / "rc.txt").string()},
                            dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_GT(shell, 0);
  const auto keypose = child_of(shell);
  ASSERT_TRUE(keypose) << "no keypose child of the shell";
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // into the selection
  ASSERT_EQ(kill(*keypose, SIGINT), 0);
  const int status = wait_status(shell);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(test::slurp(dir / "rc.txt"), "130\n");
  EXPECT_EQ(test::slurp(dir / "stdout.txt"), "");
  EXPECT_EQ(test::slurp(dir / "stderr.txt"), "");
  EXPECT_TRUE(files_under(dir / "out").empty());
}

// Ctrl-C during a batch, at several moments: every result there is whole, no temporary and no
// summary is left, and a run to the end afterwards skips exactly the results that were there.
TEST(CliSignals, CtrlCDuringBatchLeavesOnlyWholeResults) {
  const fs::path dir = test::scratch_dir("signals_batch");
  fs::create_directories(dir / "in");
  constexpr std::size_t kFiles = 24;
  write_long_motion(dir / "in" / "m00.bvh", 1500, 6);
  for (std::size_t i = 1; i < kFiles; ++i) {
    fs::copy_file(dir / "in" / "m00.bvh", dir / "in" / fmt::format("m{:02}.bvh", i));
  }
  const fs::path out = dir / "out";
  const std::vector<std::string> batch = {KEYPOSE_BINARY_PATH,
                                          "batch",
                                          (dir / "in").string(),
                                          "-o",
                                          out.string(),
                                          "--jobs",
                                          "2",
                                          "--method",
                                          "optimal",
                                          "--keys",
                                          "60",
                                          "--unit-cm",
                                          "1"};
  std::size_t interrupted = 0;
  for (const int after_ms : {150, 400, 800, 1500}) {
    const pid_t pid = spawn(batch, dir / "stdout.txt", dir / "stderr.txt");
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(after_ms));
    kill(pid, SIGINT);
    const int status = wait_status(pid);
    const std::vector<std::string> files = files_under(out);
    if (WIFSIGNALED(status)) {
      ++interrupted;
      EXPECT_EQ(WTERMSIG(status), SIGINT);
      EXPECT_EQ(test::slurp(dir / "stdout.txt"), "") << "the batch line is printed only at the end";
      for (const std::string& f : files) {
        EXPECT_EQ(fs::path(f).filename().string().rfind('.', 0), std::string::npos)
            << "temporary left: " << f;
        EXPECT_FALSE(f.starts_with("summary")) << "summary of an interrupted run: " << f;
        if (!f.ends_with(".json")) continue;
        const Json j = Json::parse(test::slurp(out / f), nullptr, false);
        ASSERT_FALSE(j.is_discarded()) << f << " is not whole";
        EXPECT_EQ(j["key_count"], 60) << f;
      }
    } else {
      // Finished before the signal (a fast machine): a normal end, with its summary.
      ASSERT_TRUE(WIFEXITED(status));
      EXPECT_EQ(WEXITSTATUS(status), 0) << test::slurp(dir / "stderr.txt");
      EXPECT_TRUE(fs::exists(out / "summary.csv"));
      break;
    }
  }
  EXPECT_GE(interrupted, 1u) << "no run was interrupted: the test shows nothing";
  std::size_t there = 0;
  for (const std::string& f : files_under(out)) there += f.ends_with(".bvh.json") ? 1 : 0;
  const pid_t pid = spawn(batch, dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_GT(pid, 0);
  const int status = wait_status(pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << test::slurp(dir / "stderr.txt");
  const Json summary = Json::parse(test::slurp(out / "summary.json"));
  EXPECT_EQ(summary["files"], kFiles);
  EXPECT_EQ(summary["failed"], 0);
  EXPECT_EQ(summary["skipped"], there);
  EXPECT_EQ(summary["ok"], kFiles - there);
}

}  // namespace
}  // namespace keypose
