#pragma once
// The whole method in one call: analysed frames (leading synthetic frames dropped) -> features ->
// selector under a key budget -> reconstruction -> error (the paper's E and the position error
// after forward kinematics, in centimetres of the detected unit). What `keypose extract`, batch,
// compare, render, report and the Python package run. docs/architecture.md shows the stages.

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "keypose/contacts.h"
#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/joint_promise.h"
#include "keypose/load.h"
#include "keypose/motion.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "keypose/selectors.h"
#include "keypose/tpose.h"
#include "keypose/units.h"
#include "keypose/workspace.h"

namespace keypose {

/// How many keys a selection may have. kNone: the selector's own rule (the cosine method's
/// alpha, SelectorFn); kCount: exactly count; kRatio: ratio_pct percent of the analysed frames
/// (key_count_for_ratio); kMaxError: the fewest keys the method finds whose reconstruction keeps
/// every joint of every analysed frame within max_cm centimetres after forward kinematics (and,
/// for method optimal, every joint's rotation within max_deg degrees): provably the fewest for
/// optimal, as few as its search finds for the others (docs/algorithms.md, "Error budget").
struct KeyBudget {
  enum class Kind : unsigned char { kNone, kCount, kRatio, kMaxError };
  Kind kind = Kind::kNone;
  std::size_t count = 0;   ///< kCount: keys, in [2, analysed frames]
  double ratio_pct = 0.0;  ///< kRatio: percent, in (0, 100]
  double max_cm = 0.0;     ///< kMaxError: centimetres, > 0 (0 with max_deg: no position bound)
  /// kMaxError, method optimal only: every joint's local rotation within max_deg degrees; 0: none.
  double max_deg = 0.0;
  /// kMaxError: the contact promise, every foot joint of the reconstruction within max_contact_cm
  /// of the source on every frame it stands on (contacts.h, found with ExtractOptions::contacts);
  /// 0: none. With max_cm, max_deg or alone; a figure without feet is refused.
  double max_contact_cm = 0.0;
  /// kMaxError: the promises per joint (joint_promise.h), with any method: every joint a rule's
  /// pattern matches within the tightest matching bound on every frame. Each rule is checked as
  /// check_joint_promise; a pattern that matches no joint of the motion is refused. With the
  /// bounds above or alone.
  std::vector<JointPromise> joints;

