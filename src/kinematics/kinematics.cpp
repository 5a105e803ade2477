#include "keypose/kinematics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "core/huge_pages.h"
#include "fk_kernels.h"

// The lane helpers (forward_kinematics_lanes) pass vectors by value between functions of this file only (all
// in an anonymous namespace, all inlined), so GCC's note that such an ABI differs with and without AVX
// concerns no interface anybody links against.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

// Helpers of forward_kinematics_lanes must be inlined into each of its target clones: a call
// between the AVX2 clone and a baseline function would pass the vectors in different registers.
#if defined(__GNUC__)
#define KEYPOSE_INLINE [[gnu::always_inline]] inline
#else
#define KEYPOSE_INLINE inline
#endif

namespace keypose {

using detail::kFkLanes;
using detail::kFkWideLanes;

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Vec3 add(const Vec3& a, const Vec3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }

// sin and cos of x radians for |x| <= pi/4, Taylor series: the first omitted terms, x^19/19! and
// x^20/20!, are below 1e-19 there. T is double or a vector of doubles (forward_kinematics_lanes).
template <typename T>
KEYPOSE_INLINE void sincos_small(T x, T& s, T& c) noexcept {
  const T x2 = x * x;
  s = x * (1.0 + x2 * (-1.0 / 6 +
                       x2 * (1.0 / 120 + x2 * (-1.0 / 5040 +
                                               x2 * (1.0 / 362880 +
                                                     x2 * (-1.0 / 39916800 +
                                                           x2 * (1.0 / 6227020800 +
                                                                 x2 * (-1.0 / 1307674368000.0 +
                                                                       x2 * (1.0 / 355687428096000.0)))))))));
  c = 1.0 +
      x2 * (-0.5 +
            x2 * (1.0 / 24 +
                  x2 * (-1.0 / 720 +
                        x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
                                                  x2 * (1.0 / 479001600 +
                                                        x2 * (-1.0 / 87178291200.0 +
                                                              x2 * (1.0 / 20922789888000.0 +
                                                                    x2 * (-1.0 / 6402373705728000.0)))))))));
}

// Nearest integer of v for |v| < 2^51, without a libm call (std::nearbyint is one on baseline
// x86-64): adding 1.5 * 2^52 leaves no fraction bits, so the sum is rounded to an integer (ties
// to even), and subtracting it back is exact. T is double or a vector of doubles.
template <typename T>
KEYPOSE_INLINE T round_to_integer(T v) noexcept {
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52
  const T shifted = v + kShift;
  return shifted - kShift;
}

// Angles at or beyond this many degrees take the slow exact path (fmod, std::sin).
constexpr double kLargeAngleDeg = 1e15;

