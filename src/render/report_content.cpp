// extraction_report (keypose/report.h): the content of the report page of an extraction, the one
// place that decides what `keypose report` and the Python package's write_report show.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "keypose/compare.h"
#include "keypose/metrics.h"
#include "keypose/report.h"
#include "keypose/result_json.h"
#include "keypose/selectors.h"

namespace keypose {

namespace {

void show(const ReportProgress& progress, const std::string& text) {
  if (progress.stage) progress.stage(text);
}

ProgressFn frames_of(const ReportProgress& progress, const std::string& label) {
  return progress.frames ? progress.frames(label) : ProgressFn{};
}

// An error of a stage, located in the extraction's file when it names none.
Error located(Error e, const Extraction& ex) {
  if (e.file.empty()) e.file = ex.source_file;
  return e;
}

std::optional<double> param(const KeySelection& s, const std::string& name) {
  for (const auto& [n, v] : s.params) {
    if (n == name) return v;
  }
  return std::nullopt;
}

Result<void> check_request(const Extraction& ex, const ReportRequest& r) {
  if (!ex.position)
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "the report needs the extraction's position error");
  if (r.decimals < 0 || r.decimals > 6)
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("decimals must be 0..6, not {}", r.decimals));
  for (const std::string& m : r.compare_methods) {
    if (find_selector(m) == nullptr) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("compare_methods: unknown method \"{}\" (known: {})", m, selector_names()));
    }
  }
  for (std::size_t n : r.compare_keys) {
    if (n < 2)
      return fail(ErrorCode::kInvalidArgument, "", 0, 0, fmt::format("compare_keys: {} is below 2", n));
  }
  if (!r.compare_methods.empty() && r.source == nullptr)
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                "compare_methods: the comparison needs the source motion");
  return {};
}

struct MethodComparison {
  std::vector<MethodSeries> series;     // paper E against key count, one per method
  std::vector<PlayerKeySet> lane_keys;  // each other method's keys at the extraction's key count
  std::vector<std::size_t> counts;      // the key counts compared
};

// paper_E of each method at each key count by compare_selectors, on the same motion with the same
// options and unit; and each other method's keys at the extraction's key count, for the player's
// lanes (an extra run when that count is not among the compared ones).
Result<MethodComparison> compare_methods(const Extraction& ex, const ReportRequest& r) {
  MethodComparison out;
  const std::size_t lane_count = ex.selection.keys.size();
  out.counts = r.compare_keys;
  if (out.counts.empty()) {
    // Half, the same and twice the key count of the extraction, within [2, frames].
    for (std::size_t n : {lane_count / 2, lane_count, 2 * lane_count})
      out.counts.push_back(std::clamp<std::size_t>(n, 2, ex.analysed.frames));
    out.counts.erase(std::unique(out.counts.begin(), out.counts.end()), out.counts.end());
  }
  // The extraction's own method is always compared, first, whether or not the request names it.
  std::vector<std::string> methods{ex.selection.method};
  for (const std::string& m : r.compare_methods) {
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
  }
  for (const std::string& method : methods) {
    MethodSeries s{method, {}};
    std::vector<std::size_t> runs = out.counts;
    const bool lane = method != ex.selection.method;  // the extraction's keys are the main lane
    if (lane && std::find(runs.begin(), runs.end(), lane_count) == runs.end()) runs.push_back(lane_count);
    for (std::size_t n : runs) {
      show(r.progress, fmt::format("keypose report: comparing {} at {} keys...", method, n));
      CompareOptions options;
      options.base = r.options;
      options.keys = n;
      options.methods = {method};
      options.unit = ex.unit;
      options.paper_error_only = true;  // the series plots E alone
      auto c = compare_selectors(*r.source, options);
      if (!c) {
        Error e = c.error();
        e.message = fmt::format("comparing {} at {} keys: {}", method, n, e.message);
        return std::unexpected(std::move(e));
      }
      const KeySelection& selection = c->rows.front().selection;
      if (lane && n == lane_count) out.lane_keys.push_back({method, selection.keys});
      if (std::find(out.counts.begin(), out.counts.end(), n) != out.counts.end())
        s.points.emplace_back(static_cast<double>(selection.keys.size()), c->rows.front().paper_E);
    }
    out.series.push_back(std::move(s));
  }
  show(r.progress, "");
  return out;
}

