// Shared extraction options and JSON for extract, render, report and batch.

#include "extract_common.h"

#include <fmt/format.h>

#include <fmt/ranges.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <ostream>
#include <utility>

#include "core/text.h"
#include "keypose/field_names.h"
#include "keypose/gltf.h"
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
  cmd.add_option("--keys", opts.keys, "Key budget: exactly N keys (cosine: alpha found by bisection)")
      ->check(whole_at_least(2));
  cmd.add_option("--ratio", opts.ratio, "Key budget as a percentage of the analysed frames, (0, 100]")
      ->check(percent_above_zero());
  cmd.add_option(
         "--interp", opts.interp,
         "Reconstruction: linear (the paper's), slerp, cubic (Hermite, tangents from the motion), or nlerp "
         "(quaternion components blended and normalised, as Blender and game engines play them)")
      ->check(CLI::IsMember({"linear", "slerp", "cubic", "nlerp"}))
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
      ->check(positive_finite());
  cmd.add_option(
         "--max-angle", opts.max_angle_deg,
         "Error budget with --method optimal: the fewest keys whose every joint rotation stays within DEG "
         "degrees (alone or with --max-error)")
      ->check(positive_finite());
  cmd.add_option("--max-contact-error", opts.max_contact_cm,
                 "Error budget: on every foot contact frame every standing foot joint stays within CM of the "
                 "source (with --max-error/--max-angle or alone)")
      ->check(positive_finite());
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
      ->check(positive_finite());
  cmd.add_option("--objective", opts.objective,
                 "What --method optimal minimises: e (the paper's E, default) or position (cm after forward "
                 "kinematics, with the --interp reconstruction)")
      ->check(CLI::IsMember({"e", "position"}));
  cmd.add_option("--max-segment", opts.max_segment,
                 "--objective position: at most N frames between two keys (faster on long files; exact only "
                 "when the bound does not bind)")
      ->check(whole_at_least(1));
  cmd.add_option("--pin", opts.pin,
                 "Keep these file frames as keys, F,F,... (cosine, greedy, optimal; each an analysed frame)")
      ->delimiter(',');
  cmd.add_option("--contact-height", opts.contact_height_cm,
                 "Foot contacts: a foot joint within CM of its lowest height in the clip (default 5)")
      ->check(non_negative_finite());
  cmd.add_option("--contact-speed", opts.contact_speed_cm_per_s,
                 "Foot contacts: ... and moving at most CMS cm/s (default 20)")
      ->check(non_negative_finite());
  add_cited_method_options(cmd, opts);
}

void add_cited_method_options(CLI::App& cmd, ExtractCliOptions& opts) {
  cmd.add_option("--saliency-threshold", opts.saliency_threshold,
                 "--method saliency: a salient frame needs saliency >= T x the mean saliency (default 1)")
      ->check(non_negative_finite());
  cmd.add_option("--swarm-size", opts.swarm_size, "--method afsa|qpso: fish / particles (default 20 / 40)")
      ->check(whole_at_least(1));
  cmd.add_option("--iterations", opts.iterations, "--method afsa|qpso: swarm iterations (default 30 / 200)")
      ->check(whole_at_least(1));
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

}  // namespace

