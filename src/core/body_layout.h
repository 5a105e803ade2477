#pragma once
// Internal to the core library: the parts of a body that the unit rule (units.cpp, the figure's
// height) and the contact detection (src/metrics/contacts.cpp, the feet) both read off a
// skeleton: the head, the pelvis and the legs. One rule for both.

#include <cctype>
#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include "keypose/motion.h"

namespace keypose::detail {

/// Two strings equal, ASCII case ignored.
inline bool ascii_iequal(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

/// True when name contains "head", ASCII case ignored.
inline bool contains_head(std::string_view name) noexcept {
  for (std::size_t i = 0; i + 4 <= name.size(); ++i) {
    if (ascii_iequal(name.substr(i, 4), "head")) return true;
  }
  return false;
}

// The first joint with two or more children (joints or End Sites) down the chain of single-child
// joints from the root: the pelvis below a static root joint (the Bandai files' joint_Root).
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
