#pragma once
// The scalar steps of a joint's transform, shared by the rotations (rotation.cpp:
// joint_rotation_matrix, euler_to_matrix) and the scalar forward kinematics
// (forward_kinematics.cpp). Private to src/kinematics; internal linkage as in angle_kernels.h.

#include <cstddef>
#include <span>

#include "angle_kernels.h"
#include "keypose/kinematics.h"
#include "keypose/motion.h"

namespace keypose::detail {
namespace {

// Right-multiplies m by the elementary rotation about axis by an angle with sine s and cosine c:
// m = m * R_axis. Only the two columns orthogonal to the axis change (6 multiply-adds per row
// pair), which keeps forward kinematics cheap: world = parent * T * Ra * Rb * Rc is built by
// applying each channel in its listed order.
inline void post_rotate(Mat3& m, int axis, double s, double c) noexcept {
  // Columns (p, q) that mix: x -> (1, 2), y -> (2, 0), z -> (0, 1); R_axis maps
  // col_p' = c * col_p + s * col_q, col_q' = -s * col_p + c * col_q.
  const int p = (axis + 1) % 3;
  const int q = (axis + 2) % 3;
  for (int r = 0; r < 3; ++r) {
    const double a = m(r, p);
    const double b = m(r, q);
    m(r, p) = c * a + s * b;
    m(r, q) = -s * a + c * b;
  }
}

// Translation of a joint from the parent in this frame: the OFFSET, with every position channel
// replacing its component (docs/conventions.md, "Position channels").
inline Vec3 joint_translation(const Joint& joint, std::span<const double> frame) noexcept {
  Vec3 t = joint.offset;
  const std::size_t n = joint.channels.size();
  for (std::size_t k = 0; k < n; ++k) {
    const ChannelType type = joint.channels[k];
    if (is_rotation(type)) continue;
    const double v = frame[joint.first_channel + k];
    switch (channel_axis(type)) {
      case 0: t.x = v; break;
      case 1: t.y = v; break;
      default: t.z = v; break;
    }
  }
  return t;
}

// Applies the joint's rotation channels, in listed order, to the right of m.
inline void apply_joint_rotation(Mat3& m, const Joint& joint, std::span<const double> frame) noexcept {
  const std::size_t n = joint.channels.size();
  for (std::size_t k = 0; k < n; ++k) {
    const ChannelType type = joint.channels[k];
    if (!is_rotation(type)) continue;
    const SinCos sc = sincos_deg_inline(frame[joint.first_channel + k]);
    post_rotate(m, channel_axis(type), sc.sin, sc.cos);
  }
}

}  // namespace
}  // namespace keypose::detail
