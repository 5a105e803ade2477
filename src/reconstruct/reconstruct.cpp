// Rebuilding a motion from its key frames (Li et al., Sec. 3: linear interpolation between keys).

#include "keypose/reconstruct.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

// Quaternions, slerp and the Euler decomposition are kinematics.h's, so a rotation means the same
// here as in forward kinematics (docs/conventions.md).
#include "keypose/kinematics.h"

namespace keypose {

namespace {

// kinematics.h's slerp, except for rotations less than about 3.6 degrees apart (|dot| >= 0.9995),
// which reconstruct has always blended linearly and renormalised (nlerp): slerp proper only from
// 1 - 1e-12 up would move paper_E of 02_01.bvh by 3e-8 relative, so the threshold stays, and
// with it every reconstruction and error measured so far.
Quat interpolate_rotation(const Quat& a, const Quat& b, double t) {
  const double d = dot(a, b);
  if (std::abs(d) < 0.9995) return slerp(a, b, t);
  const Quat e = d < 0.0 ? Quat{-b.w, -b.x, -b.y, -b.z} : b;  // the shorter of the two arcs
  return normalize({(1 - t) * a.w + t * e.w, (1 - t) * a.x + t * e.x, (1 - t) * a.y + t * e.y,
                    (1 - t) * a.z + t * e.z});
}

// Angle equal to deg modulo 360 that lies nearest to ref.
double nearest_turn(double deg, double ref) { return deg - 360.0 * std::round((deg - ref) / 360.0); }

// Wraps a difference of angles into [-180, 180].
double wrap180(double d) { return d - 360.0 * std::round(d / 360.0); }

// The columns of the joint's three rotation channels (in the frame, channel order) and their Euler
// order when they are three distinct axes, so that an Euler decomposition exists; otherwise false.
bool euler_channels(const Joint& joint, std::array<std::size_t, 3>& cols, EulerOrder& order) {
  const std::optional<EulerOrder> o = euler_order_of(joint);
  if (!o) return false;
  std::size_t n = 0;
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    if (is_rotation(joint.channels[c])) cols[n++] = joint.first_channel + c;
  }
  order = *o;
  return true;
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

SegmentInterpolator::SegmentInterpolator(const Motion& motion, const ReconstructOptions& options)
    : motion_(motion), options_(options), is_rotation_(motion.channels(), 0), slerped_(motion.channels(), 0) {
  for (const Joint& j : motion.skeleton.joints) {
    for (std::size_t c = 0; c < j.channels.size(); ++c) is_rotation_[j.first_channel + c] = is_rotation(j.channels[c]) ? 1 : 0;
  }
  // Joints that slerp handles (three distinct rotation axes); the rest is interpolated linearly.
  if (options.interpolation == Interpolation::kSlerp) {
    for (const Joint& j : motion.skeleton.joints) {
      SlerpJoint sj{&j, {}, EulerOrder::kXYZ};
      if (euler_channels(j, sj.cols, sj.order)) {
        slerp_joints_.push_back(sj);
        for (std::size_t c : sj.cols) slerped_[c] = 1;
      }
    }
  }
  ends_.resize(slerp_joints_.size());
  plain_linear_ = slerp_joints_.empty() && !options.unwrap_angles;
}

void SegmentInterpolator::set_segment(std::size_t a, std::size_t b) {
  assert(a < b && b < motion_.frames);
  a_ = a;
  b_ = b;
  const auto fa = motion_.frame(a);
  const auto fb = motion_.frame(b);
  for (std::size_t s = 0; s < slerp_joints_.size(); ++s) {
    ends_[s] = {joint_rotation(*slerp_joints_[s].joint, fa), joint_rotation(*slerp_joints_[s].joint, fb)};
  }
}

void SegmentInterpolator::frame(std::size_t offset, std::span<double> dst) const {
  assert(offset > 0 && a_ + offset < b_ && dst.size() == motion_.channels());
  const auto fa = motion_.frame(a_);
  const auto fb = motion_.frame(b_);
  const double t = static_cast<double>(offset) / static_cast<double>(b_ - a_);
  const std::size_t w = dst.size();
  if (plain_linear_) {  // the paper's reconstruction: the same formula, without the tests
    for (std::size_t c = 0; c < w; ++c) dst[c] = fa[c] + t * (fb[c] - fa[c]);
    return;
  }
  for (std::size_t c = 0; c < w; ++c) {
    if (slerped_[c]) continue;
    double d = fb[c] - fa[c];
    if (options_.unwrap_angles && is_rotation_[c]) d = wrap180(d);
    dst[c] = fa[c] + t * d;
  }
  for (std::size_t s = 0; s < slerp_joints_.size(); ++s) {
    const SlerpJoint& sj = slerp_joints_[s];
    const auto e = quat_to_euler(sj.order, interpolate_rotation(ends_[s].first, ends_[s].second, t));
    for (std::size_t n = 0; n < 3; ++n) {
      // The same rotation, written with the angles nearest the linear in-between, so that the
      // curves stay continuous with the keys' own values.
      const double lin = fa[sj.cols[n]] + t * (fb[sj.cols[n]] - fa[sj.cols[n]]);
      dst[sj.cols[n]] = nearest_turn(e[n], lin);
    }
  }
}

Motion reconstruct(const Motion& motion, std::span<const std::size_t> keys, const ReconstructOptions& options) {
  assert(!keys.empty() && keys.front() == 0 && keys.back() + 1 == motion.frames);
  Motion out = motion;  // key frames are the original's; the others are overwritten below
  SegmentInterpolator segment(motion, options);
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    segment.set_segment(keys[k], keys[k + 1]);
    for (std::size_t f = keys[k] + 1; f < keys[k + 1]; ++f) segment.frame(f - keys[k], out.frame(f));
  }
  return out;
}

}  // namespace keypose
