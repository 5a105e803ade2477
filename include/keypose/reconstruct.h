#pragma once
// Rebuilding a motion from its key frames.

#include <array>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "keypose/kinematics.h"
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

/// The frames between two keys, rebuilt one at a time into caller storage exactly as
/// reconstruct() rebuilds them (reconstruct() is built on it): for callers that try many
/// segments without building whole motions (optimal --objective position). Holds a reference to
/// the motion, which must outlive it; one instance per thread.
class SegmentInterpolator {
 public:
  SegmentInterpolator(const Motion& motion, const ReconstructOptions& options);
  /// Starts the segment between key frames a < b (their rotations, for slerp, are computed here).
  void set_segment(std::size_t a, std::size_t b);
  /// Writes frame a + offset (0 < offset < b - a) of the current segment into out, which holds
  /// motion.channels() values.
  void frame(std::size_t offset, std::span<double> out) const;

 private:
  struct SlerpJoint {
    const Joint* joint;
    std::array<std::size_t, 3> cols;
    EulerOrder order;
  };
  const Motion& motion_;
  ReconstructOptions options_;
  // Per channel, one byte each (a std::vector<bool> bit test per value kept frame() from being
  // vectorised): a rotation channel; written by a slerp joint.
  std::vector<unsigned char> is_rotation_;
  std::vector<unsigned char> slerped_;
  bool plain_linear_ = true;  // every channel linear, none unwrapped: frame() is one plain loop
  std::vector<SlerpJoint> slerp_joints_;
  std::vector<std::pair<Quat, Quat>> ends_;  // per slerp joint: rotation at a and at b
  std::size_t a_ = 0;
  std::size_t b_ = 0;
};

/// A motion with motion.frames frames whose key frames equal the original's and whose other frames
/// are interpolated. keys: sorted unique frame indices of motion, first 0 and last frames-1.
Motion reconstruct(const Motion& motion, std::span<const std::size_t> keys,
                   const ReconstructOptions& options = {});

}  // namespace keypose
