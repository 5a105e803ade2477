#pragma once
// Internal to keypose: the promises of an error budget beyond its max_cm / max_deg, and the one
// measure of them, shared by the error budgets (src/budget/error_budget.cpp, exact_budget.cpp) and
// the report of the foot slide (foot_slide, src/metrics/contacts.cpp):
//  - the contact promise (KeyBudget::max_contact_cm, pipeline.h): on every contact frame, every
//    standing foot joint of the reconstruction within contact_cm of the source;
//  - the promises per joint (KeyBudget::joints, joint_promise.h): on every frame, every joint a
//    rule matches within its tightest cm bound of the source's position and/or its tightest degree
//    bound of the source's local rotation.
// The contact promise is a position rule on the feet restricted to their contact frames: on frame
// f, joint j is held to the smallest of its rule's bound and, when it stands on f, contact_cm
// (bound_cm). The struct keeps its first name, ContactPromise, for its callers.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "keypose/contacts.h"
#include "keypose/joint_promise.h"
#include "keypose/kinematics.h"
#include "keypose/motion.h"
#include "kinematics/fk_kernels.h"

namespace keypose::detail {

/// The largest distance in cm between the joints `standing` of two posed frames (world
/// positions, skeleton units): the measure of the contact promise on one frame.
inline double contact_frame_error_cm(std::span<const std::size_t> standing, std::span<const Vec3> source,
                                     std::span<const Vec3> rebuilt, double unit_cm) noexcept {
  double worst = 0.0;
  for (std::size_t j : standing) {
    const double dx = rebuilt[j].x - source[j].x;
    const double dy = rebuilt[j].y - source[j].y;
    const double dz = rebuilt[j].z - source[j].z;
    worst = std::max(worst, std::sqrt(dx * dx + dy * dy + dz * dz) * unit_cm);
  }
  return worst;
}

/// Per frame, the foot joints standing on it (Contacts::intervals turned around).
inline std::vector<std::vector<std::size_t>> standing_joints(const Contacts& contacts) {
  std::vector<std::vector<std::size_t>> out(contacts.frames);
  for (const ContactInterval& c : contacts.intervals) {
    for (std::size_t f = c.first; f <= c.last && f < out.size(); ++f) out[f].push_back(c.joint);
  }
  return out;
}

/// The promises ready for the budgets: the source posed once, the standing joints per frame, the
/// bounds per joint.
struct ContactPromise {
  double max_cm = 0.0;  ///< the contact promise, cm; 0: none
  double unit_cm = 1.0;
  std::vector<std::vector<std::size_t>> standing;  ///< per frame (empty lists without contacts)
  std::vector<Vec3> source;                        ///< world positions, points_per_frame per frame
  std::size_t points_per_frame = 0;
  std::size_t joints = 0;
  /// The promises per joint: per joint of the skeleton, its tightest bound (0: none).
  std::vector<double> joint_cm;
  std::vector<double> joint_deg;
  std::vector<std::size_t> cm_joints;   ///< joints with joint_cm > 0
  std::vector<std::size_t> deg_joints;  ///< joints with joint_deg > 0 and a rotation channel
  std::vector<Quat> source_rotation;    ///< frame * deg_joints.size() + i: the source's local rotations

  [[nodiscard]] bool has_contact() const noexcept { return max_cm > 0.0; }
  [[nodiscard]] bool has_joint_rules() const noexcept { return !cm_joints.empty() || !deg_joints.empty(); }
  [[nodiscard]] bool active() const noexcept { return has_contact() || has_joint_rules(); }

  /// The position bound of joint j on frame f, cm: its rule's, tightened to max_cm when it stands
  /// on f; infinity when neither binds it.
  [[nodiscard]] double bound_cm(std::size_t f, std::size_t j) const noexcept {
    double bound =
        joint_cm.empty() || joint_cm[j] == 0.0 ? std::numeric_limits<double>::infinity() : joint_cm[j];
    if (has_contact() && std::find(standing[f].begin(), standing[f].end(), j) != standing[f].end())
      bound = std::min(bound, max_cm);
    return bound;
  }

