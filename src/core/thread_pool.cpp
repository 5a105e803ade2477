// The library's one thread pool (src/core/thread_pool.h).
#include "thread_pool.h"

#include <algorithm>
#include <new>
#include <system_error>
#include <utility>

namespace keypose::detail {

std::size_t machine_threads() noexcept {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : n;
}

std::size_t resolve_threads(std::size_t requested) noexcept {
  return requested == 0 ? machine_threads() : requested;
}

std::thread start_thread(std::function<void()> body) { return std::thread(std::move(body)); }

ThreadPool::ThreadPool(std::size_t threads, const ThreadStart& start) {
  if (threads <= 1) return;
  try {
    workers_.reserve(threads - 1);  // so that keeping a started thread cannot fail
  } catch (const std::bad_alloc&) {
    return;  // the caller alone
  }
  for (std::size_t worker = 1; worker < threads; ++worker) {
    try {
      workers_.push_back(start([this, worker] { serve(worker); }));
    } catch (const std::system_error&) {
      break;  // out of threads or address space (EAGAIN): run with those that started
    } catch (const std::bad_alloc&) {
      break;
    }
  }
}

ThreadPool::~ThreadPool() {
  {
    const std::lock_guard lock(mutex_);
    closing_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::serve(std::size_t worker) {
  std::size_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return closing_ || generation_ != seen; });
      if (closing_) return;
      seen = generation_;
    }
    run_job(worker);
  }
}

void ThreadPool::run_job(std::size_t worker) noexcept {
  try {
    (*job_)(worker);
  } catch (const Stopped&) {  // NOLINT(bugprone-empty-catch): another worker failed; run() rethrows its error
  } catch (...) {
    {
      const std::lock_guard lock(mutex_);
      if (!failure_) failure_ = std::current_exception();
    }
    failed_.store(true);
  }
  // Done with the job (or failed): no later sync() waits for this worker.
  barrier_->arrive_and_drop();
  if (worker == 0) return;
  const std::lock_guard lock(mutex_);
  if (--running_ == 0) finished_.notify_one();
}

void ThreadPool::run(const std::function<void(std::size_t)>& job) {
  if (workers_.empty()) {
    job(0);
    return;
  }
  barrier_.emplace(static_cast<std::ptrdiff_t>(size()));
  failed_.store(false);
  job_ = &job;
  {
    const std::lock_guard lock(mutex_);
    failure_ = nullptr;
    running_ = workers_.size();
    ++generation_;
  }
  wake_.notify_all();
  run_job(0);
  std::exception_ptr failure;
  {
    std::unique_lock lock(mutex_);
    finished_.wait(lock, [&] { return running_ == 0; });
    failure = std::exchange(failure_, nullptr);
  }
  job_ = nullptr;
  if (failure) std::rethrow_exception(failure);
}

void ThreadPool::sync() {
  if (workers_.empty()) return;
  barrier_->arrive_and_wait();
  if (failed_.load()) throw Stopped{};
}

void ThreadPool::for_each(std::size_t count, std::size_t chunk,
                          const std::function<void(std::size_t, std::size_t)>& job) {
  chunk = std::max<std::size_t>(chunk, 1);
  std::atomic<std::size_t> next{0};
  run([&](std::size_t worker) {
    for (std::size_t first = next.fetch_add(chunk); first < count; first = next.fetch_add(chunk)) {
      const std::size_t last = std::min(first + chunk, count);
      for (std::size_t item = first; item < last; ++item) job(item, worker);
    }
  });
}

}  // namespace keypose::detail
