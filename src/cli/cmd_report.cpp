// keypose report FILE -o report.html: one self-contained HTML page of an extraction (summary,
// key-pose strip, plots, and a player of the original and reconstructed motion).

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <numeric>
#include <ostream>
#include <string>
#include <vector>

#include "../core/text.h"
#include "cli.h"
#include "extract_common.h"
#include "input_guard.h"
#include "interrupt.h"
#include "keypose/gltf.h"
#include "keypose/io.h"
#include "keypose/position_error.h"
#include "keypose/render.h"
#include "keypose/report.h"
#include "keypose/result_json.h"
#include "keypose/select.h"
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

// The paper's E term of each frame, ||M1(i) - M2(i)||^2 over all channels (its mean is paper_E).
std::vector<double> per_frame_paper_error(const Motion& a, const Motion& b) {
  std::vector<double> out(a.frames, 0.0);
  for (std::size_t f = 0; f < a.frames && f < b.frames; ++f) {
    const auto x = a.frame(f);
    const auto y = b.frame(f);
    double sum = 0.0;
    for (std::size_t c = 0; c < x.size() && c < y.size(); ++c) sum += (x[c] - y[c]) * (x[c] - y[c]);
    out[f] = sum;
  }
  return out;
}

std::optional<double> param(const KeySelection& s, const std::string& name) {
  for (const auto& [n, v] : s.params) {
    if (n == name) return v;
  }
  return std::nullopt;
}

struct Comparison {
  std::vector<MethodSeries> series;     // paper E against key count, one per method
  std::vector<PlayerKeySet> lane_keys;  // each method's keys at lane_count keys (the player's lanes)
};