  static KeyBudget none() { return {}; }
  static KeyBudget keys(std::size_t n) { return {Kind::kCount, n, 0.0, 0.0, 0.0, 0.0, {}}; }
  static KeyBudget ratio(double pct) { return {Kind::kRatio, 0, pct, 0.0, 0.0, 0.0, {}}; }
  static KeyBudget max_error(double cm, double deg = 0.0, double contact_cm = 0.0,
                             std::vector<JointPromise> joints = {}) {
    return {Kind::kMaxError, 0, 0.0, cm, deg, contact_cm, std::move(joints)};
  }
};

/// What extract_keys measures beyond the paper's E.
struct MeasureOptions {
  bool position = true;  ///< the position error after forward kinematics (Extraction::position)
  bool angles = false;   ///< also the angular error of every joint's local rotation (a second pass)
};

/// Everything extract_keys needs to know. Defaults are the paper's method.
struct ExtractOptions {
  FeatureOptions features;        ///< which joints and channels make the feature vector
  bool keep_tpose = false;        ///< analyse the leading synthetic frames too (tpose.h)
  std::string method = "cosine";  ///< a selector name from selectors() (selectors.h)
  KeyBudget budget;               ///< how many keys
  SelectorOptions selector;       ///< each selector's own controls (alpha, seed, objective, ...)
  /// File frames kept as keys (sorted or not; a frame given twice counts once), each one of the
  /// analysed frames: kInvalidArgument otherwise, and for a selector that cannot keep them
  /// (SelectorOptions::pinned says which can). selector.pinned must be left empty: it is filled
  /// from these, as analysed rows.
  std::vector<std::size_t> pinned_frames;
  ReconstructOptions reconstruct;  ///< how the frames between keys are rebuilt
  /// Centimetres per skeleton unit. unit.user_cm_per_unit set: that; else detect_unit (units.h)
  /// on the whole motion, with the ASF's `:units length` when the motion came from an ASF/AMC pair
  /// (extract_keys on a LoadedMotion fills it in).
  UnitHints unit;
  MeasureOptions measure;
  /// The thresholds of the foot contacts found in the analysed frames (contacts.h).
  ContactOptions contacts;
  /// Threads the extraction may keep busy (the selectors that share their work: tsne, optimal
  /// --objective position, the --max-error budget of optimal); 0: the machine's CPUs
  /// (std::thread::hardware_concurrency). The keys, the errors and every output but the timings
  /// are the same for any count; a thread that cannot be started is done without.
  std::size_t threads = 0;
};

/// Time spent per stage, milliseconds (wall clock).
struct StageTimes {
  double features_ms = 0;
  double select_ms = 0;
  double reconstruct_ms = 0;
  double metrics_ms = 0;   ///< the paper's E and the feature E
  double position_ms = 0;  ///< the position (and angle) error
  double contacts_ms = 0;  ///< finding the foot contacts and measuring the foot slide
  double total_ms = 0;
};

/// The result of extract_keys. Rows, keys and frames of `analysed` are analysed-frame indices;
/// the file frame of analysed row r is r + first_frame (file_frame()).
struct Extraction {
  std::string source_file;  ///< the file as its caller named it (empty: not from a file)
  Motion analysed;          ///< the analysed frames (leading synthetic frames dropped unless kept)
  std::vector<std::size_t> skipped_frames;  ///< file frames not analysed, ascending
  /// The file's leading synthetic frames (tpose.h), found even when keep_tpose keeps them.
  std::vector<SyntheticFrame> leading_synthetic;
  std::size_t first_frame = 0;     ///< file frame = analysed row + first_frame
  std::size_t frames_in_file = 0;  ///< frames of the input motion
  UnitChoice unit;                 ///< centimetres per skeleton unit, and why (units.h)
  FeatureMatrix features;          ///< analysed.frames rows
  KeySelection selection;          ///< keys are analysed rows
  Motion reconstructed;            ///< analysed.frames frames rebuilt from the keys
  ReconstructOptions reconstruct;  ///< how it was rebuilt
  double paper_E = 0;              ///< E over all channels of the analysed frames (metrics.h paper_error)
  double feature_E = 0;            ///< E over the feature dims only (metrics.h feature_error)
  /// The position error of reconstructed against analysed in unit.cm_per_unit centimetres
  /// (frames of it are analysed rows), with the angles when MeasureOptions::angles; unset when
  /// MeasureOptions::position is false.
  std::optional<PositionError> position;
  bool angles_measured = false;  ///< position holds the angular error too
  /// The foot contacts of the analysed frames (rows: analysed rows); unset when no feet were
  /// found (contacts_note says what was looked for) or the motion has no frame time.
  std::optional<Contacts> contacts;
  std::string contacts_note;  ///< why contacts is unset; empty when set
  /// The foot slide of the reconstruction at those contacts; set when contacts is and
  /// MeasureOptions::position is true.
  std::optional<FootSlide> foot_slide;
  /// The promises of a kMaxError budget and how the reconstruction keeps them: the contact
  /// promise's bound (KeyBudget::max_contact_cm; 0: not given; its measure is
  /// foot_slide->max_contact_error_cm) and every promise per joint (KeyBudget::joints, in order).
  double contact_promise_cm = 0.0;
  std::vector<JointPromiseKept> joint_promises;
  StageTimes timing;

