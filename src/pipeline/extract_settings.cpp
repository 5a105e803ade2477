// extract_options_from (keypose/extract_settings.h): a front-end's settings to ExtractOptions, with
// every rule of the options' combinations in one place.

#include "keypose/extract_settings.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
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

// A bound that, given, must be a finite number > 0 (0 would mean "no bound" to KeyBudget).
Result<void> check_positive(std::string_view field, const std::optional<double>& value) {
  if (!value || (*value > 0.0 && std::isfinite(*value))) return {};
  return refuse(fmt::format("{} must be positive and finite, got {}", field, *value));
}

// A count that, given, must be at least lowest.
Result<void> check_at_least(std::string_view field, const std::optional<std::int64_t>& value,
                            std::int64_t lowest) {
  if (!value || *value >= lowest) return {};
  return refuse(fmt::format("{} must be >= {}, got {}", field, lowest, *value));
}

// The values of the fields, each on its own (what the CLI's flag checks refuse while parsing).
Result<void> check_values(const ExtractSettings& s) {
  for (auto [field, value] :
       {std::pair{"max_error_cm", s.max_error_cm}, std::pair{"max_angle_deg", s.max_angle_deg},
        std::pair{"max_contact_error_cm", s.max_contact_error_cm}, std::pair{"unit_cm", s.unit_cm}}) {
    if (auto ok = check_positive(field, value); !ok) return ok;
  }
  if (auto ok = check_at_least("keys", s.keys, 2); !ok) return ok;
  for (auto [field, value] : {std::pair{"max_segment", s.max_segment}, std::pair{"swarm_size", s.swarm_size},
                              std::pair{"iterations", s.iterations}, std::pair{"threads", s.threads}}) {
    if (auto ok = check_at_least(field, value, 1); !ok) return ok;
  }
  if (s.saliency_threshold && !(*s.saliency_threshold >= 0.0 && std::isfinite(*s.saliency_threshold)))
    return refuse(fmt::format("saliency_threshold must be >= 0 and finite, got {}", *s.saliency_threshold));
  if (s.interp && !parse_interpolation(*s.interp))
    return refuse(fmt::format("interp must be linear, slerp, cubic or nlerp, got \"{}\"", *s.interp));
  if (s.objective && *s.objective != "e" && *s.objective != "position")
    return refuse(fmt::format("objective must be e or position, got \"{}\"", *s.objective));
  return {};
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
    e.message = settings_fields_in(e.message, s);
    return std::unexpected(std::move(e));
  }
  return o;
}

std::string settings_fields_in(std::string_view message, const ExtractSettings& settings) {
  // budget.joints holds joint_error's rules, then joint_angle's (extract_options_from).
  const std::size_t rules = settings.joint_error.size() + settings.joint_angle.size();
  std::vector<std::string> indexed;
  indexed.reserve(rules);
  for (std::size_t i = 0; i < rules; ++i) indexed.push_back(fmt::format("budget.joints[{}]", i));
  std::vector<FieldName> names = {{"max_cm", "max_error_cm"},
                                  {"max_deg", "max_angle_deg"},
                                  {"max_contact_cm", "max_contact_error_cm"},
                                  {"unit.user_cm_per_unit", "unit_cm"}};
  for (std::size_t i = 0; i < rules; ++i)
    names.push_back({indexed[i], i < settings.joint_error.size() ? "joint_error" : "joint_angle"});
  return rename_fields(message, names);
}

}  // namespace keypose
