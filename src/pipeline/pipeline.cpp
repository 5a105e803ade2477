// extract_keys: the paper's pipeline (Li et al., Sec. 2-3) from a motion to keys and error.

#include "keypose/pipeline.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <new>
#include <numeric>
#include <optional>
#include <utility>
#include <vector>

#include "budget/error_budget.h"
#include "core/stage_storage.h"
#include "keypose/kinematics.h"
#include "keypose/metrics.h"
#include "keypose/position_error.h"
#include "keypose/selectors.h"
#include "keypose/tpose.h"
#include "keypose/units.h"
#include "metrics/contact_promise.h"
#include "metrics/posed_joints.h"

namespace keypose {

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

double Extraction::compression_ratio_pct() const noexcept {
  if (analysed.frames == 0) return 0.0;
  return 100.0 * static_cast<double>(selection.keys.size()) / static_cast<double>(analysed.frames);
}

std::vector<std::size_t> Extraction::file_keys() const {
  std::vector<std::size_t> out;
  out.reserve(selection.keys.size());
  for (std::size_t k : selection.keys) out.push_back(file_frame(k));
  return out;
}

std::size_t key_count_for_ratio(double pct, std::size_t frames) noexcept {
  const auto n = static_cast<std::size_t>(std::llround(pct / 100.0 * static_cast<double>(frames)));
  return std::min(frames, std::max<std::size_t>(n, 2));
}

Result<std::size_t> first_analysed_frame(const Motion& motion, bool keep_tpose) {
  auto synthetic = detect_leading_synthetic_frames(motion);  // checks the motion, kept or not
  if (!synthetic) return std::unexpected(synthetic.error());
  if (keep_tpose) return std::size_t{0};
  return synthetic->size();  // they are frames 0 .. n-1
}

namespace {

// The budget as a key count for the selector (none for kNone and kMaxError).
std::optional<std::size_t> budget_key_count(const KeyBudget& budget, std::size_t frames) {
  switch (budget.kind) {
    case KeyBudget::Kind::kCount: return budget.count;
    case KeyBudget::Kind::kRatio: return key_count_for_ratio(budget.ratio_pct, frames);
    case KeyBudget::Kind::kNone:
    case KeyBudget::Kind::kMaxError: break;
  }
  return std::nullopt;
}

// ExtractOptions::pinned_frames (file frames) as analysed rows, sorted and unique.
Result<std::vector<std::size_t>> pinned_rows(const std::vector<std::size_t>& frames, std::size_t first_frame,
                                             std::size_t analysed) {
  std::vector<std::size_t> rows;
  rows.reserve(frames.size());
  for (std::size_t f : frames) {
    if (f < first_frame || f - first_frame >= analysed) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("pinned_frames: frame {} is not one of the analysed frames {}..{}", f,
                              first_frame, first_frame + analysed - 1));
    }
    rows.push_back(f - first_frame);
  }
  std::sort(rows.begin(), rows.end());
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  return rows;
}

Result<void> check_options(const ExtractOptions& options) {
  if (find_selector(options.method) == nullptr) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unknown method \"{}\" (known: {})", options.method, selector_names()));
  }
  const KeyBudget& b = options.budget;
  if (b.kind == KeyBudget::Kind::kRatio && !(b.ratio_pct > 0.0 && b.ratio_pct <= 100.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("ratio must be in (0, 100] percent, got {}", b.ratio_pct));
  }
  if (b.kind == KeyBudget::Kind::kMaxError) {
    const auto bad = [](double v) { return !(v >= 0.0) || !std::isfinite(v); };
    if (bad(b.max_deg) || bad(b.max_cm) || bad(b.max_contact_cm) ||
        (b.max_cm == 0.0 && b.max_deg == 0.0 && b.max_contact_cm == 0.0 && b.joints.empty())) {
      return fail(
          ErrorCode::kInvalidArgument, "", 0, 0,
          fmt::format("the error budget needs max_cm > 0, max_deg > 0, max_contact_cm > 0 or a promise "
                      "per joint (none negative or non-finite), got {} cm, {} deg, {} cm at contacts",
                      b.max_cm, b.max_deg, b.max_contact_cm));
    }
    if (auto ok = detail::check_angle_budget_method(b.max_deg, options.method); !ok) return ok;
  }
  for (std::size_t i = 0; i < b.joints.size(); ++i) {
    if (b.kind != KeyBudget::Kind::kMaxError) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  "budget.joints (promises per joint) belong to an error budget (KeyBudget::max_error), not "
                  "to a key count or ratio");
    }
    if (auto ok = check_joint_promise(b.joints[i], fmt::format("budget.joints[{}]", i)); !ok) return ok;
  }
  if (!options.selector.pinned.empty()) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                "selector.pinned is filled from pinned_frames (file frames): give the frames there");
  }
  if (!options.pinned_frames.empty() && !find_selector(options.method)->can.pins)  // known: checked above
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, pins_refusal(options.method));
  if (auto ok = check_contact_options(options.contacts); !ok) return std::unexpected(ok.error());
  if (options.unit.user_cm_per_unit && !(*options.unit.user_cm_per_unit > 0.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unit.user_cm_per_unit must be > 0, got {}", *options.unit.user_cm_per_unit));
  }
  return {};
}

}  // namespace

