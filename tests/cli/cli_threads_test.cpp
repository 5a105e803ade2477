// The library's one thread pool (src/core/thread_pool.h): workers that cannot be started are
// done without, a failing job stops the others; the threaded selectors give the same keys and
// errors for any thread count on a real file, also when no thread can be started (the CLI under
// an address-space limit that no thread stack fits in).
// Its command-line cases, moved here from tests/core/threads_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <numeric>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "core/thread_pool.h"
#include "keypose/batch.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kSanitized;

namespace fs = std::filesystem;

// Runs the CLI binary with every thread start failing: a stack limit (for threads; the main
// thread's stack grows on demand) larger than the address-space limit. Exit status and stdout.
struct Limited {
  int code = -1;
  std::string out;
};

Limited run_without_threads(const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt";
  const std::string command =
      fmt::format("bash -c 'ulimit -s 4000000 && ulimit -v 3000000 && exec \"{}\" {}' > \"{}\" 2> \"{}\"",
                  KEYPOSE_BINARY_PATH, args, out.string(), (scratch / "stderr.txt").string());
  const int status = std::system(command.c_str());
  Limited r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::slurp(out);
  return r;
}

TEST(Threads, NoThreadCanStartTheCommandsStillFinish) {
  if (kSanitized) GTEST_SKIP() << "SKIP: ASan cannot run under ulimit -v";
  KEYPOSE_REQUIRE_DATA(dir);
  const fs::path scratch = test::scratch_dir("threads_limited");
  // Under the limit a thread cannot start (Python's threads use the same default stack size as
  // std::thread's), and the binary itself runs.
  if (std::system("command -v python3 > /dev/null 2>&1") == 0) {
    const int probe = std::system(
        "bash -c 'ulimit -s 4000000 && ulimit -v 3000000 && exec python3 -c \"import threading; "
        "threading.Thread(target=print).start()\"' > /dev/null 2>&1");
    ASSERT_NE(probe, 0) << "a thread started under the limit: the test would not test anything";
  }
  ASSERT_EQ(run_without_threads("--version", scratch).code, 0) << "the binary runs under the limit";
  // The two selectors whose pools wait at barriers (t-SNE's pool only shares rows: the same
  // pool code, covered by the batch below and by ThreadPool.ThreadsThatCannotStartAreLeftOut).
  const std::string input = (dir / "cmu/09_02.bvh").string();
  for (const std::string method :
       {"--method optimal --objective position --keys 12", "--method optimal --max-error 1"}) {
    const std::string args = fmt::format("extract \"{}\" {} --json", input, method);
    const Limited limited = run_without_threads(args + " --threads 4", scratch);
    ASSERT_EQ(limited.code, 0) << method << ": " << test::slurp(scratch / "stderr.txt");
    // The same keys as with threads.
    std::vector<std::string> argv = {"extract", input, "--json", "--threads", "4"};
    for (std::size_t at = 0, next = 0; at < method.size(); at = next + 1) {
      next = method.find(' ', at);
      if (next == std::string::npos) next = method.size();
      argv.push_back(method.substr(at, next - at));
    }
    auto threaded = test::run_cli(argv);
    ASSERT_EQ(threaded.code, 0) << threaded.err;
    const auto keys_of = [](const std::string& json) {
      const std::size_t at = json.find("\"keys\":");
      return json.substr(at, json.find(']', at) - at);
    };
    EXPECT_EQ(keys_of(limited.out), keys_of(threaded.out)) << method;
  }
  // batch --jobs 16: every file done (on the calling thread), a summary written.
  const fs::path in = scratch / "in";
  fs::create_directories(in);
  fs::copy_file(dir / "cmu/09_02.bvh", in / "a.bvh");
  fs::copy_file(dir / "cmu/09_05.bvh", in / "b.bvh");
  const Limited batch =
      run_without_threads(fmt::format("batch \"{}\" -o \"{}\" --jobs 16 --method tsne --keys 10", in.string(),
                                      (scratch / "out").string()),
                          scratch);
  EXPECT_EQ(batch.code, 0) << test::slurp(scratch / "stderr.txt");
  EXPECT_NE(batch.out.find("2 files: 2 done, 0 skipped (result already there), 0 failed"), std::string::npos)
      << batch.out;
  EXPECT_TRUE(fs::exists(scratch / "out" / "summary.csv"));
}

}  // namespace
}  // namespace keypose
