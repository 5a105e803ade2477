#pragma once
// Position error and error budgets for the commands that extract keys (extract, compare): the
// glue between keypose/position_error.h and the shared extraction of extract_common.h.

#include <string>

#include "extract_common.h"
#include "keypose/error.h"
#include "keypose/position_error.h"

namespace keypose::cli {

/// The position numbers of an extraction for extraction_json: mean, RMS, max, p95 (cm, with
/// unit_cm centimetres per skeleton unit) and the worst file frame and joint. Unset fields when
/// the error cannot be computed (it always can for an extraction's own motions). With angles,
/// also the angular error per joint (angle_*_deg, joint_angles), which costs a second pass.
ExtraErrorStats position_stats(const ExtractRun& run, double unit_cm, bool angles = false);

/// Replaces the selection of run by the fewest keys of run's method that keep the position error
/// within max_cm (select_max_error), and rebuilds the reconstruction and its E. kInvalidArgument
/// for max_cm <= 0 or unit_cm <= 0.
Result<void> apply_error_budget(ExtractRun& run, const ExtractOptions& options, double max_cm, double unit_cm);

}  // namespace keypose::cli