std::vector<ReportSummaryRow> summary_rows(const Extraction& ex, const UpChoice& up, UpRequest up_request,
                                           const std::vector<std::size_t>& file_frames) {
  const auto& keys = ex.selection.keys;
  const PositionError& position_err = *ex.position;
  std::vector<std::string> params;
  for (const auto& [n, v] : ex.selection.params) params.push_back(fmt::format("{} = {}", n, v));
  return {
      {"file", ex.source_file},
      {"frames in the file", fmt::format("{}", ex.frames_in_file)},
      {"frames analysed",
       fmt::format("{} (file frames {} to {})", ex.analysed.frames, file_frames.front(), file_frames.back())},
      {"skipped frames", ex.skipped_frames.empty() ? std::string("none")
                         : ex.skipped_frames.size() == 1
                             ? fmt::format("{} (CMU T-pose)", fmt::join(ex.skipped_frames, ", "))
                             : synthetic_frames_text(ex.leading_synthetic)},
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
                   ex.unit.cm_per_unit)},
      {"unit", unit_line(ex.unit)},
      {"up axis", fmt::format("{} ({}){}", up_axis_name(up.up),
                              up.automatic ? up.reason : fmt::format("--up {}", up_request_name(up_request)),
                              facing_turn_note(up.up))},
      {"facing", fmt::format("turned {}° about the up axis to face the front camera, by {}", 90 * up.up.turns,
                             up.facing)},
      {"keys (file frames)", fmt::format("{}", fmt::join(ex.file_keys(), " "))},
  };
}

// The plots under the strip: similarity to the current key, the paper's E term per frame, and
// the position error per frame.
Result<std::vector<ReportFigure>> error_figures(const Extraction& ex,
                                                const std::vector<std::size_t>& file_frames) {
  const auto& keys = ex.selection.keys;
  const PositionError& position_err = *ex.position;
  std::vector<ReportFigure> figures;
  auto similarity = similarity_to_current_key(ex.features, keys);
  if (!similarity) return std::unexpected(similarity.error());
  const std::optional<double> alpha =
      ex.selection.method == "cosine" ? param(ex.selection, "alpha") : std::nullopt;
  auto similarity_svg = similarity_plot_svg(*similarity, file_frames, keys, alpha);
  if (!similarity_svg) return std::unexpected(similarity_svg.error());
  figures.push_back(
      {std::move(*similarity_svg),
       alpha
           ? "Cosine similarity of each frame to the current key (paper Eq. 1 over the feature vector); a frame "
             "becomes a key where the similarity drops below alpha (Steps 2-4), and the curve starts again at 1."
           : "Cosine similarity of each frame to the last key before it (paper Eq. 1 over the feature vector)."});
  auto paper_terms = paper_error_per_frame(ex.analysed, ex.reconstructed);
  if (!paper_terms) return std::unexpected(paper_terms.error());
  LinePlot paper_plot;
  paper_plot.title = "Paper error term per frame, ||M1(i) - M2(i)||^2 over all channels; keys marked";
  paper_plot.x_label = "frame (file numbering)";
  paper_plot.y_label = "squared difference";
  for (std::size_t r = 0; r < paper_terms->size(); ++r) {
    paper_plot.x.push_back(static_cast<double>(file_frames[r]));
    paper_plot.y.push_back((*paper_terms)[r]);
  }
  for (std::size_t k : keys) paper_plot.markers_x.push_back(static_cast<double>(file_frames[k]));
  auto paper_svg = line_plot_svg(paper_plot);
  if (!paper_svg) return std::unexpected(paper_svg.error());
  auto position_svg =
      position_error_plot_svg(position_err.frame_mean_cm, position_err.frame_max_cm, file_frames, keys);
  if (!position_svg) return std::unexpected(position_svg.error());
  figures.push_back(
      {std::move(*paper_svg),
       fmt::format(
           "The paper's E is the mean of this curve: {:.6g}. Zero at the keys, where the reconstruction "
           "equals the original.",
           ex.paper_E)});
  figures.push_back(
      {std::move(*position_svg),
       fmt::format(
           "Distance between the original and the reconstructed joint positions after forward kinematics, "
           "per frame: mean and max over the joints, in cm ({:.6g} cm per skeleton unit, --unit-cm). Over "
           "all frames: mean {:.3f} cm, max {:.3f} cm, the position_mean_cm and position_max_cm of "
           "`keypose extract --json`.",
           ex.unit.cm_per_unit, position_err.mean_cm, position_err.max_cm)});
  return figures;
}

