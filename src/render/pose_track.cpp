// The poses of a motion as points to draw (keypose/pose_track.h): world positions of every frame
// in drawing coordinates, for the strip, the player and the per-frame error; the bones between
// them, coloured by side; the joint a pose is centred on.

#include "keypose/pose_track.h"

#include <cstddef>
#include <vector>

#include "core/skeleton_geometry.h"
#include "keypose/kinematics.h"
#include "keypose/up_axis.h"
#include "kinematics/fk_kernels.h"
#include "sides.h"
#include "unchecked.h"

namespace keypose {

std::vector<Bone> detail::skeleton_bones_unchecked(const Skeleton& skeleton) {
  const auto& joints = skeleton.joints;
  std::vector<BodySide> sides(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    sides[j] = detail::name_side(skeleton, joints[j].name).first;
    // A joint without a side of its own (e.g. a finger whose twin is named differently) takes
    // its parent's, so a whole limb has one colour while the spine, whose parents are all
    // centre, stays centre.
    if (sides[j] == BodySide::kCentre && joints[j].parent >= 0) {
      sides[j] = sides[static_cast<std::size_t>(joints[j].parent)];
    }
  }
  std::vector<Bone> bones;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].parent >= 0) {
      bones.push_back({static_cast<std::size_t>(joints[j].parent), j, sides[j]});
    }
  }
  std::size_t site = joints.size();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    for (std::size_t e = 0; e < joints[j].end_sites.size(); ++e) bones.push_back({j, site++, sides[j]});
  }
  return bones;
}

Result<std::vector<Bone>> skeleton_bones(const Skeleton& skeleton) {
  if (auto ok = detail::check_skeleton_alone(skeleton, "skeleton"); !ok) return std::unexpected(ok.error());
  return detail::skeleton_bones_unchecked(skeleton);
}

std::size_t detail::centring_joint_unchecked(const Skeleton& skeleton) {
  // The pelvis of the unit rule (skeleton_geometry.h): a static joint_Root above it, as in the
  // Bandai files, would otherwise centre every pose on the origin.
  return pelvis_joint(skeleton);
}

Result<std::size_t> centring_joint(const Skeleton& skeleton) {
  if (auto ok = detail::check_skeleton_alone(skeleton, "skeleton"); !ok) return std::unexpected(ok.error());
  return detail::centring_joint_unchecked(skeleton);
}

Result<PoseTrack> pose_track(const Motion& motion, const ProgressFn& progress, UpAxis up) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  PoseTrack track;
  const Skeleton& skeleton = motion.skeleton;
  track.points_per_frame = skeleton.joints.size() + skeleton.end_site_count();
  track.joints = skeleton.joints.size();
  track.frames = motion.frames;
  track.bones = detail::skeleton_bones_unchecked(skeleton);
  track.root = detail::centring_joint_unchecked(skeleton);
  // The chain above the centring joint (joints 0 .. root - 1, consecutive because each has one
  // child) is not body: a static joint_Root at the origin would draw as a line across the strip.
  std::erase_if(track.bones, [&](const Bone& b) { return b.from < track.root; });
  track.up = up;
  track.points.resize(track.frames * track.points_per_frame);
  Pose pose;
  constexpr std::size_t kProgressEvery = 256;
  for (std::size_t f = 0; f < motion.frames; ++f) {
    detail::forward_kinematics(skeleton, motion.frame(f), pose);
    Vec3* out = track.points.data() + f * track.points_per_frame;
    for (const Vec3& p : pose.joints) *out++ = to_drawing(up, p);
    for (const Vec3& p : pose.end_sites) *out++ = to_drawing(up, p);
    if (progress && (f + 1) % kProgressEvery == 0) progress(f + 1, motion.frames);
  }
  if (progress) progress(motion.frames, motion.frames);
  return track;
}

}  // namespace keypose
