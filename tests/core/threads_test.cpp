// The library's one thread pool (src/core/thread_pool.h): workers that cannot be started are
// done without, a failing job stops the others; the threaded selectors give the same keys and
// errors for any thread count on a real file, also when no thread can be started (the CLI under
// an address-space limit that no thread stack fits in).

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
#include "test_support.h"

namespace keypose {
namespace {

namespace fs = std::filesystem;
using detail::ThreadPool;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;  // ASan reserves terabytes of address space: no ulimit -v
#else
constexpr bool kSanitized = false;
#endif

// A thread start that succeeds `allowed` times, then fails as pthread_create does when the
// process is out of threads (or throws bad_alloc, as std::thread does when its state cannot be
// allocated).
detail::ThreadStart failing_after(std::size_t allowed, bool bad_alloc = false) {
  auto started = std::make_shared<std::size_t>(0);
  return [started, allowed, bad_alloc](std::function<void()> body) {
    if (*started == allowed) {
      if (bad_alloc) throw std::bad_alloc();
      throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again),
                              "thread creation");
    }
    ++*started;
    return std::thread(std::move(body));
  };
}

TEST(ThreadPool, EveryWorkerRunsTheJobOnce) {
  ThreadPool pool(4);
  ASSERT_EQ(pool.size(), 4u);
  std::vector<int> ran(4, 0);
  for (int round = 0; round < 3; ++round) pool.run([&](std::size_t w) { ++ran[w]; });
  EXPECT_EQ(ran, (std::vector<int>{3, 3, 3, 3}));
  EXPECT_EQ(ThreadPool(0).size(), 1u);
  EXPECT_EQ(ThreadPool(1).size(), 1u);
  EXPECT_EQ(detail::resolve_threads(0), detail::machine_threads());
  EXPECT_EQ(detail::resolve_threads(3), 3u);
}

TEST(ThreadPool, ThreadsThatCannotStartAreLeftOut) {
  for (const bool bad_alloc : {false, true}) {
    ThreadPool two(5, failing_after(1, bad_alloc));
    EXPECT_EQ(two.size(), 2u);  // the caller and the one thread that started
    ThreadPool alone(5, failing_after(0, bad_alloc));
    EXPECT_EQ(alone.size(), 1u);
    for (ThreadPool* pool : {&two, &alone}) {
      // Every item once, whoever does it; the syncs of a phased job pass with the workers there are.
      std::vector<int> hits(1000, 0);
      pool->for_each(hits.size(), 7, [&](std::size_t i, std::size_t worker) {
        ASSERT_LT(worker, pool->size());
        ++hits[i];
      });
      EXPECT_EQ(std::accumulate(hits.begin(), hits.end(), 0), 1000);
      EXPECT_EQ(*std::min_element(hits.begin(), hits.end()), 1);
      std::atomic<int> phases{0};
      pool->run([&](std::size_t worker) {
        for (int p = 0; p < 5; ++p) {
          pool->sync();
          if (worker == 0) ++phases;
          pool->sync();
        }
      });
      EXPECT_EQ(phases.load(), 5);
    }
  }
}

TEST(ThreadPool, AFailingJobStopsTheOthersAndIsRethrown) {
  ThreadPool pool(3);
  ASSERT_EQ(pool.size(), 3u);
  std::atomic<int> finished{0};
  EXPECT_THROW(pool.run([&](std::size_t worker) {
    // The others would wait for worker 1 at every sync; they are stopped instead.
    for (int p = 0; p < 100; ++p) {
      if (worker == 1 && p == 3) throw std::runtime_error("worker 1 failed");
      pool.sync();
    }
    ++finished;
  }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 0);
  // The pool serves the next job as before.
  std::atomic<int> ran{0};
  pool.run([&](std::size_t) { ++ran; });
  EXPECT_EQ(ran.load(), 3);
}

TEST(Batch, JobsShareTheThreads) {
  EXPECT_EQ(threads_per_job(8, 2), 4u);
  EXPECT_EQ(threads_per_job(8, 3), 2u);
  EXPECT_EQ(threads_per_job(2, 16), 1u);  // every job has its own thread
  EXPECT_EQ(threads_per_job(0, 1), detail::machine_threads());
  EXPECT_EQ(threads_per_job(5, 0), 5u);
}

// What a thread count may not change: the keys, the selection's parameters (work counters
// included) and the errors.
void expect_same_result(const Extraction& a, const Extraction& b, const std::string& what) {
  EXPECT_EQ(a.selection.keys, b.selection.keys) << what;
  EXPECT_EQ(a.selection.params, b.selection.params) << what;
  EXPECT_EQ(a.paper_E, b.paper_E) << what;
  ASSERT_TRUE(a.position.has_value() && b.position.has_value()) << what;
  EXPECT_EQ(a.position->mean_cm, b.position->mean_cm) << what;
  EXPECT_EQ(a.position->max_cm, b.position->max_cm) << what;
}

// The three threaded selectors on a real file, with 1, 2 and 3 threads. t-SNE shares its rows
// only above 1000 rows (Barnes-Hut, 256 rows a thread), so it runs on the longer cmu/05_20.bvh.
TEST(Threads, SameKeysAndErrorsForAnyThreadCount) {
  KEYPOSE_REQUIRE_DATA(dir);
  struct Case {
    std::string file;
    std::string method;
    KeyBudget budget;
    bool position;
  };
  const Case cases[] = {
      {"cmu/09_02.bvh", "optimal", KeyBudget::keys(12), true},         // --objective position
      {"cmu/09_02.bvh", "optimal", KeyBudget::max_error(1.0), false},  // the exact budget
      {"cmu/05_20.bvh", "tsne", KeyBudget::keys(40), false},
  };
  for (const Case& c : cases) {
    // t-SNE's 1000 iterations on 1095 rows take 0.7 s a run in Release; under the sanitizers
    // Tsne.ThreadsDoNotChangeTheBarnesHutEmbedding (selectors_test) covers its rows on a pool.
    if (kSanitized && c.method == "tsne") continue;
    auto loaded = load_motion(dir / c.file);
    ASSERT_TRUE(loaded.has_value()) << loaded.error().located_message();
    ExtractOptions options;
    options.method = c.method;
    options.budget = c.budget;
    if (c.position) options.selector.optimal.objective = OptimalControls::Objective::kPosition;
    options.threads = 1;
    auto one = extract_keys(*loaded, options);
    ASSERT_TRUE(one.has_value()) << one.error().located_message();
    for (const std::size_t threads : {2u, 3u}) {
      options.threads = threads;
      auto more = extract_keys(*loaded, options);
      ASSERT_TRUE(more.has_value()) << more.error().located_message();
      expect_same_result(*one, *more, fmt::format("{} {} with {} threads", c.file, c.method, threads));
    }
  }
}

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
