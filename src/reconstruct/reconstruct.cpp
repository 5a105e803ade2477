// Rebuilding a motion from its key frames (Li et al., Sec. 3: linear interpolation between keys).

#include "keypose/reconstruct.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace keypose {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

using Mat3 = std::array<std::array<double, 3>, 3>;

struct Q {
  double w = 1, x = 0, y = 0, z = 0;
};

Q mul(const Q& a, const Q& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Q axis_q(int axis, double deg) {
  const double h = 0.5 * deg * kDegToRad;
  Q q{std::cos(h), 0, 0, 0};
  const double s = std::sin(h);
  if (axis == 0) q.x = s;
  if (axis == 1) q.y = s;
  if (axis == 2) q.z = s;
  return q;
}

Mat3 to_matrix(const Q& q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
           {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
           {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
}

Q slerp(Q a, Q b, double t) {
  double d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (d < 0) {  // the shorter of the two arcs
    b = {-b.w, -b.x, -b.y, -b.z};
    d = -d;
  }
  double wa = 1 - t;
  double wb = t;
  if (d < 0.9995) {
    const double th = std::acos(d);
    const double s = std::sin(th);
    wa = std::sin((1 - t) * th) / s;
    wb = std::sin(t * th) / s;
  }
  Q r{wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z};
  const double n = std::sqrt(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
  return {r.w / n, r.x / n, r.y / n, r.z / n};
}

// Angle equal to deg modulo 360 that lies nearest to ref.
double nearest_turn(double deg, double ref) { return deg - 360.0 * std::round((deg - ref) / 360.0); }

// Wraps a difference of angles into [-180, 180].
double wrap180(double d) { return d - 360.0 * std::round(d / 360.0); }

// The joint's three rotation channels (columns in the frame and axes) when they are three distinct
// axes, so that an Euler decomposition exists; otherwise false.
bool euler_channels(const Joint& joint, std::array<std::size_t, 3>& cols, std::array<int, 3>& axes) {
  std::size_t n = 0;
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    if (!is_rotation(joint.channels[c])) continue;
    if (n == 3) return false;
    cols[n] = joint.first_channel + c;
    axes[n] = channel_axis(joint.channels[c]);
    ++n;
  }
  return n == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
}

// Euler angles (degrees) of R = R_i(a1) R_j(a2) R_k(a3), channel order i, j, k (distinct axes).
std::array<double, 3> to_euler(const Mat3& r, const std::array<int, 3>& ax) {
  const auto i = static_cast<std::size_t>(ax[0]);
  const auto j = static_cast<std::size_t>(ax[1]);
  const auto k = static_cast<std::size_t>(ax[2]);
  // +1 for an even permutation of (x, y, z), -1 for an odd one.
  const double e = ((ax[1] - ax[0] + 3) % 3 == 1) ? 1.0 : -1.0;
  const double s2 = std::clamp(e * r[i][k], -1.0, 1.0);
  const double a2 = std::asin(s2);
  double a1 = 0;
  double a3 = 0;
  if (std::abs(s2) < 1.0 - 1e-12) {
    a1 = std::atan2(-e * r[j][k], r[k][k]);
    a3 = std::atan2(-e * r[i][j], r[i][i]);
  } else {
    // Gimbal lock: only a1 +- a3 is defined; put it all in a1.
    a1 = std::atan2(e * r[k][j], r[j][j]);
  }
  return {a1 * kRadToDeg, a2 * kRadToDeg, a3 * kRadToDeg};
}

}  // namespace

Motion slice_frames(const Motion& motion, std::size_t first, std::size_t count) {
  assert(first + count <= motion.frames);
  Motion out;
  out.skeleton = motion.skeleton;
  out.frame_time = motion.frame_time;
  out.format = motion.format;
  out.frames = count;
  const std::size_t w = motion.channels();
  out.values.assign(motion.values.begin() + static_cast<std::ptrdiff_t>(first * w),
                    motion.values.begin() + static_cast<std::ptrdiff_t>((first + count) * w));
  return out;
}

Motion reconstruct(const Motion& motion, std::span<const std::size_t> keys, const ReconstructOptions& options) {
  assert(!keys.empty() && keys.front() == 0 && keys.back() + 1 == motion.frames);
  Motion out = motion;
  const std::size_t w = motion.channels();
  std::vector<bool> is_rot(w, false);
  for (const Joint& j : motion.skeleton.joints) {
    for (std::size_t c = 0; c < j.channels.size(); ++c) is_rot[j.first_channel + c] = is_rotation(j.channels[c]);
  }
  // Joints that slerp handles (three distinct rotation axes); the rest is interpolated linearly.
  struct SlerpJoint {
    std::array<std::size_t, 3> cols;
    std::array<int, 3> axes;
  };
  std::vector<SlerpJoint> slerp_joints;
  std::vector<bool> slerped(w, false);
  if (options.interpolation == Interpolation::kSlerp) {
    for (const Joint& j : motion.skeleton.joints) {
      SlerpJoint sj{};
      if (euler_channels(j, sj.cols, sj.axes)) {
        slerp_joints.push_back(sj);
        for (std::size_t c : sj.cols) slerped[c] = true;
      }
    }
  }

  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    const std::size_t a = keys[k];
    const std::size_t b = keys[k + 1];
    const auto fa = motion.frame(a);
    const auto fb = motion.frame(b);
    std::vector<std::pair<Q, Q>> ends;
    for (const SlerpJoint& sj : slerp_joints) {
      Q qa;
      Q qb;
      for (int n = 0; n < 3; ++n) {
        qa = mul(qa, axis_q(sj.axes[static_cast<std::size_t>(n)], fa[sj.cols[static_cast<std::size_t>(n)]]));
        qb = mul(qb, axis_q(sj.axes[static_cast<std::size_t>(n)], fb[sj.cols[static_cast<std::size_t>(n)]]));
      }
      ends.emplace_back(qa, qb);
    }
    for (std::size_t f = a + 1; f < b; ++f) {
      const double t = static_cast<double>(f - a) / static_cast<double>(b - a);
      auto dst = out.frame(f);
      for (std::size_t c = 0; c < w; ++c) {
        if (slerped[c]) continue;
        double d = fb[c] - fa[c];
        if (options.unwrap_angles && is_rot[c]) d = wrap180(d);
        dst[c] = fa[c] + t * d;
      }
      for (std::size_t s = 0; s < slerp_joints.size(); ++s) {
        const SlerpJoint& sj = slerp_joints[s];
        const auto e = to_euler(to_matrix(slerp(ends[s].first, ends[s].second, t)), sj.axes);
        for (std::size_t n = 0; n < 3; ++n) {
          // The same rotation, written with the angles nearest the linear in-between, so that the
          // curves stay continuous with the keys' own values.
          const double lin = fa[sj.cols[n]] + t * (fb[sj.cols[n]] - fa[sj.cols[n]]);
          dst[sj.cols[n]] = nearest_turn(e[n], lin);
        }
      }
    }
  }
  return out;
}

}  // namespace keypose
