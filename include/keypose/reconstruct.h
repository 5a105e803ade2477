#pragma once
// Rebuilding a motion from its key frames.

#include <cstddef>
#include <span>

#include "keypose/motion.h"

namespace keypose {

enum class Interpolation : unsigned char {
  kLinear,  ///< the paper's: every channel linearly between neighbouring keys
  kSlerp,   ///< per-joint quaternion slerp for rotations, linear for positions
};

struct ReconstructOptions {
  Interpolation interpolation = Interpolation::kLinear;
  /// Linear only: unwrap Euler angles between keys so a ±180° wrap is not interpolated the long
  /// way. Off by default, as in the paper.
  bool unwrap_angles = false;
};

/// The frames of motion [first, first + count) as a motion of their own (same skeleton).
Motion slice_frames(const Motion& motion, std::size_t first, std::size_t count);

/// A motion with motion.frames frames whose key frames equal the original's and whose other frames
/// are interpolated. keys: sorted unique frame indices of motion, first 0 and last frames-1.
Motion reconstruct(const Motion& motion, std::span<const std::size_t> keys,
                   const ReconstructOptions& options = {});

}  // namespace keypose
