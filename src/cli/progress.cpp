// Terminal-only progress output shared by render, report and batch (progress.h).

#include "progress.h"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <ostream>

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

std::string files_bar(std::size_t done, std::size_t total, std::size_t failed) {
  constexpr std::size_t kWidth = 30;
  const std::size_t filled = total == 0 ? kWidth : done * kWidth / total;
  return fmt::format("\r[{}{}] {}/{} files{}", std::string(filled, '#'), std::string(kWidth - filled, '.'), done,
                     total, failed ? fmt::format(", {} failed", failed) : std::string());
}

void show_files_bar(Context& ctx, std::size_t done, std::size_t total, std::size_t failed) {
  if (ctx.err_is_terminal) ctx.err << files_bar(done, total, failed) << std::flush;
}

void finish_files_bar(Context& ctx) {
  if (ctx.err_is_terminal) ctx.err << '\n';
}

}  // namespace keypose::cli
