// keypose report FILE -o report.html: one self-contained HTML page of an extraction (summary,
// key-pose strip, plots, and a player of the original and reconstructed motion).

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "cli.h"
#include "core/text.h"
#include "extract_common.h"
#include "input_guard.h"
#include "interrupt.h"
#include "keypose/io.h"
#include "keypose/report.h"
#include "keypose/selectors.h"
#include "option_checks.h"
#include "output_extension.h"
#include "progress.h"
#include "up_option.h"

namespace keypose::cli {

namespace {

struct ReportCommandOptions {
  std::string file;
  ExtractCliOptions extract;
  std::string output;
  std::string view = "auto";
  std::string up = "auto";
  int decimals = 2;
  std::vector<std::string> compare;       // --compare METHOD,METHOD
  std::vector<std::size_t> compare_keys;  // --compare-keys N,N (default: k/2, k, 2k)
};

// Flags -> ReportRequest -> extraction_report (keypose/report.h, which decides the page) -> the file.
int run_report(Context& ctx, const ReportCommandOptions& o) {
  auto base_options = to_extract_options(o.extract);
  if (!base_options) return report(ctx, base_options.error(), kExitUsage);
  for (const std::string& m : o.compare) {
    if (find_selector(m) == nullptr)
      return report(ctx, fmt::format("--compare: unknown method \"{}\"", m), kExitUsage);
  }
  const auto view = parse_view(o.view);
  if (!view)
    return report(ctx, fmt::format("--view must be front, side or auto, not \"{}\"", o.view), kExitUsage);
  const auto up_request = parse_up(o.up);
  if (!up_request) return report(ctx, fmt::format("--up must be auto, y or z, not \"{}\"", o.up), kExitUsage);
  std::vector<std::filesystem::path> inputs{o.file};
  if (!o.extract.skeleton.empty()) inputs.emplace_back(o.extract.skeleton);
  if (auto ok = refuse_overwriting_inputs(o.output, inputs); !ok) return report(ctx, ok.error(), kExitUsage);
  if (auto bad = wrong_extension("-o", o.output, {".html", ".htm"})) return report(ctx, *bad, kExitUsage);

  show_stage(ctx, "keypose report: extracting keys...");
  // --compare extracts again from the whole file.
  auto run = load_and_extract(o.file, o.extract, {.loaded_motion = !o.compare.empty()});
  show_stage(ctx, "");
  if (!run) return report(ctx, run.error().error, run.error().exit_code);

  ReportRequest request;
  request.view = *view;
  request.up = *up_request;
  request.decimals = o.decimals;
  request.compare_methods = o.compare;
  request.compare_keys = o.compare_keys;
  request.source = &run->loaded.motion;
  request.options = *base_options;
  request.progress.stage = [&ctx](const std::string& text) { show_stage(ctx, text); };
  request.progress.frames = [&ctx](const std::string& label) { return frame_progress(ctx, label); };
  auto page = extraction_report(run->extraction, request);
  if (!page) return report_in(ctx, o.file, page.error());
  for (const std::string& w : page->warnings) warn(ctx, o.file, w);

  const OutputSection writing;  // Ctrl-C: these outputs are written whole or not at all (interrupt.h)
  if (auto ok = write_file_atomic(o.output, page->html); !ok) return report(ctx, ok.error(), kExitOutput);
  fmt::print(ctx.out, "{}: {} key frames of {} frames, {} bytes\n", text::escape_controls(o.output),
             run->extraction.selection.keys.size(), run->extraction.analysed.frames, page->html.size());
  return kExitOk;
}

}  // namespace

void add_report_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<ReportCommandOptions>();
  CLI::App* cmd =
      app.add_subcommand("report", "Write one self-contained HTML report: summary, key poses, plots, player");
  cmd->add_option("file", opts->file, "BVH or AMC file")->required();
  cmd->add_option("-o,--output", opts->output, "HTML file to write")->required();
  cmd->add_option("--view", opts->view, "Camera of the strip and the player: front, side or auto")
      ->capture_default_str();
  add_up_option(*cmd, opts->up);
  cmd->add_option("--decimals", opts->decimals, "Digits kept of each embedded coordinate")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  cmd->add_option(
         "--compare", opts->compare,
         "Also plot paper E against key count for these methods and the report's own, and show their "
         "keys in the player")
      ->delimiter(',');
  cmd->add_option("--compare-keys", opts->compare_keys,
                  "Key counts for --compare (default: half, the same and twice the key count)")
      ->delimiter(',')
      ->check(whole_at_least(2));
  add_extract_options(*cmd, opts->extract);
  cmd->callback([opts, &ctx] { ctx.action = [opts, &ctx] { return run_report(ctx, *opts); }; });
}

}  // namespace keypose::cli