Result<void> check_extract_options(const ExtractOptions& options) { return check_options(options); }

namespace {

// What extract_keys checks before anything is copied or moved, and the frame bookkeeping: an
// Extraction with frames_in_file, first_frame, skipped_frames and the unit set, analysed still
// empty.
Result<Extraction> prepare(const Motion& motion, const ExtractOptions& options) {
  if (auto ok = check_options(options); !ok) return std::unexpected(ok.error());
  if (motion.values.size() != motion.frames * motion.channels()) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("the motion holds {} values, not frames x channels = {} x {}",
                            motion.values.size(), motion.frames, motion.channels()));
  }
  Extraction ex;
  ex.frames_in_file = motion.frames;
  auto synthetic = detect_leading_synthetic_frames(motion);  // reported even when kept
  if (!synthetic) return std::unexpected(synthetic.error());
  ex.leading_synthetic = std::move(*synthetic);
  ex.first_frame = options.keep_tpose ? 0 : ex.leading_synthetic.size();
  for (std::size_t f = 0; f < ex.first_frame; ++f) ex.skipped_frames.push_back(f);
  const std::size_t n = motion.frames - ex.first_frame;
  if (n < 2) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("key frame extraction needs at least 2 analysed frames, got {}", n));
  }
  // units: on the whole motion (the rest pose, or the posed frames when it does not stand).
  auto unit = detect_unit(motion, options.unit);
  if (!unit) return std::unexpected(unit.error());
  ex.unit = std::move(*unit);
  return ex;
}

// Room for n world positions: a spare of workspace, else (nullptr) allocated when filled.
std::vector<Vec3> take_points(Workspace* workspace, std::size_t n) {
  return workspace != nullptr ? workspace->take_points(n) : std::vector<Vec3>{};
}