// paper_E of each method at each key count, on the same file and the same extraction options;
// and the keys each method picks at lane_count keys, for the player's timeline (an extra
// extraction when lane_count is not among counts). Methods named in skip_lane get no lane.
Result<Comparison> compare_methods(Context& ctx, const ExtractRun& run, const ExtractOptions& base,
                                   const std::vector<std::string>& methods,
                                   const std::vector<std::size_t>& counts, std::size_t lane_count,
                                   const std::string& skip_lane) {
  Comparison out;
  for (const std::string& method : methods) {
    MethodSeries s{method, {}};
    std::vector<std::size_t> runs = counts;
    const bool lane = method != skip_lane;
    if (lane && std::find(runs.begin(), runs.end(), lane_count) == runs.end()) runs.push_back(lane_count);
    for (std::size_t n : runs) {
      show_stage(ctx, fmt::format("keypose report: comparing {} at {} keys...", method, n));
      ExtractOptions opts = base;
      opts.method = method;
      opts.budget = KeyBudget::keys(n);
      opts.measure = {.position = false, .angles = false};  // the series plots E only
      auto ex = extract_keys(run.loaded, opts);
      if (!ex) {
        Error e = ex.error();
        e.message = fmt::format("--compare {} at {} keys: {}", method, n, e.message);
        return std::unexpected(e);
      }
      if (lane && n == lane_count) out.lane_keys.push_back({method, ex->selection.keys});
      if (std::find(counts.begin(), counts.end(), n) != counts.end()) {
        s.points.emplace_back(static_cast<double>(ex->selection.keys.size()), ex->paper_E);
      }
    }
    out.series.push_back(std::move(s));
  }
  show_stage(ctx, "");
  return out;
}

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
  auto run = load_and_extract(o.file, o.extract, {.loaded_motion = true});  // --compare extracts again
  show_stage(ctx, "");
  if (!run) return report(ctx, run.error().error, run.error().exit_code);
  const Extraction& ex = run->extraction;
  auto up_or = resolve_up(ex.analysed, *up_request);
  if (!up_or) return report_in(ctx, o.file, up_or.error());
  const UpChoice& up = *up_or;
  if (!up.warning.empty()) warn(ctx, o.file, up.warning);
  auto original_or = pose_track(ex.analysed, frame_progress(ctx, "keypose report: poses (original)"), up.up);
  if (!original_or) return report_in(ctx, o.file, original_or.error());
  const PoseTrack& original = *original_or;
  auto rebuilt_or =
      pose_track(ex.reconstructed, frame_progress(ctx, "keypose report: poses (reconstructed)"), up.up);
  if (!rebuilt_or) return report_in(ctx, o.file, rebuilt_or.error());
  const PoseTrack& rebuilt = *rebuilt_or;
  // The numbers of `keypose extract --json`, and the same measure per frame.
  const double unit_cm = ex.unit.cm_per_unit;  // units: --unit-cm, else detected
  if (!ex.unit.warning.empty()) warn(ctx, o.file, ex.unit.warning);
  const PositionError& position_err = *ex.position;
  const View resolved = resolve_view(original, *view);

  std::vector<std::size_t> file_frames(ex.analysed.frames);
  std::iota(file_frames.begin(), file_frames.end(), ex.first_frame);
  const auto& keys = ex.selection.keys;
  const std::string name = std::filesystem::path(o.file).filename().string();

  ReportContent content;
  content.title = fmt::format("keypose report: {}", name);
  content.subtitle = fmt::format("{} key frames of {} analysed frames by the {} method", keys.size(),
                                 ex.analysed.frames, ex.selection.method);
  std::vector<std::string> params;
  for (const auto& [n, v] : ex.selection.params) params.push_back(fmt::format("{} = {}", n, v));
  content.summary = {
      {"file", o.file},
      {"frames in the file", fmt::format("{}", ex.frames_in_file)},
      {"frames analysed",
       fmt::format("{} (file frames {} to {})", ex.analysed.frames, file_frames.front(), file_frames.back())},
      {"skipped frames", ex.skipped_frames.empty() ? std::string("none")
                         : ex.skipped_frames.size() == 1
                             ? fmt::format("{} (CMU T-pose)", fmt::join(ex.skipped_frames, ", "))
                             : skipped_text(ex.leading_synthetic)},
      {"frame time", fmt::format("{:.6g} s ({:.6g} fps)", ex.analysed.frame_time, ex.analysed.fps())},
      {"channels / feature dims", fmt::format("{} / {} (preset {})", ex.analysed.channels(), ex.features.dims,
                                              ex.features.preset.empty() ? "--exclude" : ex.features.preset)},
      {"method", params.empty() ? ex.selection.method
                                : fmt::format("{} ({})", ex.selection.method, fmt::join(params, ", "))},
      {"key frames",
       fmt::format("{}{}", keys.size(), ex.selection.last_key_added ? " (last frame added)" : "")},
      {"compression ratio", fmt::format("{:.2f} % of the analysed frames", ex.compression_ratio_pct())},
      {"paper E (all channels)", fmt::format("{:.6g}", ex.paper_E)},
      {"E over the feature dims", fmt::format("{:.6g}", ex.feature_E)},
      {"position error (cm)",
       fmt::format("mean {:.3f} cm, max {:.3f} cm{} over the joints after forward kinematics ({:.6g} cm per "
                   "skeleton unit, --unit-cm)",
                   position_err.mean_cm, position_err.max_cm,
                   fmt::format(" (frame {}, {})", ex.file_frame(position_err.worst.frame),
                               position_err.worst.joint_name),
                   unit_cm)},
      {"unit", unit_line(ex.unit)},  // units
      {"up axis", fmt::format("{} ({}){}", up_axis_name(up.up), up.automatic ? up.reason : "--up " + o.up,
                              facing_turn_note(up.up))},
      {"facing", fmt::format("turned {}° about the up axis to face the front camera, by {}", 90 * up.up.turns,
                             up.facing)},
      {"keys (file frames)", fmt::format("{}", fmt::join(ex.file_keys(), " "))},
  };
  content.result_json = extraction_json(
      ex,
      {.indent = -1, .batch_time_ms = std::nullopt, .run_record = std::nullopt, .gltf_record = std::nullopt});

  std::vector<StripPose> poses;
  for (std::size_t k : keys) {
    poses.push_back({k, file_frames[k], static_cast<double>(file_frames[k]) * ex.analysed.frame_time});
  }
  KeyStripOptions strip;
  strip.view = resolved;
  auto svg = key_strip_svg(original, poses, strip);
  if (!svg) {
    Error e = svg.error();
    e.file = o.file;
    return report(ctx, e, kExitBadInput);
  }
  content.key_strip_svg = std::move(*svg);
  content.key_strip_caption = fmt::format(
      "The {} key poses in the file's frame numbering, {} view, up {}, one scale for all, each centred on its own "
      "root's horizontal position (root translation removed so the poses sit side by side). Click a pose "
      "to show it in the player.",
      keys.size(), view_name(resolved), up_axis_name(up.up));

  auto similarity_or = similarity_to_current_key(ex.features, keys);
  if (!similarity_or) {
    Error e = similarity_or.error();
    e.file = o.file;
    return report(ctx, e, kExitBadInput);
  }
  const std::vector<double> similarity = std::move(*similarity_or);
  const std::optional<double> alpha =
      ex.selection.method == "cosine" ? param(ex.selection, "alpha") : std::nullopt;
  auto similarity_svg = similarity_plot_svg(similarity, file_frames, keys, alpha);
  if (!similarity_svg) return report_in(ctx, o.file, similarity_svg.error());
  content.figures.push_back(
      {std::move(*similarity_svg),
       alpha
           ? "Cosine similarity of each frame to the current key (paper Eq. 1 over the feature vector); a frame "
             "becomes a key where the similarity drops below alpha (Steps 2-4), and the curve starts again at 1."
           : "Cosine similarity of each frame to the last key before it (paper Eq. 1 over the feature vector)."});
  const std::vector<double> paper_terms = per_frame_paper_error(ex.analysed, ex.reconstructed);
  LinePlot paper_plot;
  paper_plot.title = "Paper error term per frame, ||M1(i) - M2(i)||^2 over all channels; keys marked";
  paper_plot.x_label = "frame (file numbering)";
  paper_plot.y_label = "squared difference";
  for (std::size_t r = 0; r < paper_terms.size(); ++r) {
    paper_plot.x.push_back(static_cast<double>(file_frames[r]));
    paper_plot.y.push_back(paper_terms[r]);
  }
  for (std::size_t k : keys) paper_plot.markers_x.push_back(static_cast<double>(file_frames[k]));
  auto paper_svg = line_plot_svg(paper_plot);
  if (!paper_svg) return report_in(ctx, o.file, paper_svg.error());
  auto position_svg =
      position_error_plot_svg(position_err.frame_mean_cm, position_err.frame_max_cm, file_frames, keys);
  if (!position_svg) return report_in(ctx, o.file, position_svg.error());
  content.figures.push_back(
      {std::move(*paper_svg),
       fmt::format(
           "The paper's E is the mean of this curve: {:.6g}. Zero at the keys, where the reconstruction "
           "equals the original.",
           ex.paper_E)});
  content.figures.push_back(
      {std::move(*position_svg),
       fmt::format(
           "Distance between the original and the reconstructed joint positions after forward kinematics, "
           "per frame: mean and max over the joints, in cm ({:.6g} cm per skeleton unit, --unit-cm). Over "
           "all frames: mean {:.3f} cm, max {:.3f} cm, the position_mean_cm and position_max_cm of "
           "`keypose extract --json`.",
           unit_cm, position_err.mean_cm, position_err.max_cm)});

  if (!o.compare.empty()) {
    std::vector<std::size_t> counts = o.compare_keys;
    if (counts.empty()) {
      // Half, the same and twice the key count of the main extraction, within [2, frames].
      const std::size_t k = keys.size();
      for (std::size_t n : {k / 2, k, 2 * k})
        counts.push_back(std::clamp<std::size_t>(n, 2, ex.analysed.frames));
      counts.erase(std::unique(counts.begin(), counts.end()), counts.end());
    }
    // The report's own method is always compared, first, whether or not --compare names it.
    std::vector<std::string> methods{ex.selection.method};
    for (const std::string& m : o.compare) {
      if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
    }
    auto comparison =
        compare_methods(ctx, *run, *base_options, methods, counts, keys.size(), ex.selection.method);
    if (!comparison) return report(ctx, comparison.error(), kExitBadInput);
    content.figures.push_back(
        {method_comparison_svg(comparison->series, "paper E"),
         fmt::format(
             "The paper's E of each method with a key budget of {} keys (--compare, --compare-keys; the "
             "report's method {} always included), same file and options. The player's timeline shows "
             "each other method's keys at {} keys.",
             fmt::join(counts, ", "), ex.selection.method, keys.size())});
    content.player.other_keys = std::move(comparison->lane_keys);
  }

  content.player.original = &original;
  content.player.reconstructed = &rebuilt;
  content.player.file_frames = file_frames;
  content.player.key_rows = keys;
  content.player.frame_time = ex.analysed.frame_time;
  content.player.view = resolved;
  content.player.decimals = o.decimals;
  content.player.method = ex.selection.method;
  content.player.interpolation = ex.reconstruct.interpolation;
  auto gltf = report_gltf(run->extraction);
  if (!gltf) return report(ctx, gltf.error(), kExitBadInput);
  content.gltf = std::move(*gltf);

  show_stage(ctx, "keypose report: writing...");
  auto html = report_html(content);
  show_stage(ctx, "");
  if (!html) {
    Error e = html.error();
    e.file = o.file;
    return report(ctx, e, kExitBadInput);
  }
  const OutputSection writing;  // Ctrl-C: these outputs are written whole or not at all (interrupt.h)
  if (auto ok = write_file_atomic(o.output, *html); !ok) return report(ctx, ok.error(), kExitOutput);
  fmt::print(ctx.out, "{}: {} key frames of {} frames, {} bytes\n", text::escape_controls(o.output),
             keys.size(), ex.analysed.frames, html->size());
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
