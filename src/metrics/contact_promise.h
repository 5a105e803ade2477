#pragma once
// Internal to keypose: the contact promise (KeyBudget::max_contact_cm, pipeline.h) and the one
// measure of it, shared by the error budgets (src/select/error_budget.cpp, exact_budget.cpp) and
// the report of the foot slide (foot_slide, src/metrics/contacts.cpp): on every contact frame,
// the distance between every standing foot joint of the reconstruction and of the source.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "../kinematics/fk_kernels.h"
#include "keypose/contacts.h"
#include "keypose/kinematics.h"
#include "keypose/motion.h"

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

/// A contact promise ready for the budgets: the source posed once, the standing joints per frame.
struct ContactPromise {
  double max_cm = 0.0;  ///< 0: no promise
  double unit_cm = 1.0;
  std::vector<std::vector<std::size_t>> standing;  ///< per frame
  std::vector<Vec3> source;                        ///< world positions, points_per_frame per frame
  std::size_t points_per_frame = 0;

  [[nodiscard]] bool active() const noexcept { return max_cm > 0.0; }

  /// The promise's largest error on frame f rebuilt as row (pose: scratch); 0 on a frame
  /// without contacts.
  double frame_error_cm(const Skeleton& skeleton, std::size_t f, std::span<const double> row,
                        Pose& pose) const {
    if (standing[f].empty()) return 0.0;
    detail::forward_kinematics(skeleton, row, pose);
    return contact_frame_error_cm(
        standing[f], std::span<const Vec3>(source.data() + f * points_per_frame, skeleton.joints.size()),
        pose.joints, unit_cm);
  }
};

/// The promise max_cm on the contacts of motion (the motion they were found on).
inline ContactPromise make_contact_promise(const Motion& motion, const Contacts& contacts, double max_cm,
                                           double unit_cm) {
  ContactPromise p;
  p.max_cm = max_cm;
  p.unit_cm = unit_cm;
  p.standing = standing_joints(contacts);
  p.points_per_frame = fk_point_count(motion.skeleton);
  p.source.resize(motion.frames * p.points_per_frame);
  Pose pose;
  for (std::size_t f = 0; f < motion.frames; ++f) {
    detail::forward_kinematics(motion.skeleton, motion.frame(f), pose);
    std::copy(pose.joints.begin(), pose.joints.end(),
              p.source.begin() + static_cast<std::ptrdiff_t>(f * p.points_per_frame));
  }
  return p;
}

}  // namespace keypose::detail
