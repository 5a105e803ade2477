// keypose render FILE -o keys.svg|keys.png [--png keys.png] [--view front|side|auto] [--up auto|y|z]: the key
// poses of an extraction side by side as stick figures (the paper's Figures 2-6 show key poses this way).

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "core/text.h"
#include "extract_common.h"
#include "input_guard.h"
#include "interrupt.h"
#include "keypose/io.h"
#include "keypose/render.h"
#include "option_checks.h"
#include "output_extension.h"
#include "output_paths.h"
#include "progress.h"
#include "up_option.h"

namespace keypose::cli {

namespace {

struct RenderCommandOptions {
  std::string file;
  ExtractCliOptions extract;
  std::string output;
  std::string png;
  std::string view = "auto";
  std::string up = "auto";
  std::size_t per_row = 10;
  double height = 160;
};

int run_render(Context& ctx, const RenderCommandOptions& o) {
  if (auto opts = to_extract_options(o.extract); !opts) return report(ctx, opts.error(), kExitUsage);
  const auto view = parse_view(o.view);
  if (!view)
    return report(ctx, fmt::format("--view must be front, side or auto, not \"{}\"", o.view), kExitUsage);
  const auto up_request = parse_up(o.up);
  if (!up_request) return report(ctx, fmt::format("--up must be auto, y or z, not \"{}\"", o.up), kExitUsage);
  std::vector<std::filesystem::path> inputs{o.file};
  if (!o.extract.skeleton.empty()) inputs.emplace_back(o.extract.skeleton);
  for (const std::string* out : {&o.output, &o.png}) {
    if (out->empty()) continue;
    if (auto ok = refuse_overwriting_inputs(*out, inputs); !ok) return report(ctx, ok.error(), kExitUsage);
  }
  const NamedOutput outputs[] = {{"-o", o.output}, {"--png", o.png}};
  if (auto ok = refuse_repeated_outputs(outputs); !ok) return report(ctx, ok.error(), kExitUsage);
  // -o x.png writes a PNG (through rsvg-convert, the SVG kept only in memory); -o x.svg
  // the SVG, and --png a PNG beside it. Any other name is a usage error, never SVG text in it.
  if (auto bad = wrong_extension("-o", o.output, {".svg", ".png"})) return report(ctx, *bad, kExitUsage);
  const bool png_only = lower_extension_of(o.output) == ".png";
  if (!o.png.empty()) {
    if (auto bad = wrong_extension("--png", o.png, {".png"})) return report(ctx, *bad, kExitUsage);
    if (png_only)
      return report(ctx, "--png is for an SVG -o; -o " + o.output + " already writes a PNG", kExitUsage);
  }
  const std::string png_path = png_only ? o.output : o.png;
  // Before any work: a PNG that cannot be made is an output failure the user can fix first.
  if (!png_path.empty() && !have_rsvg_convert()) {
    return report(
        ctx,
        fmt::format("{}: rsvg-convert not found on PATH (install the Debian package librsvg2-bin)", png_path),
        kExitOutput);
  }
  show_stage(ctx, "keypose render: extracting keys...");
  auto run = load_and_extract(o.file, o.extract, {.position_error = false});  // the strip shows poses only
  show_stage(ctx, "");
  if (!run) return report(ctx, run.error().error, run.error().exit_code);
  const Extraction& ex = run->extraction;
  auto up_or = resolve_up(ex.analysed, *up_request);
  if (!up_or) return report_in(ctx, o.file, up_or.error());
  const UpChoice& up = *up_or;
  if (!up.warning.empty()) warn(ctx, o.file, up.warning);
  auto track_or = pose_track(ex.analysed, frame_progress(ctx, "keypose render: forward kinematics"), up.up);
  if (!track_or) return report_in(ctx, o.file, track_or.error());
  const PoseTrack& track = *track_or;
  std::vector<StripPose> poses;
  for (std::size_t k : ex.selection.keys) {
    const std::size_t f = ex.file_frame(k);
    poses.push_back({k, f, static_cast<double>(f) * ex.analysed.frame_time});
  }
  KeyStripOptions strip;
  strip.view = *view;
  strip.per_row = o.per_row;
  strip.figure_height_px = o.height;
  strip.title =
      fmt::format("{}: {} key poses of {} frames ({})", std::filesystem::path(o.file).filename().string(),
                  poses.size(), ex.analysed.frames, ex.selection.method);
  auto svg = key_strip_svg(track, poses, strip);
  if (!svg) {
    Error e = svg.error();
    e.file = o.file;
    return report(ctx, e, kExitBadInput);
  }
  // Both outputs, or neither: the PNG is drawn from the SVG in memory, then each is staged beside
  // its path and renamed into place together (io.h, OutputTransaction).
  std::optional<std::string> png;
  if (!png_path.empty()) {
    show_stage(ctx, "keypose render: rsvg-convert...");
    auto drawn = png_from_svg(*svg, png_path);
    show_stage(ctx, "");
    if (!drawn) return report(ctx, drawn.error(), kExitOutput);
    png = std::move(*drawn);
  }
  const OutputSection writing;  // Ctrl-C: these outputs are written whole or not at all (interrupt.h)
  OutputTransaction outputs_of_render;
  if (!png_only) {
    if (auto ok = outputs_of_render.stage(o.output, *svg); !ok) return report(ctx, ok.error(), kExitOutput);
  }
  if (png) {
    if (auto ok = outputs_of_render.stage(png_path, *png); !ok) return report(ctx, ok.error(), kExitOutput);
  }
  if (auto ok = outputs_of_render.commit(); !ok) return report(ctx, ok.error(), kExitOutput);
  fmt::print(ctx.out, "{}: {} key poses, {} view, up {}{}{}{}\n", text::escape_controls(o.output),
             poses.size(), view_name(resolve_view(track, *view)), up_axis_name(up.up),
             up.automatic ? " (auto)" : "", facing_turn_note(up.up),
             o.png.empty() ? "" : fmt::format(", PNG {}", text::escape_controls(o.png)));
  return kExitOk;
}

}  // namespace

void add_render_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<RenderCommandOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Draw the key poses side by side as stick figures (SVG, PNG)");
  cmd->add_option("file", opts->file, "BVH or AMC file")->required();
  cmd->add_option("-o,--output", opts->output,
                  "File to write: .svg, or .png (drawn through rsvg-convert, Debian librsvg2-bin)")
      ->required();
  cmd->add_option("--png", opts->png,
                  "With an .svg -o, also write this PNG (needs rsvg-convert, Debian librsvg2-bin)");
  cmd->add_option("--view", opts->view,
                  "Camera: front (looking along -Z), side (from +X) or auto (across the larger "
                  "horizontal spread of the motion)")
      ->capture_default_str();
  add_up_option(*cmd, opts->up);
  cmd->add_option("--per-row", opts->per_row, "Poses per row before wrapping (0: one row)")
      ->capture_default_str();
  cmd->add_option("--height", opts->height, "Pixels for the motion's whole height (one scale for all poses)")
      ->check(finite_in(10.0, 4000.0))
      ->capture_default_str();
  add_extract_options(*cmd, opts->extract);
  cmd->callback([opts, &ctx] { ctx.action = [opts, &ctx] { return run_render(ctx, *opts); }; });
}

}  // namespace keypose::cli
