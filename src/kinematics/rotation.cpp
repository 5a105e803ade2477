// Rotations: the sine and cosine of degrees, quaternions, 3x3 matrices, Euler angles, and the
// local rotations of a motion's joints (keypose/kinematics.h). Compiled without floating-point
// contraction: this is the reference math (the FMA flag is fk_lanes.cpp's alone).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "angle_kernels.h"
#include "joint_transform.h"
#include "keypose/kinematics.h"

namespace keypose {

using detail::apply_joint_rotation;
using detail::kRadToDeg;
using detail::post_rotate;

SinCos sincos_deg(double deg) noexcept { return detail::sincos_deg_inline(deg); }

// ---- quaternions ---------------------------------------------------------------------------

Quat operator*(const Quat& a, const Quat& b) noexcept {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Vec3 rotate(const Quat& q, const Vec3& v) noexcept {
  // v' = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z): the expanded q v q*.
  const double tx = 2.0 * (q.y * v.z - q.z * v.y);
  const double ty = 2.0 * (q.z * v.x - q.x * v.z);
  const double tz = 2.0 * (q.x * v.y - q.y * v.x);
  return {v.x + q.w * tx + (q.y * tz - q.z * ty), v.y + q.w * ty + (q.z * tx - q.x * tz),
          v.z + q.w * tz + (q.x * ty - q.y * tx)};
}

Quat axis_rotation(int axis, double deg) noexcept {
  const SinCos h = sincos_deg(0.5 * deg);
  const double s = h.sin;
  Quat q{h.cos, 0.0, 0.0, 0.0};
  switch (axis) {
    case 0: q.x = s; break;
    case 1: q.y = s; break;
    default: q.z = s; break;
  }
  return q;
}

Quat joint_rotation(const Joint& joint, std::span<const double> frame) noexcept {
  Quat q;
  const std::size_t n = joint.channels.size();
  for (std::size_t k = 0; k < n; ++k) {
    const ChannelType type = joint.channels[k];
    if (!is_rotation(type)) continue;
    q = q * axis_rotation(channel_axis(type), frame[joint.first_channel + k]);
  }
  return q;
}

Mat3 joint_rotation_matrix(const Joint& joint, std::span<const double> frame) noexcept {
  Mat3 m;
  apply_joint_rotation(m, joint, frame);
  return m;
}

Quat conjugate(const Quat& q) noexcept { return {q.w, -q.x, -q.y, -q.z}; }

double dot(const Quat& a, const Quat& b) noexcept { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }

double norm(const Quat& q) noexcept { return std::sqrt(dot(q, q)); }

Quat inverse(const Quat& q) noexcept {
  const double n2 = dot(q, q);
  return {q.w / n2, -q.x / n2, -q.y / n2, -q.z / n2};
}

Quat normalize(const Quat& q) noexcept {
  const double n = norm(q);
  if (!(n > 0.0)) return {};
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Quat slerp(const Quat& a, const Quat& b, double t) noexcept {
  double d = dot(a, b);
  Quat e = b;
  if (d < 0.0) {  // q and -q are one rotation: take the shorter arc
    d = -d;
    e = {-b.w, -b.x, -b.y, -b.z};
  }
  double wa = 1.0 - t;
  double wb = t;
  // Below ~0.03 degrees apart sin(theta) loses precision; lerp is exact to O(theta^2) there.
  if (d < 1.0 - 1e-12) {
    const double theta = std::acos(std::min(d, 1.0));
    const double s = std::sin(theta);
    wa = std::sin((1.0 - t) * theta) / s;
    wb = std::sin(t * theta) / s;
  }
  return normalize({wa * a.w + wb * e.w, wa * a.x + wb * e.x, wa * a.y + wb * e.y, wa * a.z + wb * e.z});
}

double angle_between_deg(const Quat& a, const Quat& b) noexcept {
  // The rotation from a to b is r = conj(a) b, of angle 2 atan2(|r.xyz|, |r.w|). Unlike
  // 2 acos(|a . b|), this keeps its precision near 0: acos(1 - 1 ulp) is already 1.7e-6 degrees,
  // which an identical pair would report; here it gives ~1e-15 degrees of rounding, and exactly 0
  // for identical inputs (a channel the reconstruction left as it was).
  if (a.w == b.w && a.x == b.x && a.y == b.y && a.z == b.z) return 0.0;
  const Quat r = conjugate(a) * b;
  const double v = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
  return 2.0 * std::atan2(v, std::abs(r.w)) * kRadToDeg;
}

// ---- matrices --------------------------------------------------------------------------------

Mat3 to_matrix(const Quat& q) noexcept {
  const double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const double wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  Mat3 m;
  m.m = {1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy), 2 * (xy + wz),    1 - 2 * (xx + zz),
         2 * (yz - wx),     2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)};
  return m;
}

Quat to_quat(const Mat3& m) noexcept {
  // Shepperd's method: divide by the largest of the four diagonal combinations for stability.
  const double tr = m(0, 0) + m(1, 1) + m(2, 2);
  Quat q;
  if (tr >= m(0, 0) && tr >= m(1, 1) && tr >= m(2, 2)) {
    const double s = 2.0 * std::sqrt(std::max(1.0 + tr, 0.0));
    q = {0.25 * s, (m(2, 1) - m(1, 2)) / s, (m(0, 2) - m(2, 0)) / s, (m(1, 0) - m(0, 1)) / s};
  } else if (m(0, 0) >= m(1, 1) && m(0, 0) >= m(2, 2)) {
    const double s = 2.0 * std::sqrt(std::max(1.0 + m(0, 0) - m(1, 1) - m(2, 2), 0.0));
    q = {(m(2, 1) - m(1, 2)) / s, 0.25 * s, (m(0, 1) + m(1, 0)) / s, (m(0, 2) + m(2, 0)) / s};
  } else if (m(1, 1) >= m(2, 2)) {
    const double s = 2.0 * std::sqrt(std::max(1.0 + m(1, 1) - m(0, 0) - m(2, 2), 0.0));
    q = {(m(0, 2) - m(2, 0)) / s, (m(0, 1) + m(1, 0)) / s, 0.25 * s, (m(1, 2) + m(2, 1)) / s};
  } else {
    const double s = 2.0 * std::sqrt(std::max(1.0 + m(2, 2) - m(0, 0) - m(1, 1), 0.0));
    q = {(m(1, 0) - m(0, 1)) / s, (m(0, 2) + m(2, 0)) / s, (m(1, 2) + m(2, 1)) / s, 0.25 * s};
  }
  if (q.w < 0.0) q = {-q.w, -q.x, -q.y, -q.z};
  return normalize(q);
}

Mat3 operator*(const Mat3& a, const Mat3& b) noexcept {
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r(i, j) = a(i, 0) * b(0, j) + a(i, 1) * b(1, j) + a(i, 2) * b(2, j);
    }
  }
  return r;
}

