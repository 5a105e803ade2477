// World positions of every frame, for the strip, the player and the per-frame error.

#include "keypose/kinematics.h"
#include "keypose/render.h"

namespace keypose {

PoseTrack pose_track(const Motion& motion, const ProgressFn& progress) {
  PoseTrack track;
  const Skeleton& skeleton = motion.skeleton;
  track.points_per_frame = skeleton.joints.size() + skeleton.end_site_count();
  track.frames = motion.frames;
  track.bones = skeleton_bones(skeleton);
  track.root = 0;  // joints are stored parent first: joint 0 is the (first) root
  track.points.resize(track.frames * track.points_per_frame);
  Pose pose;
  constexpr std::size_t kProgressEvery = 256;
  for (std::size_t f = 0; f < motion.frames; ++f) {
    forward_kinematics(skeleton, motion.frame(f), pose);
    Vec3* out = track.points.data() + f * track.points_per_frame;
    for (const Vec3& p : pose.joints) *out++ = p;
    for (const Vec3& p : pose.end_sites) *out++ = p;
    if (progress && (f + 1) % kProgressEvery == 0) progress(f + 1, motion.frames);
  }
  if (progress) progress(motion.frames, motion.frames);
  return track;
}

}  // namespace keypose
