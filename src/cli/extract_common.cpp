// Shared extraction options and JSON for extract, render, report and batch.

#include "extract_common.h"

#include <fmt/format.h>

#include <fmt/ranges.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <ostream>
#include <tuple>
#include <utility>

#include "core/text.h"
#include "keypose/extract_settings.h"
#include "keypose/field_names.h"
#include "keypose/gltf.h"
#include "keypose/reconstruct.h"
#include "keypose/selectors.h"
#include "option_checks.h"

namespace keypose::cli {

void add_extract_options(CLI::App& cmd, ExtractCliOptions& opts) {
  cmd.add_option("--alpha", opts.alpha,
                 "Cosine similarity threshold in (-1, 1): a frame with m < alpha is a new key")
      ->default_val(0.95);
  cmd.add_flag(
      "--keep-tpose", opts.keep_tpose,
      "Analyse the leading synthetic frames too (the CMU T-pose frame 0, all-zero bind poses; skipped by default)");
  cmd.add_option("--exclude", opts.exclude,
                 "Joints to drop from the feature vector, NAME,NAME (replaces the automatic preset)")
      ->delimiter(',');
  std::string methods;
  for (const SelectorInfo& s : selectors()) methods += fmt::format("\n  {}: {}", s.name, s.description);
  cmd.add_option("--method", opts.method, "Key selector, one of:" + methods)->default_val("cosine");
  // The values' ranges are the library's to check (extract_options_from); the help states them
  // from there (settings_range).
  cmd.add_option("--keys", opts.keys, "Key budget: exactly N keys (cosine: alpha found by bisection)")
      ->type_name(range_type_name("keys"));
  cmd.add_option("--ratio", opts.ratio, "Key budget as a percentage of the analysed frames, (0, 100]")
      ->type_name(range_type_name("ratio"));
  cmd.add_option(
         "--interp", opts.interp,
         "Reconstruction: linear (the paper's), slerp, cubic (Hermite, tangents from the motion), or nlerp "
         "(quaternion components blended and normalised, as Blender and game engines play them)")
      // The names are the library's to check (extract_options_from), its message naming --interp.
      ->type_name(interpolation_type_name())
      ->default_str("linear");  // shown as the default, not stored: a message can tell whether it was given
  cmd.add_flag("--unwrap", opts.unwrap,
               "Linear: unwrap Euler angles between keys (no long way round a +-180 wrap)");
  cmd.add_option("--seed", opts.seed, "Seed of the randomised selectors")->default_val(1);
  add_threads_option(cmd, opts.threads);
  cmd.add_option("--skeleton", opts.skeleton,
                 "ASF skeleton for AMC input (default: the subject's ASF beside it)");
  add_scene_input_options(cmd, opts.fps, opts.animation);
  cmd.add_option("--max-error", opts.max_error_cm,
                 "Error budget: the fewest keys whose position error stays under CM on every frame and joint")
      ->type_name(range_type_name("max_error_cm"));
  cmd.add_option(
         "--max-angle", opts.max_angle_deg,
         "Error budget with --method optimal: the fewest keys whose every joint rotation stays within DEG "
         "degrees (alone or with --max-error)")
      ->type_name(range_type_name("max_angle_deg"));
  cmd.add_option("--max-contact-error", opts.max_contact_cm,
                 "Error budget: on every foot contact frame every standing foot joint stays within CM of the "
                 "source (with --max-error/--max-angle or alone)")
      ->type_name(range_type_name("max_contact_error_cm"));
  cmd.add_option(
         "--joint-error", opts.joint_error,
         "Error budget: joints whose names match the glob PATTERN stay within CM of the source on every "
         "frame, PATTERN=CM (repeatable; the tightest matching rule wins)")
      ->type_name("PATTERN=CM")
      ->allow_extra_args(false);  // one PATTERN=VALUE per occurrence; the file may follow
  cmd.add_option(
         "--joint-angle", opts.joint_angle,
         "Error budget: joints whose names match the glob PATTERN keep their local rotation within DEG "
         "degrees of the source on every frame, PATTERN=DEG (repeatable)")
      ->type_name("PATTERN=DEG")
      ->allow_extra_args(false);  // one PATTERN=VALUE per occurrence; the file may follow
  cmd.add_flag(
      "--angles", opts.angles,
      "Also report the angular error of every joint's local rotation (degrees; costs a second pass)");
  cmd.add_option(
         "--unit-cm", opts.unit_cm,
         "Centimetres per skeleton unit (default: detected from the file, docs/conventions.md \"Units\")")
      ->type_name(range_type_name("unit_cm"));
  cmd.add_option("--objective", opts.objective,
                 "What --method optimal minimises: e (the paper's E, default) or position (cm after forward "
                 "kinematics, with the --interp reconstruction)")
      ->type_name(kObjectiveTypeName);  // checked by the library
  cmd.add_option("--max-segment", opts.max_segment,
                 "--objective position: at most N frames between two keys (faster on long files; exact only "
                 "when the bound does not bind)")
      ->type_name(range_type_name("max_segment"));
  cmd.add_option("--pin", opts.pin,
                 "Keep these file frames as keys, F,F,... (cosine, greedy, optimal; each an analysed frame)")
      ->delimiter(',');
  cmd.add_option("--contact-height", opts.contact_height_cm,
                 "Foot contacts: a foot joint within CM of its lowest height in the clip (default 5)")
      ->type_name(range_type_name("contact_height_cm"));
  cmd.add_option("--contact-speed", opts.contact_speed_cm_per_s,
                 "Foot contacts: ... and moving at most CMS cm/s (default 20)")
      ->type_name(range_type_name("contact_speed_cm_per_s"));
  add_cited_method_options(cmd, opts);
}

std::string interpolation_type_name() {
  std::vector<std::string> names;
  for (Interpolation i : kInterpolations) names.emplace_back(interpolation_name(i));
  return fmt::format("TEXT:{{{}}}", fmt::join(names, ","));
}

void add_cited_method_options(CLI::App& cmd, ExtractCliOptions& opts) {
  cmd.add_option("--saliency-threshold", opts.saliency_threshold,
                 "--method saliency: a salient frame needs saliency >= T x the mean saliency (default 1)")
      ->type_name(range_type_name("saliency_threshold"));
  cmd.add_option("--swarm-size", opts.swarm_size, "--method afsa|qpso: fish / particles (default 20 / 40)")
      ->type_name(range_type_name("swarm_size"));
  cmd.add_option("--iterations", opts.iterations, "--method afsa|qpso: swarm iterations (default 30 / 200)")
      ->type_name(range_type_name("iterations"));
}

namespace {

// --joint-error / --joint-angle PATTERN=VALUE as a JointPromise (the value checked by the library's
// check_joint_promise, its message located to the option). The pattern is everything before the
// last '=', so that a pattern may hold one.
Result<JointPromise> parse_joint_rule(std::string_view option, const std::string& text, bool angle) {
  const std::size_t eq = text.rfind('=');
  const std::string_view unit = angle ? "DEG" : "CM";
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{} {}: expected PATTERN={} (a glob on joint names, e.g. '*Hand*={}')", option,
                            text, unit, angle ? "5" : "1"));
  }
  const std::string value = text.substr(eq + 1);
  double bound = 0.0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), bound);
  if (ec != std::errc() || end != value.data() + value.size()) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("{} {}: {} is not a number of {}", option, text, value, angle ? "degrees" : "cm"));
  }
  JointPromise rule{.pattern = text.substr(0, eq),
                    .max_error_cm = angle ? 0.0 : bound,
                    .max_angle_deg = angle ? bound : 0.0};
  // The library's rule decides (a rule needs a bound > 0, finite); the message names the option.
  if (auto ok = check_joint_promise(rule); !ok) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{} {}: the bound must be a finite number > 0 ({}), got {}", option, text,
                            angle ? "degrees" : "cm", value));
  }
  return rule;
}

