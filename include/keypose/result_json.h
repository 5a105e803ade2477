#pragma once
// The result JSON of the output contract (docs/cli.md, "JSON output"): one function per result,
// used by `keypose extract --json`, batch's per-motion results, `keypose compare --json`, the
// report's embedded result and the Python package's to_dict(), so that they cannot drift apart.

#include <optional>
#include <string>

#include "keypose/compare.h"
#include "keypose/pipeline.h"

namespace keypose {

struct ResultJsonOptions {
  int indent = 2;  ///< spaces per level; -1: one line
  /// A batch result's wall time for load + extract, milliseconds: written as batch_time_ms.
  std::optional<double> batch_time_ms;
  /// A JSON object written as "run" after everything else: what made the result (batch records
  /// the keypose version and the options, so that a rerun can tell results of other options).
  std::optional<std::string> run_record;
  /// A JSON object written as "gltf" after error: what a glTF export of the keys did
  /// (gltf_export_json: the up axis turned to +Y, the client warnings).
  std::optional<std::string> gltf_record;
};

/// The JSON of `keypose extract FILE --json`: file, format, frames_in_file, frames,
/// skipped_frames, first_frame, leading_synthetic_frames, frame_time, channels, feature_dims,
/// feature_preset, excluded_joints, method, params (the counts among them as JSON integers:
/// "keys": 20, not 20.0), keys (file frames), key_count,
/// compression_ratio_pct, last_key_added, error {paper_E, feature_E, interpolation, unwrap, and
/// when the position was measured position_*_cm, unit_cm, unit_source, worst_frame, worst_joint,
/// worst; with angles angle_*_deg and joint_angles}, gltf (options.gltf_record), timing_ms.
std::string extraction_json(const Extraction& ex, const ResultJsonOptions& options = {});

/// The JSON of `keypose compare FILE --json`: file, keys, keys_from, interpolation, unwrap,
/// unit_cm, unit_source, frames, frames_in_file and one row per method.
std::string comparison_json(const Comparison& comparison, const ResultJsonOptions& options = {});

/// Every field of options that can change a result, as a JSON object (one line, keys in a fixed
/// order): method, budget, selector controls, features, keep_tpose, reconstruction, unit, measure.
/// Two option sets give the same text exactly when they would give the same results.
std::string extract_options_json(const ExtractOptions& options);

/// leading_synthetic_frames as the JSON has it: [{"frame": F, "kind": "t-pose" | "all-zero"}, ...].
std::string synthetic_frames_json(const std::vector<SyntheticFrame>& frames);

}  // namespace keypose
