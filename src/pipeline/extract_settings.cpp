// extract_options_from (keypose/extract_settings.h): a front-end's settings to ExtractOptions, with
// every rule of the options' combinations in one place.

#include "keypose/extract_settings.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "keypose/field_names.h"
#include "keypose/joint_promise.h"
#include "keypose/reconstruct.h"
#include "keypose/selectors.h"

namespace keypose {

namespace {

Result<void> refuse(std::string message) {
  return fail(ErrorCode::kInvalidArgument, "", 0, 0, std::move(message));
}

// The ranges of the fields that have one, each checked on its own before the combinations, in
// one table with their help text (settings_range), so that a front-end shows the bound the
// library applies. A number is finite and > 0 (0 would mean "no bound" to KeyBudget) or >= 0; a
// count is at least `lowest`.
struct NumberRange {
  std::string_view field;
  std::optional<double> ExtractSettings::* value;
  bool zero_allowed;
};
constexpr NumberRange kNumberRanges[] = {
    {"max_error_cm", &ExtractSettings::max_error_cm, false},
    {"max_angle_deg", &ExtractSettings::max_angle_deg, false},
    {"max_contact_error_cm", &ExtractSettings::max_contact_error_cm, false},
    {"unit_cm", &ExtractSettings::unit_cm, false},
    {"saliency_threshold", &ExtractSettings::saliency_threshold, true},
    {"contact_height_cm", &ExtractSettings::contact_height_cm, true},
    {"contact_speed_cm_per_s", &ExtractSettings::contact_speed_cm_per_s, true}};

struct CountRange {
  std::string_view field;
  std::optional<std::int64_t> ExtractSettings::* value;
  std::int64_t lowest;
};
constexpr CountRange kCountRanges[] = {{"keys", &ExtractSettings::keys, 2},
                                       {"max_segment", &ExtractSettings::max_segment, 1},
                                       {"swarm_size", &ExtractSettings::swarm_size, 1},
                                       {"iterations", &ExtractSettings::iterations, 1},
                                       {"threads", &ExtractSettings::threads, 1}};

// The values of the fields, each on its own; the field is the error's (Error::field), for a
// front-end to name its own way.
Result<void> check_values(const ExtractSettings& s) {
  for (const NumberRange& range : kNumberRanges) {
    const std::optional<double>& value = s.*range.value;
    if (!value || (std::isfinite(*value) && (*value > 0.0 || (range.zero_allowed && *value == 0.0))))
      continue;
    return fail_field(
        ErrorCode::kInvalidArgument, std::string(range.field),
        fmt::format("must be {} and finite, got {}", range.zero_allowed ? ">= 0" : "positive", *value));
  }
  for (const CountRange& range : kCountRanges) {
    const std::optional<std::int64_t>& value = s.*range.value;
    if (!value || *value >= range.lowest) continue;
    return fail_field(ErrorCode::kInvalidArgument, std::string(range.field),
                      fmt::format("must be >= {}, got {}", range.lowest, *value));
  }
  if (s.interp && !parse_interpolation(*s.interp))
    return refuse(fmt::format("interp must be linear, slerp, cubic or nlerp, got \"{}\"", *s.interp));
  if (s.objective && *s.objective != "e" && *s.objective != "position")
    return refuse(fmt::format("objective must be e or position, got \"{}\"", *s.objective));
  return {};
}

// i of "budget.joints[i]" (KeyBudget::joints, the field of a joint rule's error), else nullopt.
std::optional<std::size_t> joint_rule_index(std::string_view field) {
  constexpr std::string_view kJoints = "budget.joints[";
  if (!field.starts_with(kJoints) || !field.ends_with(']')) return std::nullopt;
  const std::string_view digits = field.substr(kJoints.size(), field.size() - kJoints.size() - 1);
  std::size_t i = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), i);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return i;
}

// The controls given for a selector that does not read them (SelectorCapabilities::controls), in
// the order of the fields; max_segment belongs to optimal's position objective alone.
Result<void> check_controls(const ExtractSettings& s, const SelectorInfo& selector) {
  const bool position = s.objective == "position";
  const std::pair<std::string_view, bool> given[] = {{"objective", s.objective.has_value()},
                                                     {"max_segment", s.max_segment.has_value()},
                                                     {"saliency_threshold", s.saliency_threshold.has_value()},
                                                     {"swarm_size", s.swarm_size.has_value()},
                                                     {"iterations", s.iterations.has_value()}};
  for (const auto& [control, is_given] : given) {
    if (!is_given) continue;
    if (control == "max_segment" && !position)
      return refuse("max_segment applies to objective position only");
    if (reads_control(selector, control)) continue;
    // The table decides which selectors read it; a control no row lists is not in `given`.
    std::string readers;
    std::vector<std::string_view> names;
    for (const SelectorInfo& row : selectors())
      if (reads_control(row, control)) names.push_back(row.name);
    for (std::size_t i = 0; i < names.size(); ++i)
      readers += std::string(i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ")) + std::string(names[i]);
    return refuse(
        fmt::format("{} applies to method {} only, not method {}", control, readers, selector.name));
  }
  return {};
}

}  // namespace

