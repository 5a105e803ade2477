#pragma once
// Error where it shows: joint positions after forward kinematics, in centimetres, and the
// angular error of every joint; and error budgets (the fewest keys that keep the position error
// under a bound). The paper's E (keypose/metrics.h) sums squared degrees and skeleton units over
// channels, which an animator cannot read; this is the measure of ACL and of production tools.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"

namespace keypose {

/// Centimetres per skeleton unit of the CMU files: their unit is 1/0.45 inch (ASF
/// ":units length 0.45"), so 1 unit = 2.54 / 0.45 cm = 5.644 cm.
inline constexpr double kCmuUnitCm = 2.54 / 0.45;

struct PositionErrorOptions {
  double unit_cm = kCmuUnitCm;  ///< centimetres per skeleton unit (> 0)
  /// Also measure the angular error of every joint (joint_*_deg, angle_*_deg); false leaves
  /// those empty / 0 and halves the work when only centimetres are wanted.
  bool angles = true;
};

/// Where the largest position error happened.
struct WorstPoint {
  std::size_t frame = 0;   ///< frame index of the motions compared (0-based)
  std::size_t joint = 0;   ///< index into skeleton.joints
  std::string joint_name;
  double cm = 0.0;
};

/// Position error over every frame and joint (joint origins; End Sites are not counted), cm, and
/// angular error of the local joint rotations, degrees.
struct PositionError {
  double mean_cm = 0.0;  ///< mean over frames x joints of the distance
  double rms_cm = 0.0;   ///< root mean square of the same distances
  double max_cm = 0.0;
  double p95_cm = 0.0;   ///< 95th percentile (nearest rank)
  WorstPoint worst;
  std::vector<double> frame_mean_cm;  ///< per frame: mean over joints
  std::vector<double> frame_max_cm;   ///< per frame: max over joints
  std::vector<double> joint_mean_deg; ///< per joint: mean angle between the local rotations
  std::vector<double> joint_max_deg;  ///< per joint: max of that angle
  double angle_mean_deg = 0.0;        ///< mean over frames x joints (joints with rotations)
  double angle_max_deg = 0.0;
};

/// The k-th smallest of values (k 0-based, k < values.size(), no NaN): what std::nth_element
/// gives, in two passes instead of its ~10 ns per value. Values are bucketed by the top 16 bits
/// of an order-preserving key of their bits; only the bucket holding rank k is then selected
/// exactly. Reorders values.
double kth_smallest(std::span<double> values, std::size_t k);

/// Compares two motions on the same skeleton frame by frame. kMismatch when the skeletons' channel
/// counts or the frame counts differ; kInvalidArgument when unit_cm <= 0 or there are no frames.
Result<PositionError> position_error(const Motion& original, const Motion& reconstructed,
                                     const PositionErrorOptions& options = {});

/// Largest joint position error in cm of reconstructed frames [first, last] against original,
/// with early exit: returns as soon as a frame exceeds stop_above_cm (then the value returned is
/// only known to exceed it). Preconditions as for position_error, first <= last < frames.
double max_position_error_cm(const Motion& original, const Motion& reconstructed, std::size_t first,
                             std::size_t last, double unit_cm, double stop_above_cm);

/// An error budget: keys whose reconstruction stays within max_cm on every frame and joint, as few
/// as the method's search finds (see select_max_error; the fewest for method optimal).
struct ErrorBudget {
  double max_cm = 1.0;  ///< the bound, centimetres (> 0; optimal: >= 0, 0 none)
  /// Method optimal only: bound on every joint's local rotation error (position_error's
  /// angle_max_deg), degrees; 0: none.
  double max_deg = 0.0;
  PositionErrorOptions position;
  ReconstructOptions reconstruct;      ///< how frames between keys are rebuilt
};

/// Keys of method under an error budget. greedy: keys are removed, cheapest first by the largest
/// position error of the segment they would leave (the segment is rebuilt with reconstruct()
/// and posed), and a key whose removal would break the bound stays; the result meets the bound by
/// construction. optimal: the provably fewest keys that meet max_cm and/or max_deg, the least
/// summed position error among them (a shortest path over the segments that meet the bounds;
/// params as src/select/exact_budget.h lists them). Any other method: the smallest key count for
/// which the method's selection meets the bound, by bisection over the key count (the position
/// error of a method's selection is not strictly monotone in the count, so a smaller count can
/// exist; all frames as keys always meets it). params gain max_cm and measured max_cm.
/// kInvalidArgument for an unknown method, max_cm <= 0 (optimal: no bound at all), or max_deg
/// with a method other than optimal.
Result<KeySelection> select_max_error(const SelectorInput& input, std::string_view method,
                                      const SelectionRequest& request, const ErrorBudget& budget);

}  // namespace keypose
