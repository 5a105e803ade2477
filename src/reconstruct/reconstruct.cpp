// Rebuilding a motion from its key frames (Li et al., Sec. 3: linear interpolation between keys).

#include "keypose/reconstruct.h"

#include "core/stage_storage.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

// Quaternions, slerp and the Euler decomposition are kinematics.h's, so a rotation means the same
// here as in forward kinematics (docs/conventions.md).
#include "keypose/kinematics.h"
#include "segment_interpolator.h"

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
  return normalize(
      {(1 - t) * a.w + t * e.w, (1 - t) * a.x + t * e.x, (1 - t) * a.y + t * e.y, (1 - t) * a.z + t * e.z});
}

// Normalised linear blend of the components (nlerp), b taken in a's hemisphere: exactly what
// Blender evaluates from two LINEAR quaternion keys stored in one hemisphere, then normalises.
Quat nlerp_rotation(const Quat& a, const Quat& b, double t) {
  const Quat e = dot(a, b) < 0.0 ? Quat{-b.w, -b.x, -b.y, -b.z} : b;
  return normalize(
      {(1 - t) * a.w + t * e.w, (1 - t) * a.x + t * e.x, (1 - t) * a.y + t * e.y, (1 - t) * a.z + t * e.z});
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

// The cubic Hermite basis at s in [0, 1]: weights of p0, m0, p1, m1.
struct Hermite {
  double h00, h10, h01, h11;
};
Hermite hermite_basis(double s) {
  const double s2 = s * s;
  const double s3 = s2 * s;
  return {2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2};
}

Quat aligned(const Quat& q, const Quat& ref) { return dot(q, ref) < 0.0 ? Quat{-q.w, -q.x, -q.y, -q.z} : q; }

Quat scaled_difference(const Quat& a, const Quat& b, double k) {
  return {(a.w - b.w) * k, (a.x - b.x) * k, (a.y - b.y) * k, (a.z - b.z) * k};
}

}  // namespace

const char* interpolation_name(Interpolation interpolation) noexcept {
  switch (interpolation) {
    case Interpolation::kLinear: return "linear";
    case Interpolation::kSlerp: return "slerp";
    case Interpolation::kCubic: return "cubic";
    case Interpolation::kNlerp: return "nlerp";
  }
  return "linear";
}

std::optional<Interpolation> parse_interpolation(std::string_view name) noexcept {
  for (Interpolation i : kInterpolations) {
    if (name == interpolation_name(i)) return i;
  }
  return std::nullopt;
}

Quat detail::rotation_tangent(const Motion& motion, const Joint& joint, std::size_t f) noexcept {
  if (motion.frames < 2) return {0, 0, 0, 0};
  const Quat q = joint_rotation(joint, motion.frame(f));
  if (f == 0) return scaled_difference(aligned(joint_rotation(joint, motion.frame(1)), q), q, 1.0);
  if (f + 1 == motion.frames)
    return scaled_difference(q, aligned(joint_rotation(joint, motion.frame(f - 1)), q), 1.0);
  return scaled_difference(aligned(joint_rotation(joint, motion.frame(f + 1)), q),
                           aligned(joint_rotation(joint, motion.frame(f - 1)), q), 0.5);
}

double detail::channel_tangent(const Motion& motion, std::size_t column, std::size_t f) noexcept {
  if (motion.frames < 2) return 0.0;
  const auto at = [&](std::size_t i) { return motion.frame(i)[column]; };
  if (f == 0) return at(1) - at(0);
  if (f + 1 == motion.frames) return at(f) - at(f - 1);
  return 0.5 * (at(f + 1) - at(f - 1));
}

Quat hermite_rotation(const Quat& q0, const Quat& m0, const Quat& q1, const Quat& m1, double s,
                      double frames) noexcept {
  const double sign = dot(q0, q1) < 0.0 ? -1.0 : 1.0;
  const Hermite h = hermite_basis(s);
  const double k0 = h.h10 * frames;
  const double k1 = h.h11 * frames * sign;
  const double w1 = h.h01 * sign;
  return normalize(
      {h.h00 * q0.w + k0 * m0.w + w1 * q1.w + k1 * m1.w, h.h00 * q0.x + k0 * m0.x + w1 * q1.x + k1 * m1.x,
       h.h00 * q0.y + k0 * m0.y + w1 * q1.y + k1 * m1.y, h.h00 * q0.z + k0 * m0.z + w1 * q1.z + k1 * m1.z});
}