Result<ExtractOptions> extract_options_from(const ExtractSettings& s) {
  if (auto ok = check_values(s); !ok) return std::unexpected(ok.error());
  const bool error_budget = s.max_error_cm || s.max_angle_deg || s.max_contact_error_cm ||
                            !s.joint_error.empty() || !s.joint_angle.empty();
  if (error_budget && (s.keys || s.ratio)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                "max_error_cm, max_angle_deg, max_contact_error_cm, joint_error and joint_angle are a budget "
                "of their own: give them without keys/ratio");
  }
  if (s.keys && s.ratio)
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "keys and ratio are two budgets: give one");
  const double alpha = s.alpha.value_or(CosineOptions{}.alpha);
  if (!(alpha > -1.0 && alpha < 1.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("alpha must be in (-1, 1), got {}", alpha));
  }
  const SelectorInfo* selector = find_selector(s.method);
  if (selector == nullptr) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unknown method \"{}\" (known: {})", s.method, selector_names()));
  }
  if (auto ok = check_controls(s, *selector); !ok) return std::unexpected(ok.error());

  ExtractOptions o;
  o.features.exclude_joints = s.exclude;
  o.keep_tpose = s.keep_tpose;
  o.method = s.method;
  if (s.keys) o.budget = KeyBudget::keys(static_cast<std::size_t>(*s.keys));
  if (s.ratio) o.budget = KeyBudget::ratio(*s.ratio);
  if (error_budget) {
    std::vector<JointPromise> rules;
    for (const auto& [pattern, cm] : s.joint_error) rules.push_back({pattern, cm, 0.0});
    for (const auto& [pattern, deg] : s.joint_angle) rules.push_back({pattern, 0.0, deg});
    o.budget = KeyBudget::max_error(s.max_error_cm.value_or(0.0), s.max_angle_deg.value_or(0.0),
                                    s.max_contact_error_cm.value_or(0.0), std::move(rules));
  }
  SelectorOptions& sel = o.selector;
  sel.cosine.alpha = alpha;
  sel.seed = s.seed;
  if (s.objective == "position") sel.optimal.objective = OptimalControls::Objective::kPosition;
  sel.optimal.max_segment = static_cast<std::size_t>(s.max_segment.value_or(0));
  if (s.saliency_threshold) sel.saliency.threshold = *s.saliency_threshold;
  // swarm_size and iterations: the controls of whichever swarm selector is chosen.
  SwarmControls& swarm = s.method == "qpso" ? sel.qpso : sel.afsa;
  if (s.swarm_size) swarm.swarm_size = static_cast<std::size_t>(*s.swarm_size);
  if (s.iterations) swarm.iterations = static_cast<std::size_t>(*s.iterations);
  o.reconstruct.interpolation = s.interp ? *parse_interpolation(*s.interp) : Interpolation::kLinear;
  o.reconstruct.unwrap_angles = s.unwrap;
  o.unit.user_cm_per_unit = s.unit_cm;  // unset: detected (units.h)
  o.measure.angles = s.angles;
  o.pinned_frames = s.pinned_frames;
  if (s.contact_height_cm) o.contacts.height_cm = *s.contact_height_cm;
  if (s.contact_speed_cm_per_s) o.contacts.speed_cm_per_s = *s.contact_speed_cm_per_s;
  o.threads = static_cast<std::size_t>(s.threads.value_or(0));
  // The rules of the options themselves, their fields named as the settings' ones.
  if (auto ok = check_extract_options(o); !ok) {
    Error e = ok.error();
    // A rule refused for its bound (which may be 0 in either list): named by the list it is in,
    // joint_error's rules first (above).
    if (auto i = joint_rule_index(e.field))
      e.field = *i < s.joint_error.size() ? "joint_error" : "joint_angle";
    e.message = settings_fields_in(e.message);
    return std::unexpected(std::move(e));
  }
  return o;
}

std::string settings_fields_in(std::string_view message) {
  static constexpr FieldName kNames[] = {{"max_cm", "max_error_cm"},
                                         {"max_deg", "max_angle_deg"},
                                         {"max_contact_cm", "max_contact_error_cm"},
                                         {"unit.user_cm_per_unit", "unit_cm"}};
  return rename_fields(message, kNames);
}

std::string settings_field_of(std::string_view field, const ExtractOptions& options) {
  // extract_options_from makes each rule with one bound, > 0 once checked: cm from joint_error,
  // degrees from joint_angle, so the rule itself says which list it came from.
  if (auto i = joint_rule_index(field); i && *i < options.budget.joints.size())
    return options.budget.joints[*i].max_error_cm > 0.0 ? "joint_error" : "joint_angle";
  return std::string(field);
}

std::string settings_range(std::string_view field) {
  for (const NumberRange& range : kNumberRanges)
    if (range.field == field) return range.zero_allowed ? "NUM>=0" : "NUM>0";
  for (const CountRange& range : kCountRanges)
    if (range.field == field) return fmt::format("INT>={}", range.lowest);
  // ratio is checked by check_extract_options (KeyBudget::ratio), alpha by extract_options_from.
  if (field == "ratio") return "PCT in (0, 100]";
  if (field == "alpha") return "NUM in (-1, 1)";
  return {};
}

}  // namespace keypose
