#pragma once
// Rotations and forward kinematics. Conventions (docs/conventions.md): right-handed, column
// vectors, a joint's Euler channels compose in the order they are listed (intrinsic): for
// "Zrotation Yrotation Xrotation", R = Rz * Ry * Rx. World = parent_world * T(offset) * R.

#include <span>
#include <vector>

#include "keypose/motion.h"

namespace keypose {

/// Unit quaternion (w, x, y, z).
struct Quat {
  double w = 1.0;
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

Quat operator*(const Quat& a, const Quat& b) noexcept;
/// Rotates v by q (q assumed unit).
Vec3 rotate(const Quat& q, const Vec3& v) noexcept;
/// Rotation of deg degrees about axis 0 (x), 1 (y) or 2 (z).
Quat axis_rotation(int axis, double deg) noexcept;
/// Rotation of a joint from its rotation channels in frame (channel order = composition order).
Quat joint_rotation(const Joint& joint, std::span<const double> frame) noexcept;

/// World positions of one frame: one per joint (skeleton order), then one per End Site (in joint
/// order, each joint's end sites in file order). Skeleton units.
struct Pose {
  std::vector<Vec3> joints;
  std::vector<Vec3> end_sites;
};

/// Forward kinematics of one frame of channel values (frame.size() == skeleton.channel_count()).
/// Position channels, where a joint has them, replace its OFFSET as the translation from the
/// parent (docs/conventions.md explains why).
void forward_kinematics(const Skeleton& skeleton, std::span<const double> frame, Pose& out);
Pose forward_kinematics(const Skeleton& skeleton, std::span<const double> frame);

}  // namespace keypose