// The library's names of the settings' fields as the flags that set them.
constexpr FieldName kFlagOf[] = {{"method", "--method"},
                                 {"alpha", "--alpha"},
                                 {"keys", "--keys"},
                                 {"ratio", "--ratio"},
                                 {"max_error_cm", "--max-error"},
                                 {"max_angle_deg", "--max-angle"},
                                 {"max_contact_error_cm", "--max-contact-error"},
                                 {"joint_error", "--joint-error"},
                                 {"joint_angle", "--joint-angle"},
                                 {"interp", "--interp"},
                                 {"objective", "--objective"},
                                 {"max_segment", "--max-segment"},
                                 {"saliency_threshold", "--saliency-threshold"},
                                 {"swarm_size", "--swarm-size"},
                                 {"iterations", "--iterations"},
                                 {"seed", "--seed"},
                                 {"exclude", "--exclude"},
                                 {"unit_cm", "--unit-cm"},
                                 {"pinned_frames", "--pin"},
                                 {"contact_height_cm", "--contact-height"},
                                 {"contact_speed_cm_per_s", "--contact-speed"},
                                 {"threads", "--threads"}};

// The flags as the library's settings, one to one (a flag left out: unset); a malformed
// --joint-error / --joint-angle is named as typed, before the library's rules of the combinations.
Result<ExtractSettings> to_settings(const ExtractCliOptions& opts) {
  ExtractSettings s;
  s.method = opts.method;
  s.alpha = opts.alpha;
  s.keys = opts.keys;
  s.ratio = opts.ratio;
  s.max_error_cm = opts.max_error_cm;
  s.max_angle_deg = opts.max_angle_deg;
  s.max_contact_error_cm = opts.max_contact_cm;
  s.interp = opts.interp;
  s.unwrap = opts.unwrap;
  s.objective = opts.objective;
  s.max_segment = opts.max_segment;
  s.saliency_threshold = opts.saliency_threshold;
  s.swarm_size = opts.swarm_size;
  s.iterations = opts.iterations;
  s.seed = opts.seed;
  s.keep_tpose = opts.keep_tpose;
  s.exclude = opts.exclude;
  s.unit_cm = opts.unit_cm;
  s.angles = opts.angles;
  s.pinned_frames = opts.pin;
  s.contact_height_cm = opts.contact_height_cm;
  s.contact_speed_cm_per_s = opts.contact_speed_cm_per_s;
  s.threads = opts.threads;
  // --joint-error / --joint-angle text as {pattern, bound}; a malformed one is named as typed, before
  // the library's rules of the combinations.
  for (const auto& [texts, angle, rules] : {std::tuple{&opts.joint_error, false, &s.joint_error},
                                            std::tuple{&opts.joint_angle, true, &s.joint_angle}}) {
    for (const std::string& text : *texts) {
      auto rule = parse_joint_rule(angle ? "--joint-angle" : "--joint-error", text, angle);
      if (!rule) return std::unexpected(rule.error());
      rules->emplace_back(rule->pattern, angle ? rule->max_angle_deg : rule->max_error_cm);
    }
  }
  return s;
}

