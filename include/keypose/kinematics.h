#pragma once
// Rotations and forward kinematics. Conventions (docs/conventions.md): right-handed, column
// vectors, a joint's Euler channels compose in the order they are listed (intrinsic): for
// "Zrotation Yrotation Xrotation", R = Rz * Ry * Rx. World = parent_world * T(offset) * R.
// Angles at this API are in degrees; positions in skeleton units.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// Unit quaternion (w, x, y, z).
struct Quat {
  double w = 1.0;
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// 3x3 matrix, row-major: m[r * 3 + c]. Acts on column vectors (v' = M v). Identity by default.
struct Mat3 {
  std::array<double, 9> m = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  [[nodiscard]] double operator()(int r, int c) const noexcept {
    return m[static_cast<std::size_t>(r * 3 + c)];
  }
  double& operator()(int r, int c) noexcept { return m[static_cast<std::size_t>(r * 3 + c)]; }
};

/// Sine and cosine of an angle given in degrees.
struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};
/// sin and cos of deg degrees, within 2 ulp of the exact values for |deg| < 1e15, and exact at
/// multiples of 90 (sin 180 = 0, not 1.2e-16). The reduction to [-45, 45] degrees is exact
/// (deg - 90 k is representable), then Taylor polynomials to x^17 / x^18 on [-pi/4, pi/4]: about
/// four times faster than std::sin + std::cos, which forward kinematics calls three times per
/// joint and frame. Non-finite deg gives NaN.
SinCos sincos_deg(double deg) noexcept;

/// Hamilton product: (a * b) rotates by b first, then by a.
Quat operator*(const Quat& a, const Quat& b) noexcept;
/// Rotates v by q (q assumed unit).
Vec3 rotate(const Quat& q, const Vec3& v) noexcept;
/// Rotation of deg degrees about axis 0 (x), 1 (y) or 2 (z), right-handed (counter-clockwise
/// looking down the axis towards the origin).
Quat axis_rotation(int axis, double deg) noexcept;
/// Rotation of a joint from its rotation channels in frame (channel order = composition order).
/// Unchecked primitive (called per joint and frame in the error measures and the exact budget):
/// frame.size() >= joint.first_channel + joint.channels.size() is the caller's to ensure; the
/// checked counterparts are local_rotations and the overload by index below.
Quat joint_rotation(const Joint& joint, std::span<const double> frame) noexcept;
/// Same rotation as a matrix (cheaper than joint_rotation when the result is applied to vectors).
/// Unchecked primitive, as joint_rotation.
Mat3 joint_rotation_matrix(const Joint& joint, std::span<const double> frame) noexcept;
/// joint_rotation of joint `joint` of motion.skeleton in frame `frame`, checked:
/// kInvalidArgument when the motion fails check_motion, joint >= joints or frame >= frames.
Result<Quat> joint_rotation(const Motion& motion, std::size_t joint, std::size_t frame);

/// Conjugate (w, -x, -y, -z): the inverse of a unit quaternion.
Quat conjugate(const Quat& q) noexcept;
/// Inverse of any non-zero quaternion (conjugate / |q|^2). Precondition: q != 0.
Quat inverse(const Quat& q) noexcept;
/// |q|.
double norm(const Quat& q) noexcept;
/// q / |q|; the identity for a zero quaternion.
Quat normalize(const Quat& q) noexcept;
/// 4D dot product; |dot| is the cosine of half the angle between two unit rotations.
double dot(const Quat& a, const Quat& b) noexcept;
/// Spherical linear interpolation from a (t = 0) to b (t = 1) along the shorter arc (q and -q are
/// the same rotation). Unit inputs; result is unit. Falls back to normalized lerp when a ~ b.
Quat slerp(const Quat& a, const Quat& b, double t) noexcept;
/// Angle of the rotation taking a to b, in degrees, in [0, 180]. Unit inputs.
double angle_between_deg(const Quat& a, const Quat& b) noexcept;

/// Rotation matrix of a unit quaternion.
Mat3 to_matrix(const Quat& q) noexcept;
/// Unit quaternion (w >= 0) of a rotation matrix. Precondition: m is orthonormal, det +1.
Quat to_quat(const Mat3& m) noexcept;
/// Matrix product a * b.
Mat3 operator*(const Mat3& a, const Mat3& b) noexcept;
/// Matrix times column vector.
Vec3 operator*(const Mat3& a, const Vec3& v) noexcept;
/// Transpose (the inverse of a rotation).
Mat3 transpose(const Mat3& a) noexcept;
/// Rotation matrix of deg degrees about axis 0 (x), 1 (y) or 2 (z).
Mat3 axis_rotation_matrix(int axis, double deg) noexcept;

