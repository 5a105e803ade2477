#pragma once
// What every command that extracts keys shares (extract, render, report, batch, compare): the
// command-line options and their ExtractOptions, and loading + extract_keys. The result JSON is
// the library's (keypose/result_json.h).

#include <CLI/CLI.hpp>

#include <cstdint>
#include <expected>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/units.h"

#include "cli.h"

namespace keypose::cli {

/// The extraction options as the command line gives them, turned into ExtractSettings 1:1 by
/// to_extract_options(): an option left out is std::nullopt (or empty), so that the library sees
/// exactly what the user typed (`--keys 1` is refused by the library as "keys: must be >= 2",
/// not taken as "not given").
struct ExtractCliOptions {
  double alpha = 0.95;                   ///< --alpha, cosine threshold in (-1, 1)
  bool keep_tpose = false;               ///< --keep-tpose
  std::vector<std::string> exclude;      ///< --exclude NAME,NAME (replaces the preset)
  std::string method = "cosine";         ///< --method NAME
  std::optional<std::int64_t> keys;      ///< --keys N
  std::optional<double> ratio;           ///< --ratio PCT
  std::optional<std::string> interp;     ///< --interp linear|slerp|cubic|nlerp (not given: linear)
  bool unwrap = false;                   ///< --unwrap (linear: unwrap Euler angles between keys)
  std::uint64_t seed = 1;                ///< --seed
  std::string skeleton;                  ///< --skeleton ASF for AMC input
  double fps = 0;                        ///< --fps for AMC input and scene files (0: format default)
  std::string animation;                 ///< --animation of a scene file (empty: the first)
  std::optional<double> max_error_cm;    ///< --max-error CM: fewest keys within CM
  std::optional<double> max_angle_deg;   ///< --max-angle DEG, --method optimal only
  std::optional<double> max_contact_cm;  ///< --max-contact-error CM: the contact promise
  std::optional<double> unit_cm;  ///< --unit-cm: centimetres per skeleton unit (not given: detect_unit)
  std::optional<std::string> objective;     ///< --objective e|position for --method optimal (not given: e)
  std::optional<std::int64_t> max_segment;  ///< --max-segment N, --objective position only
  bool angles = false;                      ///< --angles: also the angular error of every joint
  // The cited methods' controls (keypose/select_cited.h).
  std::optional<double> saliency_threshold;  ///< --saliency-threshold T, --method saliency only
  std::optional<std::int64_t> swarm_size;    ///< --swarm-size N, --method afsa|qpso only
  std::optional<std::int64_t> iterations;    ///< --iterations N, --method afsa|qpso only
  std::vector<std::size_t> pin;  ///< --pin F,F: file frames kept as keys (ExtractOptions::pinned_frames)
  /// --contact-height CM, --contact-speed CMS: the foot contact thresholds (not given: contacts.h defaults).
  std::optional<double> contact_height_cm;
  std::optional<double> contact_speed_cm_per_s;
  std::optional<std::int64_t>
      threads;  ///< --threads N (not given: the machine's CPUs): ExtractOptions::threads
  /// --joint-error PATTERN=CM, --joint-angle PATTERN=DEG (repeatable): the promises per joint,
  /// as given (KeyBudget::joints once parsed).
  std::vector<std::string> joint_error;
  std::vector<std::string> joint_angle;
};

/// Adds --alpha, --keep-tpose, --exclude, --method, --keys, --ratio, --interp, --unwrap, --seed,
/// --skeleton, --fps and --threads (with the others below) to cmd, bound to opts (which must outlive
/// parsing).
void add_extract_options(CLI::App& cmd, ExtractCliOptions& opts);

/// --saliency-threshold, --swarm-size and --iterations (the cited methods' controls; part of
/// add_extract_options).
void add_cited_method_options(CLI::App& cmd, ExtractCliOptions& opts);

/// The library options for these command-line options: the flags as ExtractSettings, whose rules
/// are the library's (extract_options_from, keypose/extract_settings.h), every value's range
/// among them. kInvalidArgument (a usage error, exit 1) with the library's message, its fields
/// named as the flags (`--keys: must be >= 2, got 1`, --keys and --ratio both given, a control for
/// a method that does not read it, ...), or a malformed --joint-error / --joint-angle.
Result<ExtractOptions> to_extract_options(const ExtractCliOptions& opts);

/// The flag of the field that an error of the library names (Error::field): an ExtractSettings
/// field ("keys": "--keys"), or an ExtractOptions field of options, made by to_extract_options,
/// through settings_field_of ("budget.joints[0]": "--joint-error"). A field no flag sets stays as
/// it is.
std::string flag_of_field(std::string_view field, const ExtractOptions& options);

/// The help's value of an option whose range the library checks: settings_range(field)
/// ("INT>=2" for keys), the one statement of the bound.
std::string range_type_name(std::string_view field);

/// --interp's value in the help, "TEXT:{linear,slerp,cubic,nlerp}": the library's interpolations
/// (kInterpolations), which it checks (extract_options_from, compare_options_from).
std::string interpolation_type_name();
/// --objective's value in the help; the library checks it (ExtractSettings::objective).
inline constexpr const char* kObjectiveTypeName = "TEXT:{e,position}";

/// The file's load options (--skeleton, --fps).
LoadOptions to_load_options(const ExtractCliOptions& opts);

/// A loaded file and its extraction.
struct ExtractRun {
  LoadedMotion loaded;    ///< the whole file; loaded.motion is empty unless kept (load_and_extract)
  Extraction extraction;  ///< extraction.source_file is the file as given on the command line
};

/// What a command needs of load_and_extract beyond the extraction's keys and E.
struct RunNeeds {
  /// Keep the loaded frames in ExtractRun::loaded (a caller that extracts from the whole motion
  /// again, report --compare, or writes the file's skipped frames back, extract
  /// --write-reconstruction); otherwise the extraction takes them over, no copy.
  bool loaded_motion = false;
  /// Measure the position error (Extraction::position). A command that never shows it (render)
  /// saves the forward kinematics of both motions; a --max-error budget measures it anyway.
  bool position_error = true;
};

/// Why load_and_extract failed, and the exit status that says so.
struct RunFailure {
  Error error;                    ///< carries the file name
  int exit_code = kExitBadInput;  ///< kExitUsage for a --pin frame outside the file's analysed frames
};

/// Loads file and runs extract_keys. Call to_extract_options first to tell the other usage
/// errors (exit 1) from bad input (exit 2). workspace: where the large buffers come from (a batch
/// worker's, which gets them back after each file); nullptr: allocated.
std::expected<ExtractRun, RunFailure> load_and_extract(const std::string& file, const ExtractCliOptions& opts,
                                                       RunNeeds needs = {}, Workspace* workspace = nullptr);

/// units: the "unit:" line of the text outputs (the warning, if any, goes to stderr separately).
void print_unit(std::ostream& out, const UnitChoice& unit);

/// A usage error for a glTF request that cannot be met before any work: an extension other than
/// .glb/.gltf, --gltf-original without an output, or an --interp without a glTF form (the
/// library's gltf_form_refusal: linear, also when not given, and nlerp). Empty output and no
/// --gltf-original: nothing asked, fine.
Result<void> check_gltf_request(const std::string& output, bool original,
                                const std::optional<std::string>& interp);

/// Splits "A,B,C" into its non-empty items.
std::vector<std::string> split_list(const std::string& text);

}  // namespace keypose::cli
