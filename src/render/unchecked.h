#pragma once
// The skeleton-alone functions of up_axis.h and pose_track.h without their argument check, for the functions
// on a motion that have run check_motion first (pose_track, motion_facing, resolve_up of a Motion): there a
// skeleton without joints is a well-formed empty motion and draws as nothing, while the public functions on a
// skeleton alone refuse it. Internal to keypose_render.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/pose_track.h"
#include "keypose/up_axis.h"

namespace keypose::detail {

/// The check of the functions on a skeleton alone: check_skeleton (parents -1 or earlier, so no
/// joint is its own ancestor, and channels within a frame), then kInvalidArgument for a skeleton
/// without joints (no rest pose to measure, no root to centre on). Messages start with `name`.
Result<void> check_skeleton_alone(const Skeleton& skeleton, std::string_view name);

// Preconditions: the skeleton passes check_skeleton (it may be empty).
std::uint8_t facing_turns_unchecked(const Skeleton& skeleton, UpAxis up);
UpChoice detect_up_axis_unchecked(const Skeleton& skeleton);
UpChoice resolve_up_unchecked(const Skeleton& skeleton, UpRequest request);
std::size_t centring_joint_unchecked(const Skeleton& skeleton);
std::vector<Bone> skeleton_bones_unchecked(const Skeleton& skeleton);

}  // namespace keypose::detail
