// Temporary: forwards to the CLI's extraction tail (keypose::cli::apply_error_budget,
// position_stats, extraction_json) until issue 17 moves it into the library. Nothing else in the
// Python module includes src/cli.

#include "cli_bridge.h"

#include <utility>

#include "extract_common.h"
#include "position_common.h"

namespace keypose::python {

namespace {
// The CLI functions take a whole ExtractRun; the extraction is moved in and back out (no copy).
cli::ExtractRun as_run(const std::string& file, Extraction& ex, const UnitChoice& unit = {}) {
  return cli::ExtractRun{file, LoadedMotion{}, std::move(ex), unit};
}
}  // namespace

Result<void> apply_error_budget(const std::string& file, Extraction& ex, const ExtractOptions& options,
                                double max_cm, double unit_cm) {
  cli::ExtractRun run = as_run(file, ex);
  auto ok = cli::apply_error_budget(run, options, max_cm, unit_cm);
  ex = std::move(run.extraction);
  return ok;
}

std::string extraction_json_text(const std::string& file, Extraction& ex, const UnitChoice& unit, bool angles) {
  cli::ExtractRun run = as_run(file, ex, unit);
  const std::string text = cli::extraction_json(run, cli::position_stats(run, unit.cm_per_unit, angles)).dump(2);
  ex = std::move(run.extraction);
  return text;
}

}  // namespace keypose::python