// The flag of a settings field (itself when no flag sets it).
std::string flag_of_setting(std::string_view field) {
  for (const FieldName& name : kFlagOf)
    if (name.field == field) return std::string(name.name);
  return std::string(field);
}

// A library error about the settings (extract_options_from's) with its field (Error::field) and
// the fields its text names (a rule of several) written as the flags that set them.
Error with_flags(Error e) {
  e.field = flag_of_setting(e.field);
  e.message = rename_fields(e.message, kFlagOf);
  return e;
}

// Every rule of which flag goes with which, and of their values, is the library's
// (extract_options_from).
Result<ExtractOptions> options_of(const ExtractSettings& s) {
  auto options = extract_options_from(s);
  if (!options) return std::unexpected(with_flags(options.error()));
  return options;
}

}  // namespace

Result<ExtractOptions> to_extract_options(const ExtractCliOptions& opts) {
  auto s = to_settings(opts);
  if (!s) return std::unexpected(s.error());
  return options_of(*s);
}

std::string flag_of_field(std::string_view field, const ExtractOptions& options) {
  return flag_of_setting(settings_field_of(field, options));
}

std::string range_type_name(std::string_view field) { return settings_range(field); }

LoadOptions to_load_options(const ExtractCliOptions& opts) {
  LoadOptions load;
  load.skeleton = opts.skeleton;
  if (opts.fps > 0) load.fps = opts.fps;
  load.animation = opts.animation;
  return load;
}