// Features -> selector -> reconstruction -> error on ex.analysed; the large buffers from
// workspace's spares when given.
Result<Extraction> run_stages(Extraction ex, const ExtractOptions& options,
                              std::chrono::steady_clock::time_point t_total, Workspace* workspace) {
  const std::size_t n = ex.analysed.frames;
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> rows(n);
  std::iota(rows.begin(), rows.end(), std::size_t{0});
  auto features = detail::extract_features_with(ex.analysed, rows, options.features, workspace);
  if (!features) return std::unexpected(features.error());
  ex.features = std::move(*features);
  // Feature rows name file frames, so a report can say which frame a row is.
  for (auto& f : ex.features.source_frames) f += ex.first_frame;
  ex.timing.features_ms = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  SelectorInput input{ex.analysed, ex.features, options.reconstruct, ex.unit.cm_per_unit};
  input.threads = options.threads;
  auto pinned = pinned_rows(options.pinned_frames, ex.first_frame, n);
  if (!pinned) return std::unexpected(pinned.error());
  SelectorOptions selector = options.selector;
  selector.pinned = std::move(*pinned);
  // The promises need the contacts and the bounds per joint before the keys: found here, once.
  std::optional<detail::ContactPromise> promise;
  const KeyBudget& budget = options.budget;
  if (budget.kind == KeyBudget::Kind::kMaxError && (budget.max_contact_cm > 0.0 || !budget.joints.empty())) {
    // The source posed once, in full: for the budget, the contacts, the slide and the promises per
    // joint (posed_joints.h); its storage from the workspace, given back at the end.
    std::vector<Vec3> source_posed = take_points(workspace, n * fk_point_count(ex.analysed.skeleton));
    if (auto ok = world_positions(ex.analysed, source_posed); !ok) return std::unexpected(ok.error());
    if (budget.max_contact_cm > 0.0) {
      const detail::PosedView source_view = detail::every_joint(ex.analysed, source_posed);
      auto contacts = detail::detect_contacts_posed(ex.analysed, ex.unit.cm_per_unit, options.contacts,
                                                    &source_view, nullptr, workspace);
      if (!contacts) {
        Error e = contacts.error();
        e.message = "the contact promise (max_contact_cm): " + e.message;
        return std::unexpected(std::move(e));
      }
      ex.contacts = std::move(*contacts);
      ex.contact_promise_cm = budget.max_contact_cm;
    }
    auto bounds = resolve_joint_promises(ex.analysed.skeleton, budget.joints);
    if (!bounds) return std::unexpected(bounds.error());
    promise = detail::make_promises(ex.analysed, ex.contacts ? &*ex.contacts : nullptr, budget.max_contact_cm,
                                    budget.joints.empty() ? nullptr : &*bounds, ex.unit.cm_per_unit,
                                    std::move(source_posed));
  }
  auto selection =
      options.budget.kind == KeyBudget::Kind::kMaxError
          ? detail::select_max_error(input, options.method, selector,
                                     detail::ErrorBudget{.max_cm = options.budget.max_cm,
                                                         .max_deg = options.budget.max_deg,
                                                         .contact = promise ? &*promise : nullptr,
                                                         .workspace = workspace})
          : select_keys(options.method, input, budget_key_count(options.budget, n), selector);
  if (!selection) return std::unexpected(selection.error());
  ex.selection = std::move(*selection);
  ex.timing.select_ms = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  ex.reconstruct = options.reconstruct;
  auto reconstructed =
      detail::reconstruct_with(ex.analysed, ex.selection.keys, options.reconstruct, workspace);
  if (!reconstructed) return std::unexpected(reconstructed.error());
  ex.reconstructed = std::move(*reconstructed);
  ex.timing.reconstruct_ms = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  auto paper_E = paper_error(ex.analysed, ex.reconstructed);
  if (!paper_E) return std::unexpected(paper_E.error());
  auto feature_E = feature_error(ex.analysed, ex.reconstructed, ex.features);
  if (!feature_E) return std::unexpected(feature_E.error());
  ex.paper_E = *paper_E;
  ex.feature_E = *feature_E;
  ex.timing.metrics_ms = ms_since(t0);

  if (options.measure.position) {
    t0 = std::chrono::steady_clock::now();
    auto position = detail::position_error_with(
        ex.analysed, ex.reconstructed, {.unit_cm = ex.unit.cm_per_unit, .angles = options.measure.angles},
        workspace);
    if (!position) return std::unexpected(position.error());
    ex.position = std::move(*position);
    ex.angles_measured = options.measure.angles;
    ex.timing.position_ms = ms_since(t0);
  }
  // Each motion posed once from here on (posed_joints.h): the source in full by the promises, else
  // its leg chains by the contacts, for the slide too; the reconstruction in full when the promises
  // per joint need it, for the slide too, else its leg chains by the slide.
  std::optional<detail::PosedView> source_view;
  if (promise) source_view = detail::every_joint(ex.analysed, promise->source);
  std::vector<Vec3> rebuilt_posed;
  std::optional<detail::PosedView> rebuilt_view;
  if (!budget.joints.empty()) {
    rebuilt_posed =
        take_points(workspace, ex.reconstructed.frames * fk_point_count(ex.reconstructed.skeleton));
    if (auto ok = world_positions(ex.reconstructed, rebuilt_posed); !ok) return std::unexpected(ok.error());
    rebuilt_view = detail::every_joint(ex.reconstructed, rebuilt_posed);
  }
  t0 = std::chrono::steady_clock::now();
  detail::ChainPositions source_chains;
  auto contacts = ex.contacts ? Result<Contacts>(std::move(*ex.contacts))
                              : detail::detect_contacts_posed(
                                    ex.analysed, ex.unit.cm_per_unit, options.contacts,
                                    source_view ? &*source_view : nullptr, &source_chains, workspace);
  if (contacts) {
    ex.contacts = std::move(*contacts);
    if (options.measure.position) {
      const detail::PosedView chains_view = source_chains.view();
      auto slide = detail::foot_slide_posed(ex.analysed, ex.reconstructed, *ex.contacts,
                                            source_view ? &*source_view : &chains_view,
                                            rebuilt_view ? &*rebuilt_view : nullptr, workspace);
      if (!slide) return std::unexpected(slide.error());
      ex.foot_slide = *slide;
    }
  } else {
    // A figure without feet (a hand-written test skeleton) still gets its keys; the outputs say why
    // there are no contacts.
    ex.contacts_note = contacts.error().message;
  }
  source_chains.give_back_to(workspace);
  ex.timing.contacts_ms = ms_since(t0);
  if (!budget.joints.empty()) {
    auto kept = detail::measure_joint_promises_posed(
        ex.analysed, ex.reconstructed, budget.joints, ex.unit.cm_per_unit,
        source_view ? &*source_view : nullptr, rebuilt_view ? &*rebuilt_view : nullptr);
    if (!kept) return std::unexpected(kept.error());
    ex.joint_promises = std::move(*kept);
  }
  if (workspace != nullptr) {  // the full posings are read no more
    if (promise) workspace->give_back(std::move(promise->source));
    workspace->give_back(std::move(rebuilt_posed));
  }
  ex.timing.total_ms = ms_since(t_total);
  return ex;
}