/// The six Tait-Bryan orders, named by the order the channels are listed in: kZXY is
/// "Zrotation Xrotation Yrotation", R = Rz * Rx * Ry (intrinsic).
enum class EulerOrder : std::uint8_t { kXYZ, kXZY, kYXZ, kYZX, kZXY, kZYX };
/// All six, for loops in tests and tools.
inline constexpr std::array<EulerOrder, 6> kEulerOrders = {EulerOrder::kXYZ, EulerOrder::kXZY,
                                                           EulerOrder::kYXZ, EulerOrder::kYZX,
                                                           EulerOrder::kZXY, EulerOrder::kZYX};
/// "XYZ" ... "ZYX".
const char* euler_order_name(EulerOrder order) noexcept;
/// Axis indices (0 x, 1 y, 2 z) in composition order: kZXY -> {2, 0, 1}.
std::array<int, 3> euler_axes(EulerOrder order) noexcept;
/// The order of a joint's rotation channels; nullopt unless it has exactly three rotation
/// channels on three distinct axes (position channels are ignored).
std::optional<EulerOrder> euler_order_of(const Joint& joint) noexcept;
/// Rotation of Euler angles in degrees, angles[i] about euler_axes(order)[i]:
/// R = R_a0(angles[0]) * R_a1(angles[1]) * R_a2(angles[2]).
Quat euler_to_quat(EulerOrder order, const std::array<double, 3>& angles_deg) noexcept;
Mat3 euler_to_matrix(EulerOrder order, const std::array<double, 3>& angles_deg) noexcept;
/// Inverse of euler_to_matrix: degrees, angles[1] in [-90, 90], angles[0] and angles[2] in
/// (-180, 180]. At gimbal lock (|angles[1]| = 90) angles[2] is set to 0.
std::array<double, 3> matrix_to_euler(EulerOrder order, const Mat3& m) noexcept;
std::array<double, 3> quat_to_euler(EulerOrder order, const Quat& q) noexcept;

/// World positions of one frame: one per joint (skeleton order), then one per End Site (in joint
/// order, each joint's end sites in file order). Skeleton units.
struct Pose {
  std::vector<Vec3> joints;
  std::vector<Vec3> end_sites;
};

/// Forward kinematics of one frame of channel values. Position channels, where a joint has them,
/// replace its OFFSET as the translation from the parent (docs/conventions.md explains why). A
/// joint with only some position channels keeps the OFFSET component of the missing axes.
/// kInvalidArgument when the skeleton fails check_skeleton or frame.size() !=
/// skeleton.channel_count(). (The allocation-free kernels that the position error and the
/// optimal selector pose with are private: src/kinematics/fk_kernels.h.)
Result<void> forward_kinematics(const Skeleton& skeleton, std::span<const double> frame, Pose& out);
Result<Pose> forward_kinematics(const Skeleton& skeleton, std::span<const double> frame);

/// Points per frame in the flat layout: joints (skeleton order), then End Sites (as in Pose).
std::size_t fk_point_count(const Skeleton& skeleton) noexcept;

/// World positions of every frame of a motion, flat: out[f * P + i] with P = fk_point_count
/// (joints, then end sites). out is resized to frames * P (no other allocation once it has that
/// capacity; one scratch allocation per call). Skeleton units. kInvalidArgument when the motion
/// fails check_motion.
Result<void> world_positions(const Motion& motion, std::vector<Vec3>& out);
Result<std::vector<Vec3>> world_positions(const Motion& motion);
/// Frames [first, first + count) only, into out (size count * P), e.g. for a thread's chunk.
/// scratch is resized to the joint count. kInvalidArgument when the motion fails check_motion,
/// first + count > motion.frames or out.size() != count * P.
Result<void> world_positions(const Motion& motion, std::size_t first, std::size_t count, std::span<Vec3> out,
                             std::vector<Mat3>& scratch);

/// Local joint rotations of every frame, flat: out[f * J + j] = joint_rotation(joint j, frame f),
/// J = joint count; out is resized to frames * J. Joints without rotation channels get identity.
/// kInvalidArgument when the motion fails check_motion.
Result<void> local_rotations(const Motion& motion, std::vector<Quat>& out);

}  // namespace keypose