std::expected<ExtractRun, RunFailure> load_and_extract(const std::string& file, const ExtractCliOptions& opts,
                                                       RunNeeds needs, Workspace* workspace) {
  auto settings = to_settings(opts);
  if (!settings) return std::unexpected(RunFailure{settings.error(), kExitUsage});
  auto options = options_of(*settings);
  if (!options) return std::unexpected(RunFailure{options.error(), kExitUsage});
  options->measure.position = needs.position_error;
  auto loaded = workspace != nullptr ? load_motion(file, to_load_options(opts), *workspace)
                                     : load_motion(file, to_load_options(opts));
  if (!loaded) return std::unexpected(RunFailure{loaded.error()});
  if (!opts.pin.empty()) {
    // A pin outside the analysed frames is the user's mistake, not the file's: a usage error.
    auto first = first_analysed_frame(loaded->motion, opts.keep_tpose);
    if (!first) return std::unexpected(RunFailure{first.error()});
    for (std::size_t f : opts.pin) {
      if (f < *first || f >= loaded->motion.frames) {
        Error e;
        e.code = ErrorCode::kInvalidArgument;
        e.file = file;
        e.message = fmt::format(
            "--pin {}: not one of the analysed frames {}..{}{}", f, *first, loaded->motion.frames - 1,
            *first > 0 ? " (leading synthetic frames are skipped; --keep-tpose keeps them)" : "");
        return std::unexpected(RunFailure{std::move(e), kExitUsage});
      }
    }
  }
  Result<Extraction> ex;
  if (workspace == nullptr) {
    ex = needs.loaded_motion ? extract_keys(*loaded, *options) : extract_keys(std::move(*loaded), *options);
  } else {
    ex = needs.loaded_motion ? extract_keys(*loaded, *options, *workspace)
                             : extract_keys(std::move(*loaded), *options, *workspace);
  }
  // What needs the motion (a pattern that matches no joint) is refused by extract_keys, in the
  // options' fields: named as the flags too.
  if (!ex) {
    Error e = ex.error();
    e.field = flag_of_field(e.field, *options);
    e.message = rename_fields(settings_fields_in(e.message), kFlagOf);
    return std::unexpected(RunFailure{std::move(e)});
  }
  return ExtractRun{std::move(*loaded), std::move(*ex)};
}

void print_unit(std::ostream& out, const UnitChoice& unit) {
  out << "unit:         " << text::escape_controls(unit_line(unit)) << '\n';  // joint names in the reason
}

Result<void> check_gltf_request(const std::string& output, bool original,
                                const std::optional<std::string>& interp) {
  if (output.empty()) {
    if (original) return fail(ErrorCode::kInvalidArgument, "", 0, 0, "--gltf-original needs --write-gltf");
    return {};
  }
  if (auto c = gltf_container_for(output); !c) return std::unexpected(c.error());
  // The library's rule (gltf_form_refusal) with the values named as --interp takes them; the
  // user who gave no --interp is told that linear is its default.
  const Interpolation interpolation =
      interp ? parse_interpolation(*interp).value_or(Interpolation::kLinear) : Interpolation::kLinear;
  if (auto refusal = gltf_form_refusal(interpolation, "--interp ")) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                interp ? *refusal : *refusal + " (--interp is linear when not given)");
  }
  return {};
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    if (comma > start) out.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

}  // namespace keypose::cli