Result<void> check_keys(std::span<const std::size_t> keys, std::size_t frames, std::string_view name) {
  if (keys.empty()) return fail(ErrorCode::kInvalidArgument, "", 0, 0, fmt::format("{} is empty", name));
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (keys[k] >= frames) {
      return fail(
          ErrorCode::kInvalidArgument, "", 0, 0,
          fmt::format("{}[{}] = {} is out of range: the motion has {} frames", name, k, keys[k], frames));
    }
    if (k > 0 && keys[k] == keys[k - 1]) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("{}[{}] = {} is a duplicate: keys must be unique", name, k, keys[k]));
    }
    if (k > 0 && keys[k] < keys[k - 1]) {
      return fail(
          ErrorCode::kInvalidArgument, "", 0, 0,
          fmt::format("{} are not sorted: {}[{}] = {} follows {}", name, name, k, keys[k], keys[k - 1]));
    }
  }
  if (keys.front() != 0) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{} must start at frame 0, not {}", name, keys.front()));
  }
  if (keys.back() + 1 != frames) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{} must end at the last frame {}, not {}", name, frames - 1, keys.back()));
  }
  return {};
}

namespace {

Result<void> check_frame_of(const Motion& motion, std::size_t frame) {
  if (auto ok = check_motion(motion, "motion"); !ok) return ok;
  if (frame >= motion.frames) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("frame {} is out of range: the motion has {} frames", frame, motion.frames));
  }
  return {};
}

}  // namespace

Result<Quat> rotation_tangent(const Motion& motion, const Joint& joint, std::size_t frame) {
  if (auto ok = check_frame_of(motion, frame); !ok) return std::unexpected(ok.error());
  const std::size_t width = motion.skeleton.channel_count();
  if (joint.first_channel > width || joint.channels.size() > width - joint.first_channel) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("joint \"{}\" has channels {}..{}, outside the motion's {} channels", joint.name,
                            joint.first_channel, joint.first_channel + joint.channels.size(), width));
  }
  return detail::rotation_tangent(motion, joint, frame);
}

Result<double> channel_tangent(const Motion& motion, std::size_t column, std::size_t frame) {
  if (auto ok = check_frame_of(motion, frame); !ok) return std::unexpected(ok.error());
  if (column >= motion.skeleton.channel_count()) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("column {} is out of range: the motion has {} channels", column,
                            motion.skeleton.channel_count()));
  }
  return detail::channel_tangent(motion, column, frame);
}

Result<Motion> slice_frames(const Motion& motion, std::size_t first, std::size_t count) {
  return detail::slice_frames_with(motion, first, count, nullptr);
}

Result<Motion> detail::slice_frames_with(const Motion& motion, std::size_t first, std::size_t count,
                                         Workspace* workspace) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (first > motion.frames || count > motion.frames - first) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("frames [first, first + count) = [{}, {} + {}) lie outside the motion's {} frames", first,
                    first, count, motion.frames));
  }
  Motion out;
  out.skeleton = motion.skeleton;
  out.frame_time = motion.frame_time;
  out.format = motion.format;
  out.frames = count;
  const std::size_t w = motion.skeleton.channel_count();
  if (workspace != nullptr) out.values = workspace->take_values(count * w);
  out.values.assign(motion.values.begin() + static_cast<std::ptrdiff_t>(first * w),
                    motion.values.begin() + static_cast<std::ptrdiff_t>((first + count) * w));
  return out;
}

