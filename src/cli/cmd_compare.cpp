// keypose compare FILE [--keys N] [--json]: every selector at the same key count, side by side.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "core/text.h"
#include "extract_common.h"
#include "interrupt.h"
#include "keypose/compare.h"
#include "keypose/field_names.h"
#include "keypose/result_json.h"
#include "keypose/selectors.h"
#include "keypose/units.h"
#include "option_checks.h"
#include "progress.h"

namespace keypose::cli {

namespace {

struct CompareOptions {
  std::string file;
  std::optional<std::int64_t> keys;  // not given: the cosine method's count at --alpha
  double alpha = 0.95;
  std::string interp = "linear";
  bool unwrap = false;
  std::uint64_t seed = 1;
  std::optional<double> unit_cm;     // not given: detected (detect_unit)
  std::vector<std::string> methods;  // empty: all
  bool keep_tpose = false;
  std::string skeleton;
  double fps = 0;
  std::string animation;
  bool json = false;
  std::optional<std::string> objective;     // --objective for the optimal row (not given: e)
  std::optional<std::int64_t> max_segment;  // --max-segment for the optimal row, --objective position only
  std::optional<std::int64_t> threads;      // --threads (not given: the machine's CPUs)
};

int run_compare(Context& ctx, const CompareOptions& o) {
  // The flags as the library's settings, one to one (left out: unset); every rule of their values
  // and of which goes with which is the library's (compare_options_from), its error with the
  // settings' fields named as the flags that set them.
  CompareSettings settings;
  settings.keys = o.keys;
  settings.methods = o.methods;
  settings.alpha = o.alpha;
  settings.interp = o.interp;
  settings.unwrap = o.unwrap;
  settings.seed = o.seed;
  settings.keep_tpose = o.keep_tpose;
  settings.unit_cm = o.unit_cm;
  settings.objective = o.objective;
  settings.max_segment = o.max_segment;
  settings.threads = o.threads;
  static constexpr FieldName kFlagOf[] = {{"keys", "--keys"},           {"methods", "--methods"},
                                          {"alpha", "--alpha"},         {"interp", "--interp"},
                                          {"seed", "--seed"},           {"unit_cm", "--unit-cm"},
                                          {"objective", "--objective"}, {"max_segment", "--max-segment"},
                                          {"threads", "--threads"}};
  auto checked = compare_options_from(settings);
  if (!checked) {
    Error e = checked.error();
    for (const FieldName& name : kFlagOf)
      if (e.field == name.field) e.field = name.name;
    e.message = rename_fields(e.message, kFlagOf);
    return report(ctx, e, kExitUsage);
  }
  ExtractCliOptions cli;  // the input options of the file, as extract reads them
  cli.skeleton = o.skeleton;
  cli.fps = o.fps;
  cli.animation = o.animation;
  auto loaded = load_motion(o.file, to_load_options(cli));
  if (!loaded) return report(ctx, loaded.error(), kExitBadInput);
  keypose::CompareOptions options = *std::move(checked);
  // The unit's warning comes first, also when a row then fails; the rows use this unit.
  auto unit = resolve_unit(*loaded, options.base.unit.user_cm_per_unit);
  if (!unit) return report_in(ctx, o.file, unit.error());
  if (!unit->warning.empty()) warn(ctx, o.file, unit->warning);
  options.unit = *unit;
  // On a terminal: the method being run and how many are left, with its seconds.
  const std::size_t rows = o.methods.empty() ? selectors().size() : o.methods.size();
  ElapsedStage stage(ctx, fmt::format("keypose compare: {} method{}{}", rows, rows == 1 ? "" : "s",
                                      o.keys ? "" : ", keys from the cosine method"));
  options.before_row = [&stage](std::size_t row, std::size_t total, const std::string& method) {
    stage.start(fmt::format("keypose compare: {} ({} of {})", method, row + 1, total));
  };
  auto c = compare_selectors(*loaded, options);
  stage.done();
  if (!c) return report(ctx, c.error(), kExitBadInput);
  const OutputSection printing;  // Ctrl-C: what is printed is printed whole (interrupt.h)
  if (o.json) {
    ctx.out << comparison_json(*c) << '\n';
    return kExitOk;
  }
  using text::escape_controls;  // the file name as given, safe for a terminal
  fmt::print(ctx.out, "file: {}  frames: {}  keys: {} ({})  interpolation: {}\n", escape_controls(o.file),
             c->frames, c->keys,
             c->keys_given ? std::string("--keys") : fmt::format("cosine at alpha {}", c->alpha), o.interp);
  print_unit(ctx.out, c->unit);  // units
  fmt::print(ctx.out, "{:<9} {:>5} {:>8} {:>12} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "method", "keys",
             "ratio%", "paper_E", "mean_cm", "max_cm", "slide_cms", "contact_cm", "time_ms");
  for (const CompareRow& r : c->rows) {
    // The foot slide columns read "-" on a figure without feet.
    const auto slide = [&](auto field) {
      return r.foot_slide ? fmt::format("{:.3f}", (*r.foot_slide).*field) : std::string("-");
    };
    fmt::print(ctx.out, "{:<9} {:>5} {:>8.2f} {:>12.2f} {:>10.3f} {:>10.3f} {:>10} {:>10} {:>10.1f}\n",
               r.method, r.selection.keys.size(), r.compression_ratio_pct, r.paper_E, r.position.mean_cm,
               r.position.max_cm, slide(&FootSlide::reconstruction_cm_per_s),
               slide(&FootSlide::max_contact_error_cm), r.time_ms);
  }
  return kExitOk;
}

}  // namespace

void add_compare_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<CompareOptions>();
  CLI::App* cmd =
      app.add_subcommand("compare", "Every key selector at the same key count: keys, ratio, E, cm, time");
  cmd->add_option("file", opts->file, "BVH or AMC file")->required();
  cmd->add_option("--keys", opts->keys,
                  "Key count for every method (default: the cosine method's count at --alpha)")
      ->type_name(range_type_name("keys"));  // the values' ranges are the library's to check
  cmd->add_option("--alpha", opts->alpha, "Cosine threshold that sets the default key count")
      ->default_val(0.95);
  cmd->add_option("--methods", opts->methods, "Only these methods, NAME,NAME (default: all)")->delimiter(',');
  // --interp and --objective: their names are the library's to check (compare_options_from).
  cmd->add_option("--interp", opts->interp, "Reconstruction: linear (the paper's), slerp, cubic or nlerp")
      ->type_name(interpolation_type_name())
      ->default_val("linear");
  cmd->add_flag("--unwrap", opts->unwrap, "Linear: unwrap Euler angles between keys");
  cmd->add_option("--seed", opts->seed, "Seed of the randomised selectors (kmeans, tsne, afsa, qpso)")
      ->default_val(1);
  cmd->add_option(
         "--unit-cm", opts->unit_cm,
         "Centimetres per skeleton unit (default: detected from the file, docs/conventions.md \"Units\")")
      ->type_name(range_type_name("unit_cm"));
  cmd->add_flag(
      "--keep-tpose", opts->keep_tpose,
      "Analyse the leading synthetic frames too (the CMU T-pose frame 0, all-zero bind poses; skipped by "
      "default)");
  cmd->add_option("--objective", opts->objective,
                  "What the optimal row minimises: e (default) or position (cm; slow on long files)")
      ->type_name(kObjectiveTypeName);
  cmd->add_option("--max-segment", opts->max_segment,
                  "Optimal row with --objective position: at most N frames between two keys")
      ->type_name(range_type_name("max_segment"));
  cmd->add_option("--skeleton", opts->skeleton, "ASF skeleton for AMC input");
  add_scene_input_options(*cmd, opts->fps, opts->animation);
  add_threads_option(*cmd, opts->threads);
  cmd->add_flag("--json", opts->json, "Print JSON {\"file\", \"keys\", \"methods\": [...]} (docs/cli.md)");
  cmd->callback([opts, &ctx] { ctx.action = [opts, &ctx] { return run_compare(ctx, *opts); }; });
}

}  // namespace keypose::cli
