#pragma once
// The poses of a motion as points to draw: forward kinematics of every frame in drawing
// coordinates (keypose/up_axis.h), the bones between the points with the side of the body each
// is on, and the joint a pose is centred on. Positions are in skeleton units. Part of
// keypose_render (keypose/render.h includes it).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/up_axis.h"

namespace keypose {

/// Which side of the body a bone is on, for colouring (left and right limbs told apart).
enum class BodySide : std::int8_t { kLeft = -1, kCentre = 0, kRight = 1 };

/// One bone of a stick figure: two point indices into a frame of a PoseTrack.
struct Bone {
  std::size_t from = 0;  ///< the parent joint's point
  std::size_t to = 0;    ///< the child joint's or End Site's point
  BodySide side = BodySide::kCentre;
};

/// The joint a drawing centres a pose on: the first joint with two or more children (joints or
/// End Sites) down the chain of single-child joints from the root (a pelvis below a static
/// "root" joint, as in the Bandai files); the root (joint 0) when that chain never branches.
/// kInvalidArgument when the skeleton fails check_skeleton or has no joints.
Result<std::size_t> centring_joint(const Skeleton& skeleton);

/// Positions of the frames of a motion in the flat forward-kinematics layout, in drawing
/// coordinates (keypose/up_axis.h): per frame, one point per joint (skeleton order), then
/// one per End Site (joint order, file order within a joint). Skeleton units.
struct PoseTrack {
  std::size_t points_per_frame = 0;
  std::size_t joints = 0;  ///< points [0, joints) of a frame are joint origins, the rest End Sites
  std::size_t frames = 0;
  std::vector<Vec3> points;  ///< frames * points_per_frame
  std::vector<Bone> bones;   ///< parent -> child and joint -> End Site segments
  std::size_t root = 0;      ///< point whose horizontal position centres a pose (centring_joint);
                             ///< points before it (the chain above it) are not drawn
  UpAxis up;                 ///< the world axis drawn as +Y (recorded in the outputs)

  /// The points of frame f. Precondition: f < frames.
  [[nodiscard]] std::span<const Vec3> frame(std::size_t f) const noexcept {
    return {points.data() + f * points_per_frame, points_per_frame};
  }
};

/// The bones of a skeleton in the PoseTrack layout. A bone's side comes from its child joint's
/// name: a Left/left/L/l prefix whose Right/right/R/r counterpart also names a joint (and the
/// mirror), so "lfemur" is left when "rfemur" exists but "lowerback" is centre; else a _L/_l/.L
/// suffix with its _R/_r/.R twin ("Hand_L", the Bandai Namco files); else the parent's side.
/// kInvalidArgument when the skeleton fails check_skeleton or has no joints.
Result<std::vector<Bone>> skeleton_bones(const Skeleton& skeleton);

/// Called as work proceeds: (frames done, frames in total).
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Forward kinematics of every frame of motion (keypose::forward_kinematics), rotated into
/// drawing coordinates with to_drawing(up). progress, when set, is called every few hundred
/// frames and at the end. kInvalidArgument when the motion fails check_motion.
Result<PoseTrack> pose_track(const Motion& motion, const ProgressFn& progress = {}, UpAxis up = {});

}  // namespace keypose
