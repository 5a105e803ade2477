#pragma once
// What a front-end receives from its user for one extraction (the CLI's flags, Python's keyword
// arguments), as named fields, and the one function that turns it into ExtractOptions with every
// rule of which option goes with which: a front-end only translates names. The rules that depend
// on the selector (which controls it reads, whether it keeps pins, which budgets it meets) are
// derived from the selector table (SelectorCapabilities, selectors.h). The messages name the fields
// below; a front-end shows them with its own names through rename_fields (field_names.h).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "keypose/error.h"
#include "keypose/pipeline.h"

namespace keypose {

/// One extraction as a user asks for it. Unset (or empty): not given, the library's default; a
/// field that is set has been given, so that a control given for a selector that does not read it
/// is refused instead of ignored. Counts are signed so that a front-end passes a negative number
/// on and the message names its field.
struct ExtractSettings {
  std::string method = "cosine";     ///< a selector of the table (selectors.h)
  std::optional<double> alpha;       ///< cosine threshold in (-1, 1); default 0.95
  std::optional<std::int64_t> keys;  ///< a key count, >= 2 (KeyBudget::keys)
  std::optional<double> ratio;       ///< percent of the analysed frames, (0, 100] (KeyBudget::ratio)
  /// The error budget (KeyBudget::max_error), each > 0 and finite, none with keys or ratio.
  std::optional<double> max_error_cm;
  std::optional<double> max_angle_deg;  ///< selectors with SelectorCapabilities::angle_budget only
  std::optional<double> max_contact_error_cm;
  /// The promises per joint, {pattern, bound} in the order given (KeyBudget::joints, checked by
  /// check_joint_promise): cm for joint_error, degrees for joint_angle.
  std::vector<std::pair<std::string, double>> joint_error;
  std::vector<std::pair<std::string, double>> joint_angle;
  std::optional<std::string> interp;  ///< linear, slerp, cubic or nlerp (parse_interpolation); default linear
  bool unwrap = false;                ///< linear: unwrap Euler angles between keys
  /// The selectors' controls: each given only for a selector that lists it in its
  /// SelectorCapabilities::controls (by these field names).
  std::optional<std::string> objective;      ///< optimal: e or position
  std::optional<std::int64_t> max_segment;   ///< optimal, objective position: frames, >= 1
  std::optional<double> saliency_threshold;  ///< saliency: >= 0
  std::optional<std::int64_t> swarm_size;    ///< afsa, qpso: >= 1
  std::optional<std::int64_t> iterations;    ///< afsa, qpso: >= 1
  std::uint64_t seed = 1;                    ///< the seeded selectors (SelectorCapabilities::seeded)
  bool keep_tpose = false;                   ///< analyse the leading synthetic frames too
  std::vector<std::string> exclude;          ///< joints dropped from the features; empty: the preset
  std::optional<double> unit_cm;             ///< centimetres per skeleton unit, > 0; unset: detected
  bool angles = false;                       ///< also the angular error of every joint
  std::vector<std::size_t> pinned_frames;    ///< file frames kept as keys (SelectorCapabilities::pins)
  std::optional<double> contact_height_cm;   ///< foot contacts (ContactOptions), >= 0
  std::optional<double> contact_speed_cm_per_s;
  std::optional<std::int64_t> threads;  ///< >= 1; unset: the machine's CPUs (ExtractOptions::threads)
};

/// The options of settings, after every check that needs no motion (the fields' ranges, the
/// budgets that exclude each other, the controls and pins the selector takes, then
/// check_extract_options). kInvalidArgument naming the fields of ExtractSettings: a field's range
/// as Error::field with the rest in the message (field "keys", "must be >= 2, got 1"; a joint
/// rule's field "joint_error" or "joint_angle"), a rule of several fields in the message ("keys and
/// ratio are two budgets: give one"); what needs the frames (a key count above them, a pin outside
/// the analysed frames, a pattern that matches no joint) is extract_keys'.
Result<ExtractOptions> extract_options_from(const ExtractSettings& settings);

/// The range extract_options_from accepts for a field of ExtractSettings, as a help text shows
/// it: "INT>=2" (keys), "INT>=1" (max_segment, swarm_size, iterations, threads), "NUM>0"
/// (max_error_cm, max_angle_deg, max_contact_error_cm, unit_cm), "NUM>=0" (saliency_threshold,
/// contact_height_cm, contact_speed_cm_per_s), "PCT in (0, 100]" (ratio), "NUM in (-1, 1)"
/// (alpha); empty for a field without one. A front-end states the library's bounds with it
/// instead of checking a copy of them.
std::string settings_range(std::string_view field);

/// The settings field that the ExtractOptions field of an error (Error::field) came from, for the
/// options that extract_options_from made (rules checked): budget.joints[i] (extract_keys' refusal of a
/// pattern that matches no joint) as joint_error or joint_angle, by the kind of the rule's bound; any other
/// field as it is. A front-end then names it its own way (the CLI `--joint-error`, Python
/// `joint_error`): the field is data, the message is not rewritten.
std::string settings_field_of(std::string_view field, const ExtractOptions& options);

/// A library message about ExtractOptions (check_extract_options') with the options' fields it
/// names in its text written as the settings fields they come from: max_cm as max_error_cm,
/// max_deg as max_angle_deg, max_contact_cm as max_contact_error_cm, unit.user_cm_per_unit as
/// unit_cm ("an angle budget (max_angle_deg) needs method optimal, not greedy"). A front-end then
/// names those with its own table (rename_fields).
std::string settings_fields_in(std::string_view message);

}  // namespace keypose
