#include "cli.h"

#include <unistd.h>

#include <ostream>

namespace keypose::cli {

int report(Context& ctx, const Error& error, int exit_code) {
  ctx.err << "keypose: error: " << error.located_message() << '\n';
  return exit_code;
}

int report(Context& ctx, const std::string& message, int exit_code) {
  ctx.err << "keypose: error: " << message << '\n';
  return exit_code;
}

int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  Context ctx{out, err, {}, ::isatty(STDERR_FILENO) == 1};
  CLI::App app{"keypose: key frames of human motion capture (BVH, ASF/AMC)", "keypose"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "keypose 0.1.0");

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
    err << "keypose: error: " << e.what() << '\n';
    err << "run 'keypose" << (app.get_subcommands().empty() ? "" : " " + app.get_subcommands().front()->get_name())
        << " --help' for usage\n";
    return kExitUsage;
  }
  if (!ctx.action) return kExitUsage;
  return ctx.action();
}

}  // namespace keypose::cli