detail::SegmentInterpolator::SegmentInterpolator(const Motion& motion, const ReconstructOptions& options)
    : motion_(motion), options_(options), is_rotation_(motion.channels(), 0), slerped_(motion.channels(), 0) {
  for (const Joint& j : motion.skeleton.joints) {
    for (std::size_t c = 0; c < j.channels.size(); ++c)
      is_rotation_[j.first_channel + c] = is_rotation(j.channels[c]) ? 1 : 0;
  }
  // Joints that slerp handles (three distinct rotation axes); the rest is interpolated linearly.
  // Cubic and nlerp handle single-axis joints as quaternions too (glTF and Blender play every
  // rotation as one); cubic the remaining channels (positions, two-axis joints) by Hermite on the
  // channel values, nlerp linearly.
  if (options.interpolation != Interpolation::kLinear) {
    for (const Joint& j : motion.skeleton.joints) {
      SlerpJoint sj{&j, {}, EulerOrder::kXYZ};
      if (euler_channels(j, sj.cols, sj.order)) {
        slerp_joints_.push_back(sj);
        for (std::size_t c : sj.cols) slerped_[c] = 1;
        continue;
      }
      if (options.interpolation != Interpolation::kCubic && options.interpolation != Interpolation::kNlerp)
        continue;
      std::size_t rotations = 0;
      for (std::size_t c = 0; c < j.channels.size(); ++c) {
        if (!is_rotation(j.channels[c])) continue;
        ++rotations;
        sj.cols[0] = j.first_channel + c;
        sj.single_axis = channel_axis(j.channels[c]);
      }
      if (rotations != 1) continue;
      sj.axes = 1;
      slerp_joints_.push_back(sj);
      slerped_[sj.cols[0]] = 1;
    }
  }
  ends_.resize(slerp_joints_.size());
  if (options.interpolation == Interpolation::kCubic) {
    end_tangents_.resize(slerp_joints_.size());
    tangent_a_.assign(motion.channels(), 0.0);
    tangent_b_.assign(motion.channels(), 0.0);
  }
  plain_linear_ = slerp_joints_.empty() && !options.unwrap_angles;
}

void detail::SegmentInterpolator::set_segment(std::size_t a, std::size_t b) {
  assert(a < b && b < motion_.frames);
  a_ = a;
  b_ = b;
  const auto fa = motion_.frame(a);
  const auto fb = motion_.frame(b);
  for (std::size_t s = 0; s < slerp_joints_.size(); ++s) {
    ends_[s] = {joint_rotation(*slerp_joints_[s].joint, fa), joint_rotation(*slerp_joints_[s].joint, fb)};
  }
  if (options_.interpolation != Interpolation::kCubic) return;
  for (std::size_t s = 0; s < slerp_joints_.size(); ++s) {
    end_tangents_[s] = {detail::rotation_tangent(motion_, *slerp_joints_[s].joint, a),
                        detail::rotation_tangent(motion_, *slerp_joints_[s].joint, b)};
  }
  for (std::size_t c = 0; c < tangent_a_.size(); ++c) {
    if (slerped_[c]) continue;
    tangent_a_[c] = detail::channel_tangent(motion_, c, a);
    tangent_b_[c] = detail::channel_tangent(motion_, c, b);
  }
}

void detail::SegmentInterpolator::frame(std::size_t offset, std::span<double> dst) const {
  assert(offset > 0 && a_ + offset < b_ && dst.size() == motion_.channels());
  const auto fa = motion_.frame(a_);
  const auto fb = motion_.frame(b_);
  const double t = static_cast<double>(offset) / static_cast<double>(b_ - a_);
  const std::size_t w = dst.size();
  if (plain_linear_) {  // the paper's reconstruction: the same formula, without the tests
    for (std::size_t c = 0; c < w; ++c) dst[c] = fa[c] + t * (fb[c] - fa[c]);
    return;
  }
  if (options_.interpolation == Interpolation::kCubic) {
    cubic_frame(t, dst);
    return;
  }
  for (std::size_t c = 0; c < w; ++c) {
    if (!slerped_[c]) dst[c] = fa[c] + t * linear_change(c, fa, fb);
  }
  const bool nlerp = options_.interpolation == Interpolation::kNlerp;
  for (std::size_t s = 0; s < slerp_joints_.size(); ++s) {
    const SlerpJoint& sj = slerp_joints_[s];
    const Quat q = nlerp ? nlerp_rotation(ends_[s].first, ends_[s].second, t)
                         : interpolate_rotation(ends_[s].first, ends_[s].second, t);
    write_rotation(sj, q, t, dst);
  }
}

