#pragma once
// Internal to the library: the one thread pool behind every stage that runs on several threads
// (batch's files, t-SNE's rows, the segment costs and the start bound of optimal --objective
// position, the layers of the exact error budget). No global state: each of those calls sizes a
// pool from the thread count passed down to it (ExtractOptions::threads through
// SelectorInput::threads, or the options struct of the stage) and the pool lives for that call.
//
// A worker thread that cannot be started (the process is out of threads, address space or
// memory: std::thread throws std::system_error or std::bad_alloc) is left out; the pool runs
// with the threads that did start, at least the caller's own, and the stages split their work
// so that the result does not depend on how many there are.

#include <atomic>
#include <barrier>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace keypose::detail {

/// The machine's CPUs (std::thread::hardware_concurrency), at least 1.
std::size_t machine_threads() noexcept;

/// A thread count as the options give it: requested, or machine_threads() for 0.
std::size_t resolve_threads(std::size_t requested) noexcept;

/// Starts a thread running body, or throws (std::system_error, std::bad_alloc) when it cannot.
/// The pool's default; a test passes one that fails to see the pool run with fewer threads.
using ThreadStart = std::function<std::thread(std::function<void()>)>;
std::thread start_thread(std::function<void()> body);

class ThreadPool {
 public:
  /// A pool of up to `threads` workers, the calling thread being worker 0 (0 or 1: the caller
  /// alone, no thread started). Workers that cannot be started are left out (size() says how
  /// many there are).
  explicit ThreadPool(std::size_t threads, const ThreadStart& start = start_thread);
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  ThreadPool(ThreadPool&&) = delete;
  ThreadPool& operator=(ThreadPool&&) = delete;
  ~ThreadPool();

  /// Workers, the caller included: 1 to the threads asked for.
  [[nodiscard]] std::size_t size() const noexcept { return workers_.size() + 1; }

  /// Runs job(worker) on every worker at once, worker in [0, size()), the caller as worker 0;
  /// returns when every one has returned. When a job throws, the others are stopped at their
  /// next sync() and the first exception is rethrown here, after all have returned.
  void run(const std::function<void(std::size_t worker)>& job);

  /// Inside run(): waits until every worker has reached this point (a barrier of size()
  /// workers). Throws an internal exception that run() absorbs when a worker has failed, so
  /// that no worker waits for one that is gone.
  void sync();

  /// job(item, worker) for every item in [0, count) on every worker, the items handed out
  /// chunk at a time in increasing order; returns when all are done. A job that writes only
  /// what its item owns gives the same result for any pool size.
  void for_each(std::size_t count, std::size_t chunk,
                const std::function<void(std::size_t item, std::size_t worker)>& job);

 private:
  struct Stopped {};  // thrown by sync() once a worker has failed
  void serve(std::size_t worker);
  void run_job(std::size_t worker) noexcept;

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;      // a new job, or the end
  std::condition_variable finished_;  // a worker is done with the job
  std::size_t generation_ = 0;        // counts jobs; a worker runs each one once
  std::size_t running_ = 0;           // workers still in the current job
  bool closing_ = false;
  const std::function<void(std::size_t)>* job_ = nullptr;
  std::optional<std::barrier<>> barrier_;  // one per job, of size() workers
  std::atomic<bool> failed_{false};
  std::exception_ptr failure_;  // the first exception of the job (under mutex_)
};

}  // namespace keypose::detail
