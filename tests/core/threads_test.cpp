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

using test::kSanitized;

namespace fs = std::filesystem;
using detail::ThreadPool;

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

}  // namespace
}  // namespace keypose