Result<ExtractionReport> report_impl(const Extraction& ex, const ReportRequest& r) {
  if (auto ok = check_request(ex, r); !ok) return std::unexpected(ok.error());
  ExtractionReport out;
  auto up_or = resolve_up(ex.analysed, r.up);
  if (!up_or) return std::unexpected(up_or.error());
  const UpChoice& up = *up_or;
  if (!up.warning.empty()) out.warnings.push_back(up.warning);
  auto original = pose_track(ex.analysed, frames_of(r.progress, "keypose report: poses (original)"), up.up);
  if (!original) return std::unexpected(original.error());
  auto rebuilt =
      pose_track(ex.reconstructed, frames_of(r.progress, "keypose report: poses (reconstructed)"), up.up);
  if (!rebuilt) return std::unexpected(rebuilt.error());
  if (!ex.unit.warning.empty()) out.warnings.push_back(ex.unit.warning);
  const View view = resolve_view(*original, r.view);

  std::vector<std::size_t> file_frames(ex.analysed.frames);
  std::iota(file_frames.begin(), file_frames.end(), ex.first_frame);
  const auto& keys = ex.selection.keys;
  const std::string name = ex.source_file.empty() || ex.source_file == "-"
                               ? std::string("motion")
                               : std::filesystem::path(ex.source_file).filename().string();

  ReportContent content;
  content.title = r.title.empty() ? fmt::format("keypose report: {}", name) : r.title;
  content.subtitle = fmt::format("{} key frames of {} analysed frames by the {} method", keys.size(),
                                 ex.analysed.frames, ex.selection.method);
  content.summary = summary_rows(ex, up, r.up, file_frames);
  content.result_json = extraction_json(
      ex,
      {.indent = -1, .batch_time_ms = std::nullopt, .run_record = std::nullopt, .gltf_record = std::nullopt});

  std::vector<StripPose> poses;
  for (std::size_t k : keys) {
    poses.push_back({k, file_frames[k], static_cast<double>(file_frames[k]) * ex.analysed.frame_time});
  }
  KeyStripOptions strip;
  strip.view = view;
  auto svg = key_strip_svg(*original, poses, strip);
  if (!svg) return std::unexpected(svg.error());
  content.key_strip_svg = std::move(*svg);
  content.key_strip_caption = fmt::format(
      "The {} key poses in the file's frame numbering, {} view, up {}, one scale for all, each centred on its own "
      "root's horizontal position (root translation removed so the poses sit side by side). Click a pose "
      "to show it in the player.",
      keys.size(), view_name(view), up_axis_name(up.up));
  auto figures = error_figures(ex, file_frames);
  if (!figures) return std::unexpected(figures.error());
  content.figures = std::move(*figures);

  if (!r.compare_methods.empty()) {
    auto comparison = compare_methods(ex, r);
    if (!comparison) return std::unexpected(comparison.error());
    content.figures.push_back(
        {method_comparison_svg(comparison->series, "paper E"),
         fmt::format(
             "The paper's E of each method with a key budget of {} keys (--compare, --compare-keys; the "
             "report's method {} always included), same file and options. The player's timeline shows "
             "each other method's keys at {} keys.",
             fmt::join(comparison->counts, ", "), ex.selection.method, keys.size())});
    content.player.other_keys = std::move(comparison->lane_keys);
  }

  content.player.original = &*original;
  content.player.reconstructed = &*rebuilt;
  content.player.file_frames = file_frames;
  content.player.key_rows = keys;
  content.player.frame_time = ex.analysed.frame_time;
  content.player.view = view;
  content.player.decimals = r.decimals;
  content.player.method = ex.selection.method;
  content.player.interpolation = ex.reconstruct.interpolation;
  auto gltf = report_gltf(ex);
  if (!gltf) return std::unexpected(gltf.error());
  content.gltf = std::move(*gltf);

  show(r.progress, "keypose report: writing...");
  auto html = report_html(content);
  show(r.progress, "");
  if (!html) return std::unexpected(html.error());
  out.html = std::move(*html);
  return out;
}

}  // namespace

Result<ExtractionReport> extraction_report(const Extraction& ex, const ReportRequest& request) {
  auto out = report_impl(ex, request);
  if (!out) return std::unexpected(located(out.error(), ex));
  return out;
}

}  // namespace keypose
