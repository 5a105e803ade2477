#include "cli.h"

#include "keypose/version.h"

#include <fmt/format.h>

#include <cstddef>
#include <new>
#include <string>

#include <unistd.h>

#include <ostream>

#include "core/text.h"

namespace keypose::cli {

namespace {

// The ending of every usage error: where to read how the command is used.
std::string usage_hint(const Context& ctx, int exit_code) {
  if (exit_code != kExitUsage) return {};
  return fmt::format(" (run 'keypose{}{} --help' for usage)", ctx.command.empty() ? "" : " ", ctx.command);
}

}  // namespace

int report(Context& ctx, const Error& error, int exit_code) {
  ctx.err << "keypose: error: " << error.located_message() << usage_hint(ctx, exit_code) << '\n';
  return exit_code;
}

int report(Context& ctx, const std::string& message, int exit_code) {
  ctx.err << "keypose: error: " << text::escape_controls(message) << usage_hint(ctx, exit_code) << '\n';
  return exit_code;
}

int write_failure_exit_code(const Error& error) {
  return error.code == ErrorCode::kIo ? kExitOutput : kExitBadInput;
}

int report_in(Context& ctx, std::string_view file, Error error) {
  if (error.file.empty()) error.file = std::string(file);
  return report(ctx, error, kExitBadInput);
}

void warn(Context& ctx, std::string_view file, std::string_view message) {
  ctx.err << "keypose: warning: " << text::escape_controls(file) << ": " << text::escape_controls(message)
          << '\n';
}

int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  Context ctx{out, err, {}, ::isatty(STDERR_FILENO) == 1, {}};
  CLI::App app{"keypose: key frames of human motion capture (BVH, ASF/AMC)", "keypose"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("keypose ") + kVersion);

  add_info_command(app, ctx);
  add_convert_command(app, ctx);
  add_compare_command(app, ctx);
  add_extract_command(app, ctx);
  add_similarity_command(app, ctx);
  add_render_command(app, ctx);
  add_report_command(app, ctx);
  add_batch_command(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help or --version: CLI11 prints the right page
      return app.exit(e, out, err);
    }
    // One line, as every error (docs/cli.md): CLI11's message may hold the user's own words
    // (an unknown option, a bad value) with newlines or escapes in them, and some of its messages
    // span lines; both are flattened.
    std::string flat = e.what();
    while (!flat.empty() && (flat.back() == '\n' || flat.back() == ' ')) flat.pop_back();
    for (std::size_t at = flat.find('\n'); at != std::string::npos; at = flat.find('\n', at + 2)) {
      flat.replace(at, 1, "; ");
    }
    const std::string message = text::escape_controls(flat);
    const std::string command =
        app.get_subcommands().empty() ? "" : " " + app.get_subcommands().front()->get_name();
    err << "keypose: error: " << message << " (run 'keypose" << command << " --help' for usage)\n";
    return kExitUsage;
  }
  if (!ctx.action) return kExitUsage;
  ctx.command = app.get_subcommands().front()->get_name();  // require_subcommand(1): there is one
  try {
    return ctx.action();
  } catch (const std::bad_alloc&) {
    // The readers bound what a file may declare by its size and report their own allocation
    // failures with the file's name; this is what is left: a valid input too large for this
    // machine's memory in a later stage. Bad input (2), not a crash.
    err << "keypose: error: out of memory processing the input (the motion is too large for this machine)\n";
    return kExitBadInput;
  }
}

}  // namespace keypose::cli
