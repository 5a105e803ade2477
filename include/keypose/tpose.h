#pragma once
// Detection of the synthetic frames that converters put before the capture: the T-pose frame of
// the cgspeed CMU conversions, and copies that add an all-zero bind pose as well
// (docs/conventions.md, "Leading synthetic frames").

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// Thresholds of the T-pose test (see docs/algorithms.md, "CMU T-pose").
struct TposeOptions {
  double root_rotation_epsilon_deg = 1e-6;  ///< frame 0 root rotations must all be within this of 0
  double jump_factor = 8.0;   ///< frame 0→1 change must exceed this × the median frame-to-frame change
  double min_jump_deg = 1.0;  ///< ... and be at least this large (RMS over rotation channels, degrees)
  std::size_t max_leading_frames = 16;  ///< at most this many leading frames are synthetic
};

/// What a leading synthetic frame is.
enum class SyntheticFrameKind : std::uint8_t {
  kTpose,    ///< "t-pose": root rotation zero, far from the capture that follows (the jump test)
  kAllZero,  ///< "all-zero": every channel exactly 0, root position included (a bind pose)
};
/// "t-pose", "all-zero".
const char* synthetic_frame_kind_name(SyntheticFrameKind kind) noexcept;

struct SyntheticFrame {
  std::size_t frame = 0;  ///< file frame (0-based)
  SyntheticFrameKind kind = SyntheticFrameKind::kTpose;
  friend bool operator==(const SyntheticFrame&, const SyntheticFrame&) = default;
};
/// The frames as one line: "0, T-pose" when every one is a T-pose (the CMU files), else
/// "0 t-pose, 1 all-zero" (what `keypose extract` and the report print of the skipped frames).
std::string synthetic_frames_text(const std::vector<SyntheticFrame>& frames);

/// The synthetic frames before the capture, frames 0, 1, ... in order (empty when frame 0 is
/// capture). Frame i is synthetic when every frame before it is and either (all-zero) every
/// channel of it is exactly 0, or (t-pose) its root rotation channels are within
/// root_rotation_epsilon_deg of 0 and the RMS change of the rotation channels from it to the next
/// frame that is not all-zero (the capture candidate c) is at least min_jump_deg and more than
/// jump_factor x the median frame-to-frame change of the 200 steps from c on. At most
/// max_leading_frames frames, and at least two frames are left to analyse; needs 3 frames.
/// kInvalidArgument when the motion fails check_motion.
Result<std::vector<SyntheticFrame>> detect_leading_synthetic_frames(const Motion& motion,
                                                                    const TposeOptions& options = {});

/// The first t-pose frame among the leading synthetic frames, nullopt when there is none: 0 for the
/// cgspeed CMU files, where the converter pasted a neutral pose in front of the capture (its root
/// rotation is exactly zero and the rotation channels jump from it to frame 1 far more than between
/// any usual pair of neighbouring frames). Needs at least 3 frames. Errors as
/// detect_leading_synthetic_frames.
Result<std::optional<std::size_t>> detect_tpose(const Motion& motion, const TposeOptions& options = {});

}  // namespace keypose