  /// Whether frame f, rebuilt as row, keeps every promise (pose: scratch). The one check of a
  /// rebuilt frame for greedy and the searched methods; it says only yes or no, since greedy ranks
  /// the removals it allows by cm, whatever the promises (src/budget/error_budget.cpp).
  bool keeps_frame(const Skeleton& skeleton, std::size_t f, std::span<const double> row, Pose& pose) const {
    const bool contacts = has_contact() && !standing[f].empty();
    if (contacts || !cm_joints.empty()) {
      detail::forward_kinematics(skeleton, row, pose);
      const Vec3* src = source.data() + f * points_per_frame;
      const auto within = [&](std::size_t j, double bound) {
        const double dx = pose.joints[j].x - src[j].x;
        const double dy = pose.joints[j].y - src[j].y;
        const double dz = pose.joints[j].z - src[j].z;
        return std::sqrt(dx * dx + dy * dy + dz * dz) * unit_cm <= bound;
      };
      for (const std::size_t j : cm_joints) {
        if (!within(j, joint_cm[j])) return false;
      }
      if (contacts) {
        for (const std::size_t j : standing[f]) {
          if (!within(j, max_cm)) return false;
        }
      }
    }
    for (std::size_t i = 0; i < deg_joints.size(); ++i) {
      const std::size_t j = deg_joints[i];
      const double deg = angle_between_deg(source_rotation[f * deg_joints.size() + i],
                                           joint_rotation(skeleton.joints[j], row));
      if (deg > joint_deg[j]) return false;
    }
    return true;
  }

  /// The contact promise's largest error on frame f rebuilt as row (pose: scratch); 0 on a frame
  /// without contacts.
  double frame_error_cm(const Skeleton& skeleton, std::size_t f, std::span<const double> row,
                        Pose& pose) const {
    if (!has_contact() || standing[f].empty()) return 0.0;
    detail::forward_kinematics(skeleton, row, pose);
    return contact_frame_error_cm(
        standing[f], std::span<const Vec3>(source.data() + f * points_per_frame, skeleton.joints.size()),
        pose.joints, unit_cm);
  }
};

/// The promises on motion: the contact promise max_cm on contacts (found on this motion; null or
/// max_cm 0: none) and the per-joint bounds (resolve_joint_promises on its skeleton; null: none).
/// posed_source: world_positions(motion) when the caller has posed it already (the same joint
/// positions to the bit), else empty and posed here.
inline ContactPromise make_promises(const Motion& motion, const Contacts* contacts, double max_cm,
                                    const JointBounds* bounds, double unit_cm,
                                    std::vector<Vec3> posed_source = {}) {
  ContactPromise p;
  p.max_cm = contacts != nullptr ? max_cm : 0.0;
  p.unit_cm = unit_cm;
  p.joints = motion.skeleton.joints.size();
  p.standing =
      contacts != nullptr ? standing_joints(*contacts) : std::vector<std::vector<std::size_t>>(motion.frames);
  if (bounds != nullptr) {
    p.joint_cm = bounds->max_cm;
    p.joint_deg = bounds->max_deg;
    for (std::size_t j = 0; j < p.joints; ++j) {
      if (p.joint_cm[j] > 0.0) p.cm_joints.push_back(j);
      const Joint& joint = motion.skeleton.joints[j];
      const bool rotates = std::any_of(joint.channels.begin(), joint.channels.end(),
                                       [](ChannelType c) { return is_rotation(c); });
      if (p.joint_deg[j] > 0.0 && rotates) p.deg_joints.push_back(j);
    }
  }
  p.points_per_frame = fk_point_count(motion.skeleton);
  if (!posed_source.empty()) {
    p.source = std::move(posed_source);
  } else {
    p.source.resize(motion.frames * p.points_per_frame);
    Pose pose;
    for (std::size_t f = 0; f < motion.frames; ++f) {
      detail::forward_kinematics(motion.skeleton, motion.frame(f), pose);
      std::copy(pose.joints.begin(), pose.joints.end(),
                p.source.begin() + static_cast<std::ptrdiff_t>(f * p.points_per_frame));
    }
  }
  p.source_rotation.resize(motion.frames * p.deg_joints.size());
  for (std::size_t f = 0; f < motion.frames; ++f) {
    for (std::size_t i = 0; i < p.deg_joints.size(); ++i)
      p.source_rotation[f * p.deg_joints.size() + i] =
          joint_rotation(motion.skeleton.joints[p.deg_joints[i]], motion.frame(f));
  }
  return p;
}

/// The contact promise max_cm on the contacts of motion (the motion they were found on).
inline ContactPromise make_contact_promise(const Motion& motion, const Contacts& contacts, double max_cm,
                                           double unit_cm) {
  return make_promises(motion, &contacts, max_cm, nullptr, unit_cm);
}

}  // namespace keypose::detail