Result<ExtractOptions> to_extract_options(const ExtractCliOptions& opts) {
  const bool joint_rules = !opts.joint_error.empty() || !opts.joint_angle.empty();
  if ((opts.max_error_cm != 0 || opts.max_angle_deg != 0 || opts.max_contact_cm != 0 || joint_rules) &&
      (opts.keys != 0 || opts.ratio != 0)) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        "--max-error, --max-angle, --max-contact-error, --joint-error and --joint-angle are a budget of "
        "their own: give them without --keys/--ratio");
  }
  std::vector<JointPromise> rules;
  for (const std::string& text : opts.joint_error) {
    auto rule = parse_joint_rule("--joint-error", text, false);
    if (!rule) return std::unexpected(rule.error());
    rules.push_back(std::move(*rule));
  }
  for (const std::string& text : opts.joint_angle) {
    auto rule = parse_joint_rule("--joint-angle", text, true);
    if (!rule) return std::unexpected(rule.error());
    rules.push_back(std::move(*rule));
  }
  if (opts.keys != 0 && opts.ratio != 0) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "--keys and --ratio are two budgets: give one");
  }
  if (!(opts.alpha > -1.0 && opts.alpha < 1.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("--alpha must be in (-1, 1), got {}", opts.alpha));
  }
  if (opts.ratio < 0 || opts.ratio > 100) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("--ratio must be in (0, 100], got {}", opts.ratio));
  }
  if (find_selector(opts.method) == nullptr) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unknown --method \"{}\" (known: {})", opts.method, selector_names()));
  }
  if (!opts.objective.empty() && opts.method != "optimal") {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("--objective applies to --method optimal only, not --method {}", opts.method));
  }
  if (opts.max_segment != 0 && opts.objective != "position") {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "--max-segment applies to --objective position only");
  }
  if (opts.saliency_threshold >= 0 && opts.method != "saliency") {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("--saliency-threshold applies to --method saliency only, not --method {}", opts.method));
  }
  if ((opts.swarm_size != 0 || opts.iterations != 0) && opts.method != "afsa" && opts.method != "qpso") {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("--swarm-size and --iterations apply to --method afsa or qpso only, not --method {}",
                    opts.method));
  }
  if (!opts.pin.empty()) {
    // The selectors that can keep given frames (SelectorOptions::pinned); the others pick keys by
    // a rule of their own.
    if (opts.method != "cosine" && opts.method != "greedy" && opts.method != "optimal") {
      return fail(
          ErrorCode::kInvalidArgument, "", 0, 0,
          fmt::format("--pin works with --method cosine, greedy or optimal, not --method {}", opts.method));
    }
  }
  ExtractOptions o;
  o.features.exclude_joints = opts.exclude;
  o.keep_tpose = opts.keep_tpose;
  o.method = opts.method;
  if (opts.keys != 0) o.budget = KeyBudget::keys(opts.keys);
  if (opts.ratio != 0) o.budget = KeyBudget::ratio(opts.ratio);
  if (opts.max_error_cm > 0 || opts.max_angle_deg > 0 || opts.max_contact_cm > 0 || joint_rules)
    o.budget =
        KeyBudget::max_error(opts.max_error_cm, opts.max_angle_deg, opts.max_contact_cm, std::move(rules));
  SelectorOptions& s = o.selector;
  s.cosine.alpha = opts.alpha;
  s.seed = opts.seed;
  if (opts.objective == "position") s.optimal.objective = OptimalControls::Objective::kPosition;
  s.optimal.max_segment = opts.max_segment;
  if (opts.saliency_threshold >= 0) s.saliency.threshold = opts.saliency_threshold;
  // --swarm-size and --iterations: the controls of whichever swarm method is chosen.
  SwarmControls& swarm = opts.method == "qpso" ? s.qpso : s.afsa;
  if (opts.swarm_size != 0) swarm.swarm_size = opts.swarm_size;
  if (opts.iterations != 0) swarm.iterations = opts.iterations;
  o.reconstruct.interpolation = parse_interpolation(opts.interp).value_or(Interpolation::kLinear);
  o.reconstruct.unwrap_angles = opts.unwrap;
  if (opts.unit_cm > 0) o.unit.user_cm_per_unit = opts.unit_cm;  // else detected (units.h)
  o.measure.angles = opts.angles;
  o.pinned_frames = opts.pin;
  o.contacts.height_cm = opts.contact_height_cm;
  o.contacts.speed_cm_per_s = opts.contact_speed_cm_per_s;
  o.threads = opts.threads;
  // The library's rules of the options themselves (an angle budget needs method optimal, ...),
  // its message with the fields named as the flags that set them.
  static constexpr FieldName kFlagOf[] = {
      {"max_cm", "--max-error"}, {"max_deg", "--max-angle"}, {"max_contact_cm", "--max-contact-error"},
      {"method", "--method"},    {"ratio", "--ratio"},       {"unit.user_cm_per_unit", "--unit-cm"},
      {"pinned_frames", "--pin"}};
  if (auto ok = check_extract_options(o); !ok) {
    Error e = ok.error();
    e.message = rename_fields(e.message, kFlagOf);
    return std::unexpected(std::move(e));
  }
  return o;
}

LoadOptions to_load_options(const ExtractCliOptions& opts) {
  LoadOptions load;
  load.skeleton = opts.skeleton;
  if (opts.fps > 0) load.fps = opts.fps;
  load.animation = opts.animation;
  return load;
}

std::expected<ExtractRun, RunFailure> load_and_extract(const std::string& file, const ExtractCliOptions& opts,
                                                       RunNeeds needs, Workspace* workspace) {
  auto options = to_extract_options(opts);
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
  if (!ex) return std::unexpected(RunFailure{ex.error()});
  return ExtractRun{std::move(*loaded), std::move(*ex)};
}

void print_unit(std::ostream& out, const UnitChoice& unit) {
  out << "unit:         " << text::escape_controls(unit_line(unit)) << '\n';  // joint names in the reason
}

Result<void> check_gltf_request(const std::string& output, bool original, const std::string& interp) {
  if (output.empty()) {
    if (original) return fail(ErrorCode::kInvalidArgument, "", 0, 0, "--gltf-original needs --write-gltf");
    return {};
  }
  if (auto c = gltf_container_for(output); !c) return std::unexpected(c.error());
  // The library's rule (gltf_form_refusal) with the values named as --interp takes them; the
  // user who gave no --interp is told that linear is its default.
  const Interpolation interpolation = parse_interpolation(interp).value_or(Interpolation::kLinear);
  if (auto refusal = gltf_form_refusal(interpolation, "--interp ")) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                interp.empty() ? *refusal + " (--interp is linear when not given)" : *refusal);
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