// Right-multiplies m by the elementary rotation about axis by an angle with sine s and cosine c:
// m = m * R_axis. Only the two columns orthogonal to the axis change (6 multiply-adds per row
// pair), which keeps forward kinematics cheap: world = parent * T * Ra * Rb * Rc is built by
// applying each channel in its listed order.
void post_rotate(Mat3& m, int axis, double s, double c) noexcept {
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
Vec3 joint_translation(const Joint& joint, std::span<const double> frame) noexcept {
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
void apply_joint_rotation(Mat3& m, const Joint& joint, std::span<const double> frame) noexcept {
  const std::size_t n = joint.channels.size();
  for (std::size_t k = 0; k < n; ++k) {
    const ChannelType type = joint.channels[k];
    if (!is_rotation(type)) continue;
    const SinCos sc = sincos_deg(frame[joint.first_channel + k]);
    post_rotate(m, channel_axis(type), sc.sin, sc.cos);
  }
}

}  // namespace

SinCos sincos_deg(double deg) noexcept {
  // deg = 90 k + r with |r| <= 45 (a hair more when deg / 90 rounds across a half): 90 k is an
  // integer below 2^53 and deg - 90 k is a multiple of ulp(deg) smaller than deg, so r is exact
  // (no pi in the reduction, unlike sin(deg * pi / 180)).
  if (!(std::abs(deg) < kLargeAngleDeg)) {
    if (!std::isfinite(deg))
      return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    const double a = std::fmod(deg, 360.0) * kDegToRad;  // fmod is exact
    return {std::sin(a), std::cos(a)};
  }
  const double k = round_to_integer(deg * (1.0 / 90.0));
  const double r = deg - 90.0 * k;
  SinCos p;
  sincos_small(r * kDegToRad, p.sin, p.cos);
  switch (static_cast<long long>(k) & 3) {
    case 0: return p;
    case 1: return {p.cos, -p.sin};
    case 2: return {-p.sin, -p.cos};
    default: return {-p.cos, p.sin};
  }
}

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

// ---- forward kinematics ----------------------------------------------------------------------

std::size_t fk_point_count(const Skeleton& skeleton) noexcept {
  return skeleton.joints.size() + skeleton.end_site_count();
}

void detail::forward_kinematics(const Skeleton& skeleton, std::span<const double> frame,
                                std::span<Vec3> points, std::span<Mat3> world_rotations) noexcept {
  const std::size_t nj = skeleton.joints.size();
  assert(world_rotations.size() == nj);
  assert(points.size() == fk_point_count(skeleton));
  std::size_t site = nj;
  for (std::size_t j = 0; j < nj; ++j) {
    const Joint& joint = skeleton.joints[j];
    const Vec3 t = joint_translation(joint, frame);
    Mat3& w = world_rotations[j];
    if (joint.parent < 0) {
      points[j] = t;
      w = Mat3{};
    } else {
      // world = parent_world * T(t) * R: the joint sits at parent_pos + parent_rot * t.
      const auto p = static_cast<std::size_t>(joint.parent);
      points[j] = add(points[p], world_rotations[p] * t);
      w = world_rotations[p];
    }
    apply_joint_rotation(w, joint, frame);
    for (const Vec3& e : joint.end_sites) points[site++] = add(points[j], w * e);
  }
}

void detail::forward_kinematics(const Skeleton& skeleton, std::span<const double> frame, Pose& out) {
  const std::size_t nj = skeleton.joints.size();
  const std::size_t np = fk_point_count(skeleton);
  // Small skeletons (all real ones: <= 43 joints) use stack scratch; no allocation beyond out.
  constexpr std::size_t kStack = 96;
  std::array<Mat3, kStack> stack_rot;
  std::array<Vec3, kStack * 2> stack_pts;
  std::vector<Mat3> heap_rot;
  std::vector<Vec3> heap_pts;
  std::span<Mat3> rot;
  std::span<Vec3> pts;
  if (nj <= kStack && np <= stack_pts.size()) {
    rot = std::span<Mat3>(stack_rot.data(), nj);
    pts = std::span<Vec3>(stack_pts.data(), np);
  } else {
    heap_rot.resize(nj);
    heap_pts.resize(np);
    rot = heap_rot;
    pts = heap_pts;
  }
  detail::forward_kinematics(skeleton, frame, pts, rot);
  out.joints.assign(pts.begin(), pts.begin() + static_cast<std::ptrdiff_t>(nj));
  out.end_sites.assign(pts.begin() + static_cast<std::ptrdiff_t>(nj), pts.end());
}

namespace {

Result<void> check_frame(const Skeleton& skeleton, std::span<const double> frame) {
  if (auto ok = check_skeleton(skeleton, "skeleton"); !ok) return ok;
  if (frame.size() != skeleton.channel_count()) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("frame holds {} values, not the skeleton's {} channels", frame.size(),
                            skeleton.channel_count()));
  }
  return {};
}

}  // namespace

Result<void> forward_kinematics(const Skeleton& skeleton, std::span<const double> frame, Pose& out) {
  if (auto ok = check_frame(skeleton, frame); !ok) return ok;
  detail::forward_kinematics(skeleton, frame, out);
  return {};
}

Result<Pose> forward_kinematics(const Skeleton& skeleton, std::span<const double> frame) {
  if (auto ok = check_frame(skeleton, frame); !ok) return std::unexpected(ok.error());
  Pose pose;
  detail::forward_kinematics(skeleton, frame, pose);
  return pose;
}