  /// keys / analysed frames x 100 (the paper's compression ratio), percent.
  [[nodiscard]] double compression_ratio_pct() const noexcept;
  /// File frame index of an analysed row.
  [[nodiscard]] std::size_t file_frame(std::size_t row) const noexcept { return row + first_frame; }
  /// The keys as file frame indices.
  [[nodiscard]] std::vector<std::size_t> file_keys() const;
};

/// A percentage of the analysed frames as a key count: round(pct / 100 x frames), at least 2 and
/// at most frames.
std::size_t key_count_for_ratio(double pct, std::size_t frames) noexcept;

/// The analysed frames of a motion: [first, frames) where first is the number of leading
/// synthetic frames (detect_leading_synthetic_frames: a T-pose, all-zero frames) unless
/// keep_tpose, else 0. Errors as detect_leading_synthetic_frames (kept or not).
Result<std::size_t> first_analysed_frame(const Motion& motion, bool keep_tpose);

/// The checks extract_keys runs on its options before it looks at the motion: a known method, a
/// ratio in (0, 100], an error budget with max_cm > 0 or max_deg > 0 (max_deg with a selector of
/// SelectorCapabilities::angle_budget only), no selector.pinned, pinned_frames with a selector of
/// SelectorCapabilities::pins only, a user unit > 0 (what needs the frames, such as a key count above them,
/// is checked by extract_keys). For callers that check options once before many motions (Python's
/// keypose.dask.batch).
Result<void> check_extract_options(const ExtractOptions& options);

/// Runs features -> the selector named options.method under options.budget -> reconstruct ->
/// metrics on motion: one selection per call, whatever the budget. kInvalidArgument (a message
/// naming the option field) for an unknown method, a budget out of range (a ratio outside
/// (0, 100], a count outside [2, analysed frames], max_cm <= 0), a user unit <= 0, fewer than 2
/// analysed frames, and whatever the stages reject (alpha outside (-1, 1), an unknown excluded
/// joint); kEmpty for a motion without frames or channels; kLimit when memory runs out in a stage
/// ("out of memory extracting the keys of N frames with method M"; never an exception).
Result<Extraction> extract_keys(const Motion& motion, const ExtractOptions& options = {});
/// The same, with the motion's own frames as `analysed` (the skipped rows erased in place)
/// instead of a copy: one channel matrix less per file. Once the options and the frame count have
/// passed their checks (which leave it untouched when they fail), the motion is left empty
/// (Motion{}), whether or not a later stage fails.
Result<Extraction> extract_keys(Motion&& motion, const ExtractOptions& options = {});
/// From a loaded file: the ASF's `:units length` is the unit hint (unless options.unit says
/// otherwise), the file name is the Extraction's source_file and errors are located in it.
Result<Extraction> extract_keys(const LoadedMotion& loaded, ExtractOptions options = {});
/// The same, taking the loaded frames over (no copy); loaded.motion is left empty.
Result<Extraction> extract_keys(LoadedMotion&& loaded, ExtractOptions options = {});

/// The four calls above with the large buffers (analysed copy, features, reconstruction, the
/// position error's distances) taken from workspace's spares (workspace.h) instead of allocated:
/// the same Extraction to the bit. Give it back (Workspace::give_back) when done with it, and the
/// next file's extraction reuses its memory.
Result<Extraction> extract_keys(const Motion& motion, const ExtractOptions& options, Workspace& workspace);
Result<Extraction> extract_keys(Motion&& motion, const ExtractOptions& options, Workspace& workspace);
Result<Extraction> extract_keys(const LoadedMotion& loaded, ExtractOptions options, Workspace& workspace);
Result<Extraction> extract_keys(LoadedMotion&& loaded, ExtractOptions options, Workspace& workspace);

/// Loads path (load_motion, load.h) and extracts its keys: the short way from a file to a result.
Result<Extraction> extract_file(const std::string& path, const ExtractOptions& options = {},
                                const LoadOptions& load = {});

}  // namespace keypose
