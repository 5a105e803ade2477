#pragma once
// Skeleton geometry, one home for the core library and the drawings (keypose_render): joint
// names matched without case, the pelvis, the rest pose, an axis of a point and its name. The
// unit rule (units.cpp, through body_layout.h), the contacts (src/metrics/contacts.cpp) and the
// up axis, facing and centring of the drawings (src/render/track.cpp) read a skeleton through
// these, so a rule written here holds for all of them. Internal, not installed.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "core/text.h"
#include "keypose/motion.h"

namespace keypose::detail {

/// Two names equal, ASCII case ignored: text::iequals (core/text.h), the one rule for keywords
/// and names; under this name for the contacts (src/metrics/contacts.cpp).
inline bool ascii_iequal(std::string_view a, std::string_view b) noexcept { return text::iequals(a, b); }

/// True when name contains "head", ASCII case ignored.
inline bool contains_head(std::string_view name) noexcept {
  for (std::size_t i = 0; i + 4 <= name.size(); ++i) {
    if (text::iequals(name.substr(i, 4), "head")) return true;
  }
  return false;
}

/// The first joint with two or more children (joints or End Sites) down the chain of single-child
/// joints from the root: the pelvis below a static root joint (the Bandai files' joint_Root stays
/// at the origin while its only child Hips carries the walk), where spine and legs part; the root
/// (joint 0) when that chain never branches (a plain chain) or carries an End Site. The unit
/// rule's pelvis and the joint the drawings centre on (centring_joint, keypose/pose_track.h).
/// Precondition: the skeleton passes check_skeleton (parents come first).
inline std::size_t pelvis_joint(const Skeleton& s) {
  std::vector<std::size_t> children(s.joints.size(), 0);
  for (const Joint& j : s.joints) {
    if (j.parent >= 0) ++children[static_cast<std::size_t>(j.parent)];
  }
  std::size_t j = 0;
  while (j < s.joints.size()) {
    if (children[j] + s.joints[j].end_sites.size() >= 2) return j;
    if (children[j] != 1 || !s.joints[j].end_sites.empty()) return 0;
    std::size_t next = j + 1;
    while (next < s.joints.size() && s.joints[next].parent != static_cast<int>(j)) ++next;
    j = next;
  }
  return 0;
}

/// The rest pose: no rotation, every joint at its parent plus its OFFSET, each End Site at its
/// joint plus its offset; the joints first (skeleton order), then the End Sites (joint order, file
/// order within a joint), the layout of forward kinematics (fk_point_count). Position channels are
/// ignored rather than read as zero: files with six channels on every joint (the Bandai Namco ones)
/// would otherwise put every joint at the origin. Precondition: the skeleton passes check_skeleton.
inline std::vector<Vec3> rest_points(const Skeleton& s) {
  std::vector<Vec3> joints(s.joints.size());
  std::vector<Vec3> ends;
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    const Joint& joint = s.joints[j];
    const Vec3 base = joint.parent >= 0 ? joints[static_cast<std::size_t>(joint.parent)] : Vec3{};
    joints[j] = {base.x + joint.offset.x, base.y + joint.offset.y, base.z + joint.offset.z};
  }
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    for (const Vec3& e : s.joints[j].end_sites)
      ends.push_back({joints[j].x + e.x, joints[j].y + e.y, joints[j].z + e.z});
  }
  joints.insert(joints.end(), ends.begin(), ends.end());
  return joints;
}

/// Coordinate `axis` of p: 0 x, 1 y, anything else z.
inline double axis_component(const Vec3& p, int axis) noexcept {
  return axis == 0 ? p.x : axis == 1 ? p.y : p.z;
}

/// 'X', 'Y' or 'Z' (anything else) for an axis.
inline char axis_letter(int axis) noexcept { return axis == 0 ? 'X' : axis == 1 ? 'Y' : 'Z'; }

/// "+X", "-Z", ...: the axis with its sign (negative below 0).
inline std::string signed_axis_name(int axis, int sign) { return {sign < 0 ? '-' : '+', axis_letter(axis)}; }

}  // namespace keypose::detail
