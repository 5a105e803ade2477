#pragma once
// Detection of the synthetic T-pose frame that the cgspeed CMU conversions put before the capture.

#include <cstddef>
#include <optional>

#include "keypose/motion.h"

namespace keypose {

/// Thresholds of the T-pose test (see docs/algorithms.md, "CMU T-pose").
struct TposeOptions {
  double root_rotation_epsilon_deg = 1e-6;  ///< frame 0 root rotations must all be within this of 0
  double jump_factor = 8.0;  ///< frame 0→1 change must exceed this × the median frame-to-frame change
  double min_jump_deg = 1.0;  ///< ... and be at least this large (RMS over rotation channels, degrees)
};

/// Returns 0 when frame 0 is an added T-pose, nullopt otherwise. Frame 0 is taken as a T-pose
/// when its root rotation is exactly zero and the rotation channels jump from frame 0 to frame 1
/// far more than between any usual pair of neighbouring frames: the converter pasted a neutral
/// pose in front of the capture. Needs at least 3 frames.
std::optional<std::size_t> detect_tpose(const Motion& motion, const TposeOptions& options = {});

}  // namespace keypose
