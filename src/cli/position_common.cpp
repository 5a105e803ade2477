// Position error and error budgets for extract and compare.

#include "position_common.h"

#include <algorithm>
#include <chrono>

#include "keypose/metrics.h"
#include "keypose/reconstruct.h"

namespace keypose::cli {

ExtraErrorStats position_stats(const ExtractRun& run, double unit_cm, bool angles) {
  ExtraErrorStats s;
  const Extraction& ex = run.extraction;
  auto e = position_error(ex.analysed, ex.reconstructed, {.unit_cm = unit_cm, .angles = angles});
  if (!e) return s;
  s.position_mean_cm = e->mean_cm;
  s.position_rms_cm = e->rms_cm;
  s.position_max_cm = e->max_cm;
  s.position_p95_cm = e->p95_cm;
  s.worst_frame = ex.file_frame(e->worst.frame);
  s.worst_joint = e->worst.joint_name;
  if (!angles) return s;
  s.angle_mean_deg = e->angle_mean_deg;
  s.angle_max_deg = e->angle_max_deg;
  const Skeleton& sk = ex.analysed.skeleton;
  for (std::size_t j = 0; j < sk.joints.size(); ++j) {
    const bool rotates = std::any_of(sk.joints[j].channels.begin(), sk.joints[j].channels.end(),
                                     [](ChannelType c) { return is_rotation(c); });
    if (rotates) s.joint_angles.push_back({sk.joints[j].name, e->joint_mean_deg[j], e->joint_max_deg[j]});
  }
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
