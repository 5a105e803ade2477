// Terminal-only progress output shared by render, report and batch (progress.h).

#include "progress.h"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <ostream>
#include <system_error>
#include <thread>

namespace keypose::cli {

namespace {
// Carriage return, then erase to the end of the line (ANSI EL): the next text starts on a clean
// line without scrolling.
constexpr const char* kClearLine = "\r\033[K";
}  // namespace

std::function<void(std::size_t, std::size_t)> frame_progress(Context& ctx, std::string what) {
  if (!ctx.err_is_terminal) return {};
  return [&ctx, what = std::move(what)](std::size_t done, std::size_t total) {
    ctx.err << fmt::format("\r{} {}/{} frames", what, done, total) << (done >= total ? kClearLine : "")
            << std::flush;
  };
}

void show_stage(Context& ctx, std::string_view text) {
  if (ctx.err_is_terminal) ctx.err << kClearLine << text << std::flush;
}

// The thread that redraws the line once a second. Its writes and done() are serialised by mutex.
struct ElapsedStage::Ticker {
  Context& ctx;
  std::string text;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::mutex mutex;
  std::condition_variable wake;
  bool stop = false;
  std::thread thread;

  Ticker(Context& c, std::string t) : ctx(c), text(std::move(t)) {
    draw();
    try {
      thread = std::thread([this] {
        std::unique_lock lock(mutex);
        while (!wake.wait_for(lock, std::chrono::seconds(1), [this] { return stop; })) draw();
      });
    } catch (const std::system_error&) {
      return;  // out of threads: the line stays as drawn, without its seconds counting
    }
  }
  ~Ticker() {
    {
      std::lock_guard lock(mutex);
      stop = true;
    }
    wake.notify_one();
    if (thread.joinable()) thread.join();
    ctx.err << kClearLine << std::flush;
  }
  Ticker(const Ticker&) = delete;
  Ticker& operator=(const Ticker&) = delete;
  Ticker(Ticker&&) = delete;
  Ticker& operator=(Ticker&&) = delete;

  void draw() {  // with mutex held (or before the thread exists)
    const auto s =
        std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - start).count();
    ctx.err << kClearLine << text << "... " << s << " s" << std::flush;
  }
};

ElapsedStage::ElapsedStage(Context& ctx, std::string text) : ctx_(ctx) { start(std::move(text)); }

ElapsedStage::~ElapsedStage() { done(); }

void ElapsedStage::start(std::string text) {
  if (!ctx_.err_is_terminal) return;
  if (ticker_) {
    std::lock_guard lock(ticker_->mutex);
    ticker_->text = std::move(text);
    ticker_->start = std::chrono::steady_clock::now();
    ticker_->draw();
    return;
  }
  ticker_ = std::make_unique<Ticker>(ctx_, std::move(text));
}

void ElapsedStage::done() { ticker_.reset(); }

std::string files_bar(std::size_t done, std::size_t total, std::size_t failed) {
  constexpr std::size_t kWidth = 30;
  const std::size_t filled = total == 0 ? kWidth : done * kWidth / total;
  return fmt::format("\r[{}{}] {}/{} files{}", std::string(filled, '#'), std::string(kWidth - filled, '.'),
                     done, total, failed ? fmt::format(", {} failed", failed) : std::string());
}

void show_files_bar(Context& ctx, std::size_t done, std::size_t total, std::size_t failed) {
  if (ctx.err_is_terminal) ctx.err << files_bar(done, total, failed) << std::flush;
}

void finish_files_bar(Context& ctx) {
  if (ctx.err_is_terminal) ctx.err << '\n';
}

}  // namespace keypose::cli
