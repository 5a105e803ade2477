#pragma once
// Promises per joint (KeyBudget::joints, pipeline.h): every joint a rule names, by a glob pattern
// on its name, stays within a position bound (cm) and/or an angle bound (degrees) of the source on
// every frame, so that hands or feet can be held tighter than the spine. docs/algorithms.md,
// "Promises per joint", says what is promised and how the budgets keep it.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// One rule: the joints whose names match pattern (joint_name_matches) stay within max_error_cm of
/// the source's world position (the distance of the joint origins after forward kinematics, in the
/// extraction's centimetres, as position_error measures them) and/or within max_angle_deg of its
/// local rotation (the angle of the relative rotation, as position_error's angles) on every frame.
/// 0: no bound of that kind; a rule has at least one bound > 0.
struct JointPromise {
  std::string pattern;
  double max_error_cm = 0.0;   ///< centimetres, finite and >= 0 (0: none)
  double max_angle_deg = 0.0;  ///< degrees, finite and >= 0 (0: none)
  friend bool operator==(const JointPromise&, const JointPromise&) = default;
};

/// Whether name matches the glob pattern, as fnmatch without flags: `*` any run of bytes, `?` one
/// byte, `[...]` one byte of a set (ranges `a-z`; `!` or `^` first negates; `]` first is itself),
/// `\` takes the next byte as it is; everything else matches itself (case counts).
bool joint_name_matches(std::string_view pattern, std::string_view name) noexcept;

/// A rule well formed: a non-empty pattern, both bounds finite and >= 0, at least one > 0 (an
/// unclosed `[` is taken literally, as fnmatch does). kInvalidArgument with Error::field = field
/// (e.g. "budget.joints[2]"), the message naming the pattern and the bound.
Result<void> check_joint_promise(const JointPromise& rule, std::string_view field = "joint promise");

/// The bounds per joint that the rules give a skeleton: per joint, the tightest (smallest) bound of
/// each kind among the rules that match its name; 0 where no rule of that kind matches.
struct JointBounds {
  std::vector<double> max_cm;   ///< per joint of the skeleton
  std::vector<double> max_deg;  ///< per joint of the skeleton
  /// Per rule, the joints it matches (skeleton order).
  std::vector<std::vector<std::size_t>> matched;
};

/// The rules resolved on skeleton. kInvalidArgument, Error::field "budget.joints[i]", for a rule
/// that fails check_joint_promise and for a pattern that matches no joint (the message names the
/// pattern and a few joint names).
Result<JointBounds> resolve_joint_promises(const Skeleton& skeleton, std::span<const JointPromise> rules);

/// A rule as kept by a reconstruction: the largest error over the joints it matches and every
/// frame.
struct JointPromiseKept {
  JointPromise rule;
  std::vector<std::size_t> joints;  ///< the joints it matches
  double measured_max_cm = 0.0;     ///< over those joints and all frames (0 without a cm bound)
  double measured_max_deg = 0.0;    ///< the same for the angle (0 without an angle bound)
  std::size_t worst_joint = 0;      ///< where the larger share of a bound was used
  std::size_t worst_frame = 0;      ///< row of the motions
  bool met = true;                  ///< every measured value within its bound
};

/// How reconstructed keeps the rules against source (unit_cm centimetres per unit). kMismatch when
/// the motions differ in frames or channels; kInvalidArgument as check_motion, unit_cm <= 0 and
/// resolve_joint_promises.
Result<std::vector<JointPromiseKept>> measure_joint_promises(const Motion& source,
                                                             const Motion& reconstructed,
                                                             std::span<const JointPromise> rules,
                                                             double unit_cm);

}  // namespace keypose
