// Position error and error budgets for extract and compare.

#include "position_common.h"

#include <chrono>

#include "keypose/metrics.h"
#include "keypose/reconstruct.h"

namespace keypose::cli {

ExtraErrorStats position_stats(const ExtractRun& run, double unit_cm) {
  ExtraErrorStats s;
  const Extraction& ex = run.extraction;
  // Centimetres only: the summary and the JSON of extract and batch carry no angles.
  auto e = position_error(ex.analysed, ex.reconstructed, {.unit_cm = unit_cm, .angles = false});
  if (!e) return s;
  s.position_mean_cm = e->mean_cm;
  s.position_rms_cm = e->rms_cm;
  s.position_max_cm = e->max_cm;
  s.position_p95_cm = e->p95_cm;
  s.worst_frame = ex.file_frame(e->worst.frame);
  s.worst_joint = e->worst.joint_name;
  return s;
}

Result<void> apply_error_budget(ExtractRun& run, const ExtractOptions& options, double max_cm, double unit_cm) {
  Extraction& ex = run.extraction;
  ErrorBudget budget;
  budget.max_cm = max_cm;
  budget.position.unit_cm = unit_cm;
  budget.reconstruct = options.reconstruct;
  const auto start = std::chrono::steady_clock::now();
  auto sel = select_max_error({ex.analysed, ex.features}, options.method, options.selection, budget);
  if (!sel) {
    Error e = sel.error();
    if (e.file.empty()) e.file = run.file;
    return std::unexpected(std::move(e));
  }
  const auto stop = std::chrono::steady_clock::now();
  ex.selection = std::move(*sel);
  ex.reconstructed = reconstruct(ex.analysed, ex.selection.keys, ex.reconstruct);
  ex.paper_E = paper_error(ex.analysed, ex.reconstructed);
  ex.feature_E = feature_error(ex.analysed, ex.reconstructed, ex.features);
  ex.timing.select_ms = std::chrono::duration<double, std::milli>(stop - start).count();
  return {};
}

}  // namespace keypose::cli
