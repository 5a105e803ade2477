#pragma once
// Error where it shows: joint positions after forward kinematics, in centimetres, and the
// angular error of every joint. (Error budgets, the fewest keys that keep it under a bound, are a
// KeyBudget of ExtractOptions, pipeline.h.) The paper's E (keypose/metrics.h) sums squared degrees and
// skeleton units over channels, which an animator cannot read; this is the measure of ACL and of production
// tools.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/cmu_unit.h"
#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/reconstruct.h"

namespace keypose {

struct PositionErrorOptions {
  double unit_cm = kCmuUnitCm;  ///< centimetres per skeleton unit (> 0)
  /// Also measure the angular error of every joint (joint_*_deg, angle_*_deg); false leaves
  /// those empty / 0 and halves the work when only centimetres are wanted.
  bool angles = true;
};

/// Where the largest position error happened.
struct WorstPoint {
  std::size_t frame = 0;  ///< frame index of the motions compared (0-based)
  std::size_t joint = 0;  ///< index into skeleton.joints
  std::string joint_name;
  double cm = 0.0;
};

/// Position error over every frame and joint (joint origins; End Sites are not counted), cm, and
/// angular error of the local joint rotations, degrees.
struct PositionError {
  double mean_cm = 0.0;  ///< mean over frames x joints of the distance
  double rms_cm = 0.0;   ///< root mean square of the same distances
  double max_cm = 0.0;
  double p95_cm = 0.0;  ///< 95th percentile (nearest rank)
  WorstPoint worst;
  std::vector<double> frame_mean_cm;   ///< per frame: mean over joints
  std::vector<double> frame_max_cm;    ///< per frame: max over joints
  std::vector<double> joint_mean_cm;   ///< per joint (skeleton order): mean over frames
  std::vector<double> joint_max_cm;    ///< per joint: max over frames
  std::vector<double> joint_mean_deg;  ///< per joint: mean angle between the local rotations
  std::vector<double> joint_max_deg;   ///< per joint: max of that angle
  double angle_mean_deg = 0.0;         ///< mean over frames x joints (joints with rotations)
  double angle_max_deg = 0.0;
};

/// Compares two motions on the same skeleton frame by frame. kMismatch when the skeletons' channel
/// counts or the frame counts differ; kInvalidArgument when unit_cm <= 0 or there are no frames.
Result<PositionError> position_error(const Motion& original, const Motion& reconstructed,
                                     const PositionErrorOptions& options = {});

}  // namespace keypose