namespace {

// L doubles in one value (GCC/Clang vector extension: SSE2 pairs on baseline x86-64, AVX
// registers where the compiler may use them); arithmetic is lane by lane. L is kFkLanes or
// kFkWideLanes.
// (A vector size that depends on a template parameter is not supported, hence the two
// specialisations.)
template <std::size_t L>
struct LaneVector;
template <>
struct LaneVector<kFkLanes> {
  using type = double __attribute__((vector_size(kFkLanes * sizeof(double))));
};
template <>
struct LaneVector<kFkWideLanes> {
  using type = double __attribute__((vector_size(kFkWideLanes * sizeof(double))));
};
template <std::size_t L>
using Lanes = typename LaneVector<L>::type;

template <std::size_t L>
KEYPOSE_INLINE Lanes<L> load_lanes(const double* p) noexcept {
  Lanes<L> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <std::size_t L>
KEYPOSE_INLINE void store_lanes(double* p, const Lanes<L>& v) noexcept {
  std::memcpy(p, &v, sizeof v);
}

template <std::size_t L>
KEYPOSE_INLINE Lanes<L> broadcast(double v) noexcept {
  return Lanes<L>{} + v;
}

// Channel c of every lane's frame. ordinary becomes false when a value is huge or not finite
// (checked here, on the scalars as they are loaded, rather than on the vector afterwards).
template <std::size_t L>
KEYPOSE_INLINE Lanes<L> gather(const std::array<const double*, L>& rows, std::size_t c,
                               bool& ordinary) noexcept {
  Lanes<L> v;
  bool all = true;
  for (std::size_t l = 0; l < L; ++l) {
    const double x = rows[l][c];
    all &= std::abs(x) < kLargeAngleDeg;
    v[l] = x;
  }
  ordinary = ordinary && all;
  return v;
}

template <std::size_t L>
KEYPOSE_INLINE Lanes<L> gather(const std::array<const double*, L>& rows, std::size_t c) noexcept {
  bool unused = true;
  return gather<L>(rows, c, unused);
}

// sincos_deg lane by lane for angles that gather() found ordinary; without it every lane takes
// the scalar path (never on real data). Branch-free and without vector comparisons (GCC splits
// 512-bit comparisons into scalar ones): the quadrant's swap and signs are exact arithmetic on
// small integers, and 1 * x + 0 * y is x exactly (but for the sign of a zero).
template <std::size_t L>
KEYPOSE_INLINE void sincos_deg_lanes(Lanes<L> deg, bool ordinary, Lanes<L>& s, Lanes<L>& c) noexcept {
  if (!ordinary) {
    for (std::size_t l = 0; l < L; ++l) {
      const SinCos sc = sincos_deg(deg[l]);
      s[l] = sc.sin;
      c[l] = sc.cos;
    }
    return;
  }
  const Lanes<L> k = round_to_integer(deg * (1.0 / 90.0));
  Lanes<L> ps;
  Lanes<L> pc;
  sincos_small((deg - 90.0 * k) * kDegToRad, ps, pc);
  // Quadrant q = k mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s) for q = 0, 1, 2, 3.
  // q = k - 4 round((k - 1.5) / 4) and half = floor(q / 2) = round((q - 0.5) / 2) (never a tie);
  // odd = q mod 2. The sine is negative for half = 1, the cosine for q = 1, 2 (odd != half).
  const Lanes<L> q = k - 4.0 * round_to_integer((k - 1.5) * 0.25);
  const Lanes<L> half = round_to_integer((q - 0.5) * 0.5);
  const Lanes<L> odd = q - 2.0 * half;
  const Lanes<L> even = 1.0 - odd;
  const Lanes<L> sin_r = odd * pc + even * ps;
  const Lanes<L> cos_r = odd * ps + even * pc;
  const Lanes<L> cos_flip = odd + half - 2.0 * odd * half;  // odd xor half
  s = (1.0 - 2.0 * half) * sin_r;
  c = (1.0 - 2.0 * cos_flip) * cos_r;
}

// post_rotate on L matrices at once: w[r * 3 + col] holds entry (r, col) of every lane.
// The axis is a template argument so that every index is a constant and w can stay in
// registers; with a run-time axis the matrix would live on the stack.
template <int Axis, std::size_t L>
KEYPOSE_INLINE void post_rotate_lanes(Lanes<L>* w, const Lanes<L>& s, const Lanes<L>& c) noexcept {
  constexpr int p = (Axis + 1) % 3;
  constexpr int q = (Axis + 2) % 3;
  for (int r = 0; r < 3; ++r) {
    const Lanes<L> a = w[r * 3 + p];
    const Lanes<L> b = w[r * 3 + q];
    w[r * 3 + p] = c * a + s * b;
    w[r * 3 + q] = c * b - s * a;
  }
}

template <std::size_t L>
KEYPOSE_INLINE void post_rotate_lanes(Lanes<L>* w, int axis, const Lanes<L>& s, const Lanes<L>& c) noexcept {
  switch (axis) {
    case 0: post_rotate_lanes<0, L>(w, s, c); break;
    case 1: post_rotate_lanes<1, L>(w, s, c); break;
    default: post_rotate_lanes<2, L>(w, s, c); break;
  }
}

std::size_t rotation_channel_count(const Skeleton& skeleton) noexcept {
  std::size_t rotation_channels = 0;
  for (const Joint& joint : skeleton.joints) {
    for (const ChannelType type : joint.channels) rotation_channels += is_rotation(type) ? 1 : 0;
  }
  return rotation_channels;
}

// The channels of L frames given as rows (forward_kinematics_lanes, _wide_lanes).
template <std::size_t L>
struct RowChannels {
  std::array<const double*, L> rows{};
  KEYPOSE_INLINE explicit RowChannels(std::span<const double* const> frames) noexcept {
    assert(!frames.empty() && frames.size() <= L);
    for (std::size_t l = 0; l < L; ++l) rows[l] = frames[std::min(l, frames.size() - 1)];
  }
  KEYPOSE_INLINE Lanes<L> channel(std::size_t c, bool& ordinary) const noexcept {
    return gather<L>(rows, c, ordinary);
  }
  KEYPOSE_INLINE Lanes<L> channel(std::size_t c) const noexcept { return gather<L>(rows, c); }
};

// The channels of L frames on a line, start + t * change (forward_kinematics_wide_lanes_linear).
template <std::size_t L>
struct LinearChannels {
  const double* start;
  const double* change;
  Lanes<L> t;
  KEYPOSE_INLINE LinearChannels(std::span<const double> start_row, std::span<const double> change_row,
                                std::span<const double> ts) noexcept
      : start(start_row.data()), change(change_row.data()) {
    assert(!ts.empty() && ts.size() <= L);
    for (std::size_t l = 0; l < L; ++l) t[l] = ts[std::min(l, ts.size() - 1)];
  }
  KEYPOSE_INLINE Lanes<L> channel(std::size_t c, bool& ordinary) const noexcept {
    // |start + t change| <= |start| + |change| for 0 <= t <= 1; a NaN fails the test.
    ordinary = ordinary && std::abs(start[c]) + std::abs(change[c]) < kLargeAngleDeg;
    return channel(c);
  }
  KEYPOSE_INLINE Lanes<L> channel(std::size_t c) const noexcept {
    return broadcast<L>(start[c]) + t * broadcast<L>(change[c]);
  }
};

// The body of the forward_kinematics_*lanes kernels, inlined into each target clone of each:
// L lanes, their channels from Channels (RowChannels or LinearChannels).
template <std::size_t L, typename Channels>
KEYPOSE_INLINE void fk_lanes(const Skeleton& skeleton, const Channels& rows, std::span<double> out,
                             std::span<double> scratch) noexcept {
  const std::size_t nj = skeleton.joints.size();
  assert(out.size() >= nj * 3 * L && scratch.size() >= (nj * 9 + rotation_channel_count(skeleton) * 2) * L);
  double* const world = scratch.data();               // joint j's rotation at j * 9 * L
  double* const sines = scratch.data() + nj * 9 * L;  // rotation channel r: sin at 2 r L, cos after

  // Pass 1: the sine and cosine of every rotation channel. The polynomials of different channels
  // are independent, so the processor overlaps them; inside the joint loop below each would wait
  // on the rotation before it.
  std::size_t r = 0;
  for (const Joint& joint : skeleton.joints) {
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      if (!is_rotation(joint.channels[k])) continue;
      Lanes<L> s;
      Lanes<L> c;
      bool ordinary = true;
      const Lanes<L> deg = rows.channel(joint.first_channel + k, ordinary);
      sincos_deg_lanes<L>(deg, ordinary, s, c);
      store_lanes<L>(sines + r * 2 * L, s);
      store_lanes<L>(sines + r * 2 * L + L, c);
      ++r;
    }
  }

  // Pass 2: down the hierarchy, world = parent_world * T(t) * R.
  r = 0;
  for (std::size_t j = 0; j < nj; ++j) {
    const Joint& joint = skeleton.joints[j];
    // Translation from the parent: OFFSET, each position channel replacing its component.
    Lanes<L> t[3] = {broadcast<L>(joint.offset.x), broadcast<L>(joint.offset.y),
                     broadcast<L>(joint.offset.z)};
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      if (!is_rotation(joint.channels[k]))
        t[channel_axis(joint.channels[k])] = rows.channel(joint.first_channel + k);
    }
    Lanes<L> w[9];
    Lanes<L> pos[3];
    if (joint.parent < 0) {
      for (int i = 0; i < 9; ++i) w[i] = broadcast<L>(i % 4 == 0 ? 1.0 : 0.0);
      for (int a = 0; a < 3; ++a) pos[a] = t[a];
    } else {
      // The joint sits at parent_pos + parent_rot * t.
      const auto p = static_cast<std::size_t>(joint.parent);
      const double* pw = world + p * 9 * L;
      const double* pp = out.data() + p * 3 * L;
      for (int i = 0; i < 9; ++i) w[i] = load_lanes<L>(pw + static_cast<std::size_t>(i) * L);
      for (int a = 0; a < 3; ++a) {
        pos[a] = load_lanes<L>(pp + static_cast<std::size_t>(a) * L) + w[a * 3] * t[0] + w[a * 3 + 1] * t[1] +
                 w[a * 3 + 2] * t[2];
      }
    }
    for (const ChannelType type : joint.channels) {
      if (!is_rotation(type)) continue;
      post_rotate_lanes<L>(w, channel_axis(type), load_lanes<L>(sines + r * 2 * L),
                           load_lanes<L>(sines + r * 2 * L + L));
      ++r;
    }
    double* ow = world + j * 9 * L;
    double* op = out.data() + j * 3 * L;
    for (int i = 0; i < 9; ++i) store_lanes<L>(ow + static_cast<std::size_t>(i) * L, w[i]);
    for (int a = 0; a < 3; ++a) store_lanes<L>(op + static_cast<std::size_t>(a) * L, pos[a]);
  }
}

}  // namespace