// Errors of a file's extraction name the file.
Result<Extraction> located(Result<Extraction> ex, const std::filesystem::path& path) {
  if (ex) {
    ex->source_file = path.string();
    return ex;
  }
  Error e = ex.error();
  if (e.file.empty()) e.file = path.string();
  return std::unexpected(std::move(e));
}

// An allocation that fails in a stage (a selector's tables, the error's forward kinematics) is
// a located kLimit error, not an exception: the caller learns what ran out and on what.
template <typename Run>
Result<Extraction> within_memory(std::size_t frames, const ExtractOptions& options, Run&& run) {
  try {
    return std::forward<Run>(run)();
  } catch (const std::bad_alloc&) {
    return fail(
        ErrorCode::kLimit, "", 0, 0,
        fmt::format("out of memory extracting the keys of {} frames with method {}", frames, options.method));
  }
}

void take_file_unit_hints(const LoadedMotion& loaded, ExtractOptions& options) {
  options.unit = unit_hints(loaded, std::move(options.unit));
}

Result<Extraction> extract_copy(const Motion& motion, const ExtractOptions& options, Workspace* workspace) {
  return within_memory(motion.frames, options, [&]() -> Result<Extraction> {
    const auto t_total = std::chrono::steady_clock::now();
    auto ex = prepare(motion, options);
    if (!ex) return ex;
    auto analysed =
        detail::slice_frames_with(motion, ex->first_frame, motion.frames - ex->first_frame, workspace);
    if (!analysed) return std::unexpected(analysed.error());
    ex->analysed = std::move(*analysed);
    return run_stages(std::move(*ex), options, t_total, workspace);
  });
}

Result<Extraction> extract_moved(Motion&& motion, const ExtractOptions& options, Workspace* workspace) {
  return within_memory(motion.frames, options, [&]() -> Result<Extraction> {
    const auto t_total = std::chrono::steady_clock::now();
    auto ex = prepare(motion, options);
    if (!ex) return ex;
    // The analysed frames are the motion's own: the skipped rows erased in place, nothing copied.
    const std::size_t skipped_values = ex->first_frame * motion.channels();
    motion.values.erase(motion.values.begin(),
                        motion.values.begin() + static_cast<std::ptrdiff_t>(skipped_values));
    motion.frames -= ex->first_frame;
    ex->analysed = std::move(motion);
    motion = Motion{};
    return run_stages(std::move(*ex), options, t_total, workspace);
  });
}

}  // namespace

Result<Extraction> extract_keys(const Motion& motion, const ExtractOptions& options) {
  return extract_copy(motion, options, nullptr);
}

Result<Extraction> extract_keys(Motion&& motion, const ExtractOptions& options) {
  return extract_moved(std::move(motion), options, nullptr);
}

Result<Extraction> extract_keys(const LoadedMotion& loaded, ExtractOptions options) {
  take_file_unit_hints(loaded, options);
  return located(extract_copy(loaded.motion, options, nullptr), loaded.path);
}

Result<Extraction> extract_keys(LoadedMotion&& loaded, ExtractOptions options) {
  take_file_unit_hints(loaded, options);
  return located(extract_moved(std::move(loaded.motion), options, nullptr), loaded.path);
}

Result<Extraction> extract_keys(const Motion& motion, const ExtractOptions& options, Workspace& workspace) {
  return extract_copy(motion, options, &workspace);
}

Result<Extraction> extract_keys(Motion&& motion, const ExtractOptions& options, Workspace& workspace) {
  return extract_moved(std::move(motion), options, &workspace);
}

Result<Extraction> extract_keys(const LoadedMotion& loaded, ExtractOptions options, Workspace& workspace) {
  take_file_unit_hints(loaded, options);
  return located(extract_copy(loaded.motion, options, &workspace), loaded.path);
}

Result<Extraction> extract_keys(LoadedMotion&& loaded, ExtractOptions options, Workspace& workspace) {
  take_file_unit_hints(loaded, options);
  return located(extract_moved(std::move(loaded.motion), options, &workspace), loaded.path);
}

Result<Extraction> extract_file(const std::string& path, const ExtractOptions& options,
                                const LoadOptions& load) {
  auto loaded = load_motion(path, load);
  if (!loaded) return std::unexpected(loaded.error());
  return extract_keys(std::move(*loaded), options);
}

}  // namespace keypose
