#pragma once
// Progress on the error stream for the long-running subcommands (render, report, batch). Shown
// only when ctx.err_is_terminal: a pipe or a file (and so every test, which runs the CLI with
// string streams) never gets a byte of it.

#include <cstddef>
#include <functional>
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