// Built three times where the compiler can (KEYPOSE_LANES_CLONES, fk_kernels.h). A lane's
// numbers do not depend on the lane count: each lane runs the same operations on its own frame.
std::size_t detail::fk_lanes_scratch_size(const Skeleton& skeleton, std::size_t lanes) noexcept {
  return (skeleton.joints.size() * 9 + rotation_channel_count(skeleton) * 2) * lanes;
}

KEYPOSE_LANES_CLONES
void detail::forward_kinematics_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                                      std::span<double> out, std::span<double> scratch) noexcept {
  fk_lanes<kFkLanes>(skeleton, RowChannels<kFkLanes>(frames), out, scratch);
}

KEYPOSE_LANES_CLONES
void detail::forward_kinematics_wide_lanes(const Skeleton& skeleton, std::span<const double* const> frames,
                                           std::span<double> out, std::span<double> scratch) noexcept {
  fk_lanes<kFkWideLanes>(skeleton, RowChannels<kFkWideLanes>(frames), out, scratch);
}

KEYPOSE_LANES_CLONES
void detail::forward_kinematics_wide_lanes_linear(const Skeleton& skeleton, std::span<const double> start,
                                                  std::span<const double> change, std::span<const double> t,
                                                  std::span<double> out, std::span<double> scratch) noexcept {
  assert(start.size() == skeleton.channel_count() && change.size() == start.size());
  fk_lanes<kFkWideLanes>(skeleton, LinearChannels<kFkWideLanes>(start, change, t), out, scratch);
}

