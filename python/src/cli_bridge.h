#pragma once
// The part of an extraction that still lives in the command line (src/cli/extract_common.cpp and
// position_common.cpp): the error budget, the position error in cm and the result JSON. The
// Python module reaches it only through these two functions, so that when the library takes them
// over (issue 17) only cli_bridge.cpp changes.

#include <cstddef>
#include <optional>
#include <string>

#include "keypose/units.h"
#include "keypose/error.h"
#include "keypose/pipeline.h"

namespace keypose::python {

/// `--max-error CM`: replaces the selection of ex by the fewest keys of options.method whose
/// reconstruction stays within max_cm, and rebuilds the reconstruction and E (as the CLI does).
/// Errors carry file when the stage left it empty.
Result<void> apply_error_budget(const std::string& file, Extraction& ex, const ExtractOptions& options,
                                double max_cm, double unit_cm);

/// The result JSON of `keypose extract FILE --json` (2-space indent, as printed), with the
/// position error at unit_cm centimetres per skeleton unit and, with angles, per-joint angles.
std::string extraction_json_text(const std::string& file, Extraction& ex, const UnitChoice& unit, bool angles);

}  // namespace keypose::python
