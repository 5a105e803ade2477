#pragma once
// The keypose command line. main() calls run(); tests call it in-process with string streams.
//
// Each subcommand lives in its own cmd_<name>.cpp and registers itself in cli.cpp through an
// add_<name>_command function, so commands stay independent of each other.

#include <CLI/CLI.hpp>

#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

#include "keypose/error.h"

namespace keypose::cli {

/// Exit codes of the CLI (docs/cli.md).
enum ExitCode : int { kExitOk = 0, kExitUsage = 1, kExitBadInput = 2, kExitOutput = 3 };

/// What a subcommand needs from its surroundings: the streams, and the action it sets up when
/// its options are parsed (run after parsing, so that errors are reported uniformly).
struct Context {
  std::ostream& out;
  std::ostream& err;
  std::function<int()> action;
  bool err_is_terminal = false;  ///< progress bars only on a terminal
  /// The subcommand run ("extract"), set once the arguments are parsed: a usage error names its
  /// help page (docs/cli.md: "(run 'keypose extract --help' for usage)").
  std::string command;
};

/// Runs the CLI; returns the process exit code.
int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

/// Prints "keypose: error: FILE:LINE:COL: message" and returns the given exit code. A usage error
/// (kExitUsage) ends with " (run 'keypose COMMAND --help' for usage)", as CLI11's own do.
int report(Context& ctx, const Error& error, int exit_code);
/// The exit code of a writer's failure: kExitOutput (3) when the file could not be written
/// (ErrorCode::kIo), else kExitBadInput (2): the writer refused what the input holds (more joints
/// than a glTF skin indexes, ...), which no other output path would mend.
int write_failure_exit_code(const Error& error);
/// Prints "keypose: error: message" and returns the given exit code (usage errors as above).
int report(Context& ctx, const std::string& message, int exit_code);
/// A library call refused what was read from `file` (an argument check, docs/architecture.md):
/// report with error.file set to `file` when the error names no file, exit kExitBadInput.
int report_in(Context& ctx, std::string_view file, Error error);
/// Prints "keypose: warning: FILE: message" on one line, control bytes escaped as in errors.
void warn(Context& ctx, std::string_view file, std::string_view message);

// Subcommand registration (one per cmd_*.cpp).
void add_info_command(CLI::App& app, Context& ctx);
void add_convert_command(CLI::App& app, Context& ctx);
void add_compare_command(CLI::App& app, Context& ctx);
void add_extract_command(CLI::App& app, Context& ctx);
void add_similarity_command(CLI::App& app, Context& ctx);
void add_render_command(CLI::App& app, Context& ctx);
void add_report_command(CLI::App& app, Context& ctx);
void add_batch_command(CLI::App& app, Context& ctx);

}  // namespace keypose::cli
