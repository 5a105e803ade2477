#pragma once
// Internal to the core library: the parts of a body that the unit rule (units.cpp, the figure's
// height) and the contact detection (src/metrics/contacts.cpp, the feet) both read off a
// skeleton: the head, the pelvis and the legs. One rule for both. Built on the skeleton geometry
// of skeleton_geometry.h (names, the pelvis, the rest pose), which the drawings share too.

#include <cstddef>
#include <optional>
#include <vector>

#include "core/skeleton_geometry.h"
#include "keypose/motion.h"

namespace keypose::detail {

// What a pose measurement needs from the skeleton, computed once.
struct Layout {
  std::optional<std::size_t> head;
  std::size_t pelvis = 0;
  std::vector<bool> in_head;  // per point (joints, then End Sites): the head or below it
  // Per point: which child of the pelvis it hangs from (index into legs), -1 for none or the
  // head's branch. The branches below the pelvis that do not hold the head are the legs.
  std::vector<int> leg_of;
  std::size_t legs = 0;
};

inline Layout layout_of(const Skeleton& s) {
  Layout l;
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    if (contains_head(s.joints[j].name)) {
      l.head = j;
      break;
    }
  }
  l.pelvis = pelvis_joint(s);
  std::vector<bool> joint_in_head(s.joints.size(), false);
  if (l.head) {
    joint_in_head[*l.head] = true;
    for (std::size_t j = *l.head + 1; j < s.joints.size(); ++j) {  // parents come first
      const int p = s.joints[j].parent;
      if (p >= 0 && joint_in_head[static_cast<std::size_t>(p)]) joint_in_head[j] = true;
    }
  }
  // The pelvis's child whose branch holds the head (walk up from the head).
  int head_branch = -1;
  if (l.head) {
    for (int a = static_cast<int>(*l.head); a >= 0; a = s.joints[static_cast<std::size_t>(a)].parent) {
      if (s.joints[static_cast<std::size_t>(a)].parent == static_cast<int>(l.pelvis)) head_branch = a;
    }
  }
  std::vector<int> joint_leg(s.joints.size(), -1);
  for (std::size_t j = l.pelvis + 1; j < s.joints.size(); ++j) {
    const int p = s.joints[j].parent;
    if (p == static_cast<int>(l.pelvis)) {
      if (static_cast<int>(j) != head_branch) joint_leg[j] = static_cast<int>(l.legs++);
    } else if (p >= 0) {
      joint_leg[j] = joint_leg[static_cast<std::size_t>(p)];
    }
  }
  l.in_head = joint_in_head;
  l.leg_of = joint_leg;
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    for (std::size_t e = 0; e < s.joints[j].end_sites.size(); ++e) {
      l.in_head.push_back(joint_in_head[j]);
      l.leg_of.push_back(joint_leg[j]);
    }
  }
  return l;
}

}  // namespace keypose::detail
