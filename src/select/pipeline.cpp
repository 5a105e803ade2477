// extract_keys: the paper's pipeline (Li et al., Sec. 2-3) from a motion to keys and error.

#include "keypose/pipeline.h"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <numeric>

#include "keypose/metrics.h"
#include "keypose/tpose.h"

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

std::size_t first_analysed_frame(const Motion& motion, bool keep_tpose) {
  if (keep_tpose) return 0;
  return detect_leading_synthetic_frames(motion).size();  // they are frames 0 .. n-1
}

namespace {

// What extract_keys checks before anything is copied or moved, and the frame bookkeeping: an
// Extraction with frames_in_file, first_frame and skipped_frames set, analysed still empty.
Result<Extraction> prepare(const Motion& motion, const ExtractOptions& options) {
  if (find_selector(options.method) == nullptr) {
    std::string names;
    for (const SelectorInfo& s : selectors()) names += (names.empty() ? "" : ", ") + std::string(s.name);
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unknown method \"{}\" (known: {})", options.method, names));
  }
  if (options.ratio_pct && !(*options.ratio_pct > 0.0 && *options.ratio_pct <= 100.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("ratio must be in (0, 100] percent, got {}", *options.ratio_pct));
  }
  Extraction ex;
  ex.frames_in_file = motion.frames;
  ex.leading_synthetic = detect_leading_synthetic_frames(motion);  // reported even when kept
  ex.first_frame = options.keep_tpose ? 0 : ex.leading_synthetic.size();
  for (std::size_t f = 0; f < ex.first_frame; ++f) ex.skipped_frames.push_back(f);
  const std::size_t n = motion.frames - ex.first_frame;
  if (n < 2) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("key frame extraction needs at least 2 analysed frames, got {}", n));
  }
  return ex;
}

// Features -> selector -> reconstruction -> error on ex.analysed.
Result<Extraction> run_stages(Extraction ex, const ExtractOptions& options,
                              std::chrono::steady_clock::time_point t_total) {
  const SelectorInfo* selector = find_selector(options.method);
  const std::size_t n = ex.analysed.frames;
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> rows(n);
  std::iota(rows.begin(), rows.end(), std::size_t{0});
  auto features = extract_features(ex.analysed, rows, options.features);
  if (!features) return std::unexpected(features.error());
  ex.features = std::move(*features);
  // Feature rows name file frames, so a report can say which frame a row is.
  for (auto& f : ex.features.source_frames) f += ex.first_frame;
  ex.timing.features_ms = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  SelectionRequest request = options.selection;
  if (options.ratio_pct) request.key_count = key_count_for_ratio(*options.ratio_pct, n);
  auto selection = selector->select(SelectorInput{ex.analysed, ex.features}, request);
  if (!selection) return std::unexpected(selection.error());
  ex.selection = std::move(*selection);
  ex.timing.select_ms = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  ex.reconstruct = options.reconstruct;
  ex.reconstructed = reconstruct(ex.analysed, ex.selection.keys, options.reconstruct);
  ex.timing.reconstruct_ms = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  ex.paper_E = paper_error(ex.analysed, ex.reconstructed);
  ex.feature_E = feature_error(ex.analysed, ex.reconstructed, ex.features);
  ex.timing.metrics_ms = ms_since(t0);
  ex.timing.total_ms = ms_since(t_total);
  return ex;
}

}  // namespace

Result<Extraction> extract_keys(const Motion& motion, const ExtractOptions& options) {
  const auto t_total = std::chrono::steady_clock::now();
  auto ex = prepare(motion, options);
  if (!ex) return ex;
  ex->analysed = slice_frames(motion, ex->first_frame, motion.frames - ex->first_frame);
  return run_stages(std::move(*ex), options, t_total);
}

Result<Extraction> extract_keys(Motion&& motion, const ExtractOptions& options) {
  const auto t_total = std::chrono::steady_clock::now();
  auto ex = prepare(motion, options);
  if (!ex) return ex;
  // The analysed frames are the motion's own: the skipped rows erased in place, nothing copied.
  const std::size_t skipped_values = ex->first_frame * motion.channels();
  motion.values.erase(motion.values.begin(), motion.values.begin() + static_cast<std::ptrdiff_t>(skipped_values));
  motion.frames -= ex->first_frame;
  ex->analysed = std::move(motion);
  motion = Motion{};
  return run_stages(std::move(*ex), options, t_total);
}

}  // namespace keypose
