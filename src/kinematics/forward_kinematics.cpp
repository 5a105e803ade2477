// Scalar forward kinematics: one frame at a time, checked (forward_kinematics, world_positions)
// and unchecked into caller storage (fk_kernels.h). Compiled without floating-point contraction:
// the reference numbers the SIMD lanes (fk_lanes.cpp) are measured against.

#include <fmt/format.h>

#include <array>
#include <cassert>
#include <vector>

#include "core/huge_pages.h"
#include "fk_kernels.h"
#include "joint_transform.h"
#include "keypose/kinematics.h"

namespace keypose {

namespace {

Vec3 add(const Vec3& a, const Vec3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }

}  // namespace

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

}  // namespace keypose