Result<void> world_positions(const Motion& motion, std::size_t first, std::size_t count, std::span<Vec3> out,
                             std::vector<Mat3>& scratch) {
  if (auto ok = check_motion(motion, "motion"); !ok) return ok;
  if (first > motion.frames || count > motion.frames - first) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("frames [first, first + count) = [{}, {} + {}) lie outside the motion's {} frames", first,
                    first, count, motion.frames));
  }
  const Skeleton& sk = motion.skeleton;
  const std::size_t np = fk_point_count(sk);
  if (out.size() != count * np) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("out holds {} points, not count x points per frame = {} x {}", out.size(), count, np));
  }
  scratch.resize(sk.joints.size());
  for (std::size_t f = 0; f < count; ++f) {
    detail::forward_kinematics(sk, motion.frame(first + f), out.subspan(f * np, np), scratch);
  }
  return {};
}

Result<void> world_positions(const Motion& motion, std::vector<Vec3>& out) {
  if (auto ok = check_motion(motion, "motion"); !ok) return ok;
  out.resize(motion.frames * fk_point_count(motion.skeleton));
  std::vector<Mat3> scratch;
  return world_positions(motion, 0, motion.frames, out, scratch);
}

Result<std::vector<Vec3>> world_positions(const Motion& motion) {
  std::vector<Vec3> out;
  // Frames x points x 24 B, written once in full (4.7 MB for the 5134 frames of cmu/01_06.bvh):
  // huge pages asked for before the first touch (huge_pages.h); the checks come first.
  if (check_motion(motion, "motion")) {
    detail::reserve_on_huge_pages(out, motion.frames * fk_point_count(motion.skeleton));
  }
  if (auto ok = world_positions(motion, out); !ok) return std::unexpected(ok.error());
  return out;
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