void detail::SegmentInterpolator::write_rotation(const SlerpJoint& sj, const Quat& q, double t,
                                                 std::span<double> dst) const {
  const auto fa = motion_.frame(a_);
  const auto fb = motion_.frame(b_);
  std::array<double, 3> e{};
  if (sj.axes == 3) {
    e = quat_to_euler(sj.order, q);
  } else {
    const double axis_part = sj.single_axis == 0 ? q.x : sj.single_axis == 1 ? q.y : q.z;
    e[0] = 2.0 * std::atan2(axis_part, q.w) * (180.0 / std::numbers::pi);
  }
  for (std::size_t n = 0; n < static_cast<std::size_t>(sj.axes); ++n) {
    // The same rotation, written with the angles nearest the linear in-between, so that the
    // curves stay continuous with the keys' own values.
    const double lin = fa[sj.cols[n]] + t * (fb[sj.cols[n]] - fa[sj.cols[n]]);
    dst[sj.cols[n]] = nearest_turn(e[n], lin);
  }
}

double detail::SegmentInterpolator::linear_change(std::size_t c, std::span<const double> fa,
                                                  std::span<const double> fb) const noexcept {
  const double d = fb[c] - fa[c];
  return options_.unwrap_angles && is_rotation_[c] ? wrap180(d) : d;
}

bool detail::SegmentInterpolator::linear_slopes(std::span<double> out) const {
  if (!linear_changes(out)) return false;
  const auto span = static_cast<double>(b_ - a_);
  for (double& v : out) v /= span;
  return true;
}

bool detail::SegmentInterpolator::linear_changes(std::span<double> out) const {
  assert(out.size() == motion_.channels());
  if (options_.interpolation != Interpolation::kLinear) return false;
  const auto fa = motion_.frame(a_);
  const auto fb = motion_.frame(b_);
  for (std::size_t c = 0; c < out.size(); ++c) out[c] = linear_change(c, fa, fb);
  return true;
}

void detail::SegmentInterpolator::cubic_frame(double t, std::span<double> dst) const {
  const auto fa = motion_.frame(a_);
  const auto fb = motion_.frame(b_);
  const auto span = static_cast<double>(b_ - a_);
  const Hermite h = hermite_basis(t);
  for (std::size_t c = 0; c < dst.size(); ++c) {
    if (slerped_[c]) continue;
    dst[c] = h.h00 * fa[c] + h.h10 * span * tangent_a_[c] + h.h01 * fb[c] + h.h11 * span * tangent_b_[c];
  }
  for (std::size_t s = 0; s < slerp_joints_.size(); ++s) {
    const SlerpJoint& sj = slerp_joints_[s];
    const Quat q = hermite_rotation(ends_[s].first, end_tangents_[s].first, ends_[s].second,
                                    end_tangents_[s].second, t, span);
    write_rotation(sj, q, t, dst);
  }
}

Result<Motion> reconstruct(const Motion& motion, std::span<const std::size_t> keys,
                           const ReconstructOptions& options) {
  return detail::reconstruct_with(motion, keys, options, nullptr);
}

Result<Motion> detail::reconstruct_with(const Motion& motion, std::span<const std::size_t> keys,
                                        const ReconstructOptions& options, Workspace* workspace) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (motion.frames == 0) return fail(ErrorCode::kInvalidArgument, "", 0, 0, "motion has no frames");
  if (auto ok = check_keys(keys, motion.frames); !ok) return std::unexpected(ok.error());
  // A copy of the original (key frames are the original's; the others are overwritten below),
  // its matrix in the storage given.
  Motion out;
  out.skeleton = motion.skeleton;
  out.frame_time = motion.frame_time;
  out.frames = motion.frames;
  out.format = motion.format;
  out.warnings = motion.warnings;
  if (workspace != nullptr) out.values = workspace->take_values(motion.values.size());
  out.values.assign(motion.values.begin(), motion.values.end());
  detail::SegmentInterpolator segment(motion, options);
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    segment.set_segment(keys[k], keys[k + 1]);
    for (std::size_t f = keys[k] + 1; f < keys[k + 1]; ++f) segment.frame(f - keys[k], out.frame(f));
  }
  return out;
}

}  // namespace keypose
