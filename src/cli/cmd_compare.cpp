// keypose compare FILE [--keys N] [--json]: every selector at the same key count, side by side.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "cli.h"
#include "extract_common.h"
#include "option_checks.h"
#include "params_json.h"
#include "progress.h"
#include "keypose/position_error.h"
#include "../core/text.h"
#include "interrupt.h"

namespace keypose::cli {

namespace {

struct CompareOptions {
  std::string file;
  std::size_t keys = 0;  // 0: the cosine method's count at --alpha
  double alpha = 0.95;
  std::string interp = "linear";
  bool unwrap = false;
  std::uint64_t seed = 1;
  double unit_cm = 0;  // units: 0 detects it (detect_unit)
  std::vector<std::string> methods;  // empty: all
  bool keep_tpose = false;
  std::string skeleton;
  double fps = 0;
  bool json = false;
  std::string objective;         // --objective for the optimal row (empty: e)
  std::size_t max_segment = 0;   // --max-segment for the optimal row, --objective position only
};

ExtractCliOptions extract_options(const CompareOptions& o, const std::string& method, std::size_t keys) {
  ExtractCliOptions e;
  e.alpha = o.alpha;
  e.keep_tpose = o.keep_tpose;
  e.method = method;
  e.keys = keys;
  if (method == "optimal") {  // the other selectors have no objective to choose
    e.objective = o.objective;
    e.max_segment = o.max_segment;
  }
  e.interp = o.interp;
  e.unwrap = o.unwrap;
  e.seed = o.seed;
  e.skeleton = o.skeleton;
  e.fps = o.fps;
  return e;
}

int run_compare(Context& ctx, const CompareOptions& o) {
  if (o.unit_cm < 0.0) return report(ctx, fmt::format("--unit-cm must be > 0, got {}", o.unit_cm), kExitUsage);
  if (o.max_segment != 0 && o.objective != "position")
    return report(ctx, "--max-segment applies to --objective position only", kExitUsage);
  std::vector<std::string> methods = o.methods;
  if (methods.empty()) {
    for (const SelectorInfo& s : selectors()) methods.emplace_back(s.name);
  }
  for (const std::string& m : methods) {
    if (find_selector(m) == nullptr) return report(ctx, fmt::format("unknown method \"{}\"", m), kExitUsage);
  }
  // The budget: --keys, or what the paper's method keeps at alpha.
  const ExtractCliOptions base = extract_options(o, "cosine", 0);
  if (auto ok = to_extract_options(base); !ok) return report(ctx, ok.error(), kExitUsage);
  auto loaded = load_motion(o.file, to_load_options(base));
  if (!loaded) return report(ctx, loaded.error(), kExitBadInput);
  const UnitChoice unit = cli_unit(*loaded, o.unit_cm);  // units
  if (!unit.warning.empty()) warn(ctx, o.file, unit.warning);
  auto extract = [&](const ExtractCliOptions& cli) -> Result<Extraction> {
    auto options = to_extract_options(cli);
    if (!options) return std::unexpected(options.error());
    options->selection.unit_cm = unit.cm_per_unit;  // units
    auto ex = extract_keys(loaded->motion, *options);
    if (!ex) {
      Error e = ex.error();
      if (e.file.empty()) e.file = o.file;
      return std::unexpected(std::move(e));
    }
    return ex;
  };
  std::size_t keys = o.keys;
  if (keys == 0) {
    ElapsedStage stage(ctx, "keypose compare: the cosine method's key count");  // on a terminal
    auto cosine = extract(base);
    stage.done();
    if (!cosine) return report(ctx, cosine.error(), kExitBadInput);
    keys = cosine->selection.keys.size();
  }
  nlohmann::ordered_json j;
  j["file"] = o.file;
  j["keys"] = keys;
  j["keys_from"] = o.keys == 0 ? fmt::format("cosine at alpha {}", o.alpha) : std::string("--keys");
  j["interpolation"] = o.interp;
  j["unwrap"] = o.unwrap;
  j["unit_cm"] = unit.cm_per_unit;
  j["unit_source"] = unit_source_name(unit.source);  // units
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const std::string& m : methods) {
    const auto start = std::chrono::steady_clock::now();
    // Without --keys the cosine row is the paper's own run at alpha (its count is the budget);
    // a bisection to the same count could land on another alpha and other keys.
    ElapsedStage stage(ctx,
                       fmt::format("keypose compare: {} ({} of {})", m, rows.size() + 1, methods.size()));
    auto ex = extract(extract_options(o, m, (m == "cosine" && o.keys == 0) ? 0 : keys));
    stage.done();
    const auto stop = std::chrono::steady_clock::now();
    if (!ex) return report(ctx, ex.error(), kExitBadInput);
    if (j.find("frames") == j.end()) {
      j["frames"] = ex->analysed.frames;
      j["frames_in_file"] = ex->frames_in_file;
    }
    auto pos = position_error(ex->analysed, ex->reconstructed, {.unit_cm = unit.cm_per_unit});
    if (!pos) return report(ctx, pos.error(), kExitBadInput);
    nlohmann::ordered_json r;
    r["method"] = m;
    r["key_count"] = ex->selection.keys.size();
    r["compression_ratio_pct"] = ex->compression_ratio_pct();
    r["paper_E"] = ex->paper_E;
    r["feature_E"] = ex->feature_E;
    r["position_mean_cm"] = pos->mean_cm;
    r["position_rms_cm"] = pos->rms_cm;
    r["position_max_cm"] = pos->max_cm;
    r["position_p95_cm"] = pos->p95_cm;
    r["worst"] = {{"frame", ex->file_frame(pos->worst.frame)}, {"joint", pos->worst.joint_name}, {"cm", pos->worst.cm}};
    r["angle_mean_deg"] = pos->angle_mean_deg;
    r["angle_max_deg"] = pos->angle_max_deg;
    r["select_ms"] = ex->timing.select_ms;
    r["time_ms"] = std::chrono::duration<double, std::milli>(stop - start).count();
    r["params"] = params_json(ex->selection.params);  // counts as integers
    r["keys"] = ex->file_keys();
    rows.push_back(r);
  }
  j["methods"] = rows;
  const OutputSection printing;  // Ctrl-C: what is printed is printed whole (interrupt.h)
  if (o.json) {
    ctx.out << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print(ctx.out, "file: {}  frames: {}  keys: {} ({})  interpolation: {}\n",
             text::escape_controls(o.file), j["frames"].get<std::size_t>(), keys,
             j["keys_from"].get<std::string>(), o.interp);
  print_unit(ctx.out, unit);  // units
  fmt::print(ctx.out, "{:<9} {:>5} {:>8} {:>12} {:>10} {:>10} {:>10}\n", "method", "keys", "ratio%", "paper_E", "mean_cm",
             "max_cm", "time_ms");
  for (const auto& r : rows) {
    fmt::print(ctx.out, "{:<9} {:>5} {:>8.2f} {:>12.2f} {:>10.3f} {:>10.3f} {:>10.1f}\n", r["method"].get<std::string>(),
               r["key_count"].get<std::size_t>(), r["compression_ratio_pct"].get<double>(), r["paper_E"].get<double>(),
               r["position_mean_cm"].get<double>(), r["position_max_cm"].get<double>(), r["time_ms"].get<double>());
  }
  return kExitOk;
}

}  // namespace

void add_compare_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand("compare", "Every key selector at the same key count: keys, ratio, E, cm, time");
  cmd->add_option("file", opts->file, "BVH or AMC file")->required();
  cmd->add_option("--keys", opts->keys, "Key count for every method (default: the cosine method's count at --alpha)")
      ->check(whole_at_least(2));
  cmd->add_option("--alpha", opts->alpha, "Cosine threshold that sets the default key count")->default_val(0.95);
  cmd->add_option("--methods", opts->methods, "Only these methods, NAME,NAME (default: all)")->delimiter(',');
  cmd->add_option("--interp", opts->interp, "Reconstruction: linear (the paper's), slerp or cubic")
      ->check(CLI::IsMember({"linear", "slerp", "cubic"}))
      ->default_val("linear");
  cmd->add_flag("--unwrap", opts->unwrap, "Linear: unwrap Euler angles between keys");
  cmd->add_option("--seed", opts->seed, "Seed of the randomised selectors (kmeans, tsne, afsa, qpso)")->default_val(1);
  cmd->add_option("--unit-cm", opts->unit_cm,
                  "Centimetres per skeleton unit (default: detected from the file, docs/conventions.md \"Units\")")
      ->check(positive_finite());
  cmd->add_flag("--keep-tpose", opts->keep_tpose,
                "Analyse the leading synthetic frames too (the CMU T-pose frame 0, all-zero bind poses; skipped by "
                "default)");
  cmd->add_option("--objective", opts->objective,
                  "What the optimal row minimises: e (default) or position (cm; slow on long files)")
      ->check(CLI::IsMember({"e", "position"}));
  cmd->add_option("--max-segment", opts->max_segment,
                  "Optimal row with --objective position: at most N frames between two keys")
      ->check(whole_at_least(1));
  cmd->add_option("--skeleton", opts->skeleton, "ASF skeleton for AMC input");
  cmd->add_option("--fps", opts->fps, "Frame rate for AMC input (default 120, CMU)")->check(positive_finite());
  cmd->add_flag("--json", opts->json, "Print JSON {\"file\", \"keys\", \"methods\": [...]} (docs/cli.md)");
  cmd->callback([opts, &ctx] { ctx.action = [opts, &ctx] { return run_compare(ctx, *opts); }; });
}

}  // namespace keypose::cli