Vec3 operator*(const Mat3& a, const Vec3& v) noexcept {
  return {a(0, 0) * v.x + a(0, 1) * v.y + a(0, 2) * v.z, a(1, 0) * v.x + a(1, 1) * v.y + a(1, 2) * v.z,
          a(2, 0) * v.x + a(2, 1) * v.y + a(2, 2) * v.z};
}

Mat3 transpose(const Mat3& a) noexcept {
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = a(j, i);
  }
  return r;
}

Mat3 axis_rotation_matrix(int axis, double deg) noexcept {
  Mat3 m;
  const SinCos sc = sincos_deg(deg);
  // Any axis but x and y is z, as in axis_rotation: post_rotate would index outside the matrix
  // for a negative one.
  post_rotate(m, axis == 0 || axis == 1 ? axis : 2, sc.sin, sc.cos);
  return m;
}

// ---- Euler angles ----------------------------------------------------------------------------

const char* euler_order_name(EulerOrder order) noexcept {
  switch (order) {
    case EulerOrder::kXYZ: return "XYZ";
    case EulerOrder::kXZY: return "XZY";
    case EulerOrder::kYXZ: return "YXZ";
    case EulerOrder::kYZX: return "YZX";
    case EulerOrder::kZXY: return "ZXY";
    case EulerOrder::kZYX: break;
  }
  return "ZYX";
}

