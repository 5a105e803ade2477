#pragma once
// Every selector on one motion at the same key budget, side by side: what `keypose compare`
// prints and the Python package's compare() returns.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "keypose/error.h"
#include "keypose/load.h"
#include "keypose/motion.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/select.h"
#include "keypose/units.h"

namespace keypose {

struct CompareOptions {
  /// Features, frames, reconstruction, unit and the selectors' controls of every row. Its method
  /// and budget are not used: every row gets `keys` keys (measure: position and angles, unless
  /// paper_error_only).
  ExtractOptions base;
  /// The rows' paper_E and feature_E only, no forward kinematics (CompareRow::position and
  /// worst_file_frame left at zero): the report's E-against-keys series, which plots nothing else.
  bool paper_error_only = false;
  /// The key count of every row; unset: the paper's method's count at base.selector.cosine.alpha
  /// (and the cosine row is then that run itself, not a bisection to its count).
  std::optional<std::size_t> keys;
  std::vector<std::string> methods;  ///< the rows, in order; empty: every selector of the table
  /// The unit of every row, when the caller has resolved it already (resolve_unit, e.g. to show
  /// its warning before the rows run); unset: resolved once here from base.unit, as extract_keys
  /// does. Either way every row measures in this one unit.
  std::optional<UnitChoice> unit;
  /// Called as each row starts, with its index, the number of rows and its method (a progress
  /// display); may be empty. The key count comes first when keys is unset: a cosine run, before
  /// row 0.
  std::function<void(std::size_t row, std::size_t rows, const std::string& method)> before_row;
};

/// One method's row.
struct CompareRow {
  std::string method;
  KeySelection selection;  ///< keys are analysed rows
  std::vector<std::size_t> file_keys;
  double compression_ratio_pct = 0;
  double paper_E = 0;
  double feature_E = 0;
  PositionError position;            ///< with angles; frames are analysed rows
  std::size_t worst_file_frame = 0;  ///< position.worst.frame as a file frame
  /// The foot slide of the row's reconstruction (contacts.h); unset when no feet were found.
  std::optional<FootSlide> foot_slide;
  double select_ms = 0;
  double time_ms = 0;  ///< the whole extraction of the row (its Extraction::timing.total_ms)
};

struct Comparison {
  std::string source_file;
  std::size_t keys = 0;     ///< the budget of every row
  bool keys_given = false;  ///< CompareOptions::keys was set
  double alpha = 0.95;      ///< the cosine threshold that set the budget when not given
  ReconstructOptions reconstruct;
  UnitChoice unit;
  std::size_t frames = 0;  ///< analysed frames
  std::size_t frames_in_file = 0;
  std::vector<CompareRow> rows;
};

/// One comparison as a user asks for it (the flags of `keypose compare`, the keyword arguments of
/// Python's compare()), as named fields: compare_options_from turns it into CompareOptions with
/// every rule, so that both front-ends only translate names (rename_fields, field_names.h). Unset:
/// not given, the library's default. Counts are signed so that a front-end passes a negative
/// number on and the message names its field.
struct CompareSettings {
  std::optional<std::int64_t> keys;   ///< every row's key count, >= 2; unset: the cosine count at alpha
  std::vector<std::string> methods;   ///< selectors of the table (selectors.h); empty: all
  std::optional<double> alpha;        ///< the cosine threshold in (-1, 1) that sets the count; default 0.95
  std::optional<std::string> interp;  ///< linear, slerp, cubic or nlerp; default linear
  bool unwrap = false;
  std::uint64_t seed = 1;
  bool keep_tpose = false;
  std::optional<double> unit_cm;  ///< > 0; unset: detected
  /// The optimal row's controls, checked as extract checks them for method optimal (objective e or
  /// position; max_segment >= 1, with objective position only); the other rows do not read them.
  std::optional<std::string> objective;
  std::optional<std::int64_t> max_segment;
  std::optional<std::int64_t> threads;  ///< >= 1; unset: the machine's CPUs
};

/// The options of settings, after every check that needs no motion: keys >= 2, every method a
/// selector of the table ("unknown method ..."), the base options as extract_options_from checks
/// them for method cosine (alpha, interp, unit_cm, threads) and the optimal row's controls as it
/// checks them for method optimal. kInvalidArgument with a message naming the fields of
/// CompareSettings.
Result<CompareOptions> compare_options_from(const CompareSettings& settings);

/// Runs every method of options on motion at one budget. kInvalidArgument for an unknown method
/// and whatever extract_keys refuses (the first failing row's error).
Result<Comparison> compare_selectors(const Motion& motion, const CompareOptions& options = {});
/// From a loaded file: the ASF unit hint, source_file and located errors as extract_keys.
Result<Comparison> compare_selectors(const LoadedMotion& loaded, const CompareOptions& options = {});

}  // namespace keypose
