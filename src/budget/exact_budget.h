#pragma once
// Internal to the library: the exact error budget, behind select_max_error's method "optimal"
// (keypose/position_error.h). The fewest keys whose reconstruction keeps every joint of every
// frame within a position bound (cm after forward kinematics) and/or an angle bound (degrees
// between local rotations), as a shortest path over the segments that meet the bounds
// (docs/algorithms.md, "optimal --max-error").

#include <cstddef>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"

namespace keypose::detail {

struct ContactPromise;  // src/metrics/contact_promise.h

struct ExactBudgetOptions {
  /// Bound on the distance between every original and rebuilt joint origin (End Sites not
  /// counted, as position_error counts them), centimetres; 0: no position bound.
  double max_cm = 0.0;
  /// Bound on the angle between every joint's original and rebuilt local rotation (what
  /// position_error reports as angle_max_deg), degrees; 0: no angle bound. At least one of the
  /// two bounds must be > 0.
  double max_deg = 0.0;
  double unit_cm = kCmuUnitCm;     ///< centimetres per skeleton unit (> 0)
  ReconstructOptions reconstruct;  ///< how the frames between keys are rebuilt (reconstruct())
  /// Worker threads; 0: the machine's CPUs. The result does not depend on it, nor on a thread
  /// that cannot be started (the others do its share).
  std::size_t threads = 0;
  /// Rows kept as keys (sorted, unique, check_pinned): the fewest keys among the key sets that
  /// hold them, as no segment may span a pinned row.
  std::vector<std::size_t> pinned;
  /// The promises beyond the two bounds on the same motion (src/metrics/contact_promise.h; null
  /// or inactive: none): the contact promise and the promises per joint. A segment is feasible
  /// only if every frame of it also keeps every standing foot joint and every joint a rule
  /// names within its bound. It counts as a bound: max_cm and max_deg may then both be 0.
  const ContactPromise* contact = nullptr;
};

/// The provably fewest keys (rows of analysed: sorted, first 0, last frames - 1) whose
/// reconstruction with options.reconstruct meets every bound given on every frame and joint, as
/// position_error measures it; among the key sets of that size, the one with the least summed
/// joint position error (position_mean_cm), ties to the earlier keys. method "optimal"; params:
/// keys, max_error_cm and/or max_angle_deg (the bounds given), measured_max_cm (and
/// measured_max_deg with an angle bound) and position_mean_cm of the result, tested_segments and
/// posed_frames (the work done), pinned (the count, when given). kInvalidArgument for fewer than 2
/// frames, a negative or non-finite bound, no bound at all, unit_cm <= 0, or pins that fail
/// check_pinned.
Result<KeySelection> select_fewest_keys_within(const Motion& analysed, const ExactBudgetOptions& options);

}  // namespace keypose::detail