std::array<int, 3> euler_axes(EulerOrder order) noexcept {
  switch (order) {
    case EulerOrder::kXYZ: return {0, 1, 2};
    case EulerOrder::kXZY: return {0, 2, 1};
    case EulerOrder::kYXZ: return {1, 0, 2};
    case EulerOrder::kYZX: return {1, 2, 0};
    case EulerOrder::kZXY: return {2, 0, 1};
    case EulerOrder::kZYX: break;
  }
  return {2, 1, 0};
}

std::optional<EulerOrder> euler_order_of(const Joint& joint) noexcept {
  std::array<int, 3> axes{};
  std::size_t n = 0;
  for (const ChannelType t : joint.channels) {
    if (!is_rotation(t)) continue;
    if (n == 3) return std::nullopt;
    axes[n++] = channel_axis(t);
  }
  if (n != 3) return std::nullopt;
  for (const EulerOrder o : kEulerOrders) {
    if (euler_axes(o) == axes) return o;
  }
  return std::nullopt;  // a repeated axis
}

Quat euler_to_quat(EulerOrder order, const std::array<double, 3>& angles_deg) noexcept {
  const auto axes = euler_axes(order);
  return axis_rotation(axes[0], angles_deg[0]) * axis_rotation(axes[1], angles_deg[1]) *
         axis_rotation(axes[2], angles_deg[2]);
}

Mat3 euler_to_matrix(EulerOrder order, const std::array<double, 3>& angles_deg) noexcept {
  const auto axes = euler_axes(order);
  Mat3 m;
  for (std::size_t i = 0; i < 3; ++i) {
    const SinCos sc = sincos_deg(angles_deg[i]);
    post_rotate(m, axes[i], sc.sin, sc.cos);
  }
  return m;
}

std::array<double, 3> matrix_to_euler(EulerOrder order, const Mat3& m) noexcept {
  // R = R_i(a) R_j(b) R_k(c) with i, j, k distinct. With s = +1 for the cyclic orders (XYZ, YZX,
  // ZXY) and -1 for the others: R(i,k) = s sin b, R(j,k) = -s sin a cos b, R(k,k) = cos a cos b,
  // R(i,j) = -s cos b sin c, R(i,i) = cos b cos c.
  const auto [i, j, k] = euler_axes(order);
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sb = std::clamp(s * m(i, k), -1.0, 1.0);
  const double b = std::asin(sb);
  double a = 0.0;
  double c = 0.0;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-s * m(j, k), m(k, k));
    c = std::atan2(-s * m(i, j), m(i, i));
  } else {
    // Gimbal lock: only a + c (or a - c) is defined; put it all in a with c = 0, R = R_i(a) R_j(b),
    // where R(k,j) = s sin a and R(j,j) = cos a.
    a = std::atan2(s * m(k, j), m(j, j));
  }
  return {a * kRadToDeg, b * kRadToDeg, c * kRadToDeg};
}

std::array<double, 3> quat_to_euler(EulerOrder order, const Quat& q) noexcept {
  return matrix_to_euler(order, to_matrix(q));
}

Result<void> local_rotations(const Motion& motion, std::vector<Quat>& out) {
  if (auto ok = check_motion(motion, "motion"); !ok) return ok;
  const std::size_t nj = motion.skeleton.joints.size();
  out.resize(motion.frames * nj);
  for (std::size_t f = 0; f < motion.frames; ++f) {
    const auto frame = motion.frame(f);
    for (std::size_t j = 0; j < nj; ++j) {
      out[f * nj + j] = joint_rotation(motion.skeleton.joints[j], frame);
    }
  }
  return {};
}

Result<Quat> joint_rotation(const Motion& motion, std::size_t joint, std::size_t frame) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (joint >= motion.skeleton.joints.size()) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("joint {} is out of range: the skeleton has {} joints", joint,
                            motion.skeleton.joints.size()));
  }
  if (frame >= motion.frames) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("frame {} is out of range: the motion has {} frames", frame, motion.frames));
  }
  return joint_rotation(motion.skeleton.joints[joint], motion.frame(frame));
}

}  // namespace keypose
