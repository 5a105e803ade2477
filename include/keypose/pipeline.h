#pragma once
// The whole method in one call: analysed frames (T-pose dropped) -> features -> selector ->
// reconstruction -> error. What `keypose extract`, render, report and batch run.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/motion.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "keypose/tpose.h"

namespace keypose {

/// Everything extract_keys needs to know. Defaults are the paper's method.
struct ExtractOptions {
  FeatureOptions features;        ///< which joints and channels make the feature vector
  bool keep_tpose = false;        ///< keep a detected CMU T-pose frame 0 in the analysed frames
  std::string method = "cosine";  ///< a selector name from selectors() (select.h)
  SelectionRequest selection;     ///< key budget (key_count), cosine alpha, seed
  /// Percentage of the analysed frames to keep as keys (--ratio); when set it overrides
  /// selection.key_count with key_count_for_ratio(ratio_pct, frames).
  std::optional<double> ratio_pct;
  ReconstructOptions reconstruct;  ///< how the frames between keys are rebuilt
};

/// Time spent per stage, milliseconds (wall clock).
struct StageTimes {
  double features_ms = 0;
  double select_ms = 0;
  double reconstruct_ms = 0;
  double metrics_ms = 0;
  double total_ms = 0;
};

/// The result of extract_keys. Rows, keys and frames of `analysed` are analysed-frame indices;
/// the file frame of analysed row r is r + first_frame (file_frame()).
struct Extraction {
  Motion analysed;                         ///< the analysed frames (T-pose dropped unless kept)
  std::vector<std::size_t> skipped_frames; ///< file frames not analysed (the T-pose), ascending
  /// The file's leading synthetic frames (tpose.h), found even when keep_tpose keeps them.
  std::vector<SyntheticFrame> leading_synthetic;
  std::size_t first_frame = 0;             ///< file frame = analysed row + first_frame
  std::size_t frames_in_file = 0;          ///< frames of the input motion
  FeatureMatrix features;                  ///< analysed.frames rows
  KeySelection selection;                  ///< keys are analysed rows
  Motion reconstructed;                    ///< analysed.frames frames rebuilt from the keys
  ReconstructOptions reconstruct;          ///< how it was rebuilt
  double paper_E = 0;    ///< E over all channels of the analysed frames (metrics.h paper_error)
  double feature_E = 0;  ///< E over the feature dims only (metrics.h feature_error)
  StageTimes timing;

  /// keys / analysed frames x 100 (the paper's compression ratio), percent.
  [[nodiscard]] double compression_ratio_pct() const noexcept;
  /// File frame index of an analysed row.
  [[nodiscard]] std::size_t file_frame(std::size_t row) const noexcept { return row + first_frame; }
  /// The keys as file frame indices.
  [[nodiscard]] std::vector<std::size_t> file_keys() const;
};

/// --ratio PCT as a key count: round(pct / 100 x frames), at least 2 and at most frames.
std::size_t key_count_for_ratio(double pct, std::size_t frames) noexcept;

/// The analysed frames of a motion: [first, frames) where first is the number of leading
/// synthetic frames (detect_leading_synthetic_frames: a T-pose, all-zero frames) unless
/// keep_tpose, else 0.
std::size_t first_analysed_frame(const Motion& motion, bool keep_tpose);

/// Runs features -> the selector named options.method -> reconstruct -> metrics on motion.
/// kInvalidArgument for an unknown method, a ratio outside (0, 100], fewer than 2 analysed
/// frames, and whatever the stages reject (alpha outside (-1, 1), an unknown excluded joint,
/// a key count outside [2, frames]).
Result<Extraction> extract_keys(const Motion& motion, const ExtractOptions& options = {});
/// The same, with the motion's own frames as `analysed` (a detected T-pose row erased in place)
/// instead of a copy: one channel matrix less per file. Once the method, the ratio and the frame
/// count have passed their checks (which leave it untouched when they fail), the motion is left
/// empty (Motion{}), whether or not a later stage fails.
Result<Extraction> extract_keys(Motion&& motion, const ExtractOptions& options = {});

}  // namespace keypose
