#pragma once
// Progress on the error stream for the long-running subcommands (extract, compare, render, report,
// batch). Shown only when ctx.err_is_terminal: a pipe or a file (and so every test, which runs the
// CLI with string streams) never gets a byte of it.

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "cli.h"

namespace keypose::cli {

/// "\r<what> 1024/5133 frames" as the frames go, the line cleared when done reaches total; an
/// empty function (nothing reported) when stderr is not a terminal. Same signature as
/// keypose::ProgressFn (render.h). ctx must outlive the returned function.
std::function<void(std::size_t done, std::size_t total)> frame_progress(Context& ctx, std::string what);

/// Replaces the progress line by text ("keypose report: writing..."); an empty text just clears
/// it. Nothing when stderr is not a terminal.
void show_stage(Context& ctx, std::string_view text);

/// A stage that may run for long without a counter of its own (extract's selection: 34 s for
/// `--method optimal`, 78 s for `tsne` on 20 000 frames): "keypose extract: selecting keys
/// (optimal)... 12 s" on the error stream, the seconds going up once a second from a thread of its
/// own, until done() or the destructor clears the line. Nothing at all (no thread) when stderr is
/// not a terminal. While a stage runs, the caller writes nothing to ctx.err (call done() first);
/// ctx must outlive it.
class ElapsedStage {
 public:
  ElapsedStage(Context& ctx, std::string text);
  ~ElapsedStage();
  ElapsedStage(const ElapsedStage&) = delete;
  ElapsedStage& operator=(const ElapsedStage&) = delete;
  ElapsedStage(ElapsedStage&&) = delete;
  ElapsedStage& operator=(ElapsedStage&&) = delete;
  /// Shows text instead, the seconds counted from now (starts the stage again after done()).
  void start(std::string text);
  /// Stops the count and clears the line.
  void done();

 private:
  struct Ticker;
  Context& ctx_;
  std::unique_ptr<Ticker> ticker_;
};

/// "\r[#####.....] 3/10 files, 1 failed": a bar 30 characters wide, ", N failed" only when some
/// failed. total 0 shows a full bar.
std::string files_bar(std::size_t done, std::size_t total, std::size_t failed);

/// Writes files_bar to stderr when it is a terminal. Not synchronised: callers on several
/// threads hold their own lock around it (and around other writes to ctx.err).
void show_files_bar(Context& ctx, std::size_t done, std::size_t total, std::size_t failed);

/// Ends the bar's line with a newline, so that the last state stays on screen; nothing when
/// stderr is not a terminal.
void finish_files_bar(Context& ctx);

}  // namespace keypose::cli
