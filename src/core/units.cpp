#include "keypose/units.h"

#include "keypose/load.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/body_layout.h"
#include "core/text.h"
#include "keypose/kinematics.h"
#include "kinematics/fk_kernels.h"

namespace keypose {

namespace {

using detail::axis_component;
using detail::Layout;
using detail::layout_of;
using detail::rest_points;
using detail::signed_axis_name;

// Parent of every joint of the 31-joint CMU skeleton, in the joint order the CMU ASF hierarchy
// gives (legs, back, neck and head, arms): shared by the cgspeed MotionBuilder and 3ds Max
// conversions, amc2bvh and our ASF reading (read from the shared data files).
constexpr std::array<int, 31> kCmuParents = {-1, 0,  1,  2,  3,  4,  0,  6,  7,  8,  9,  0,  11, 12, 13, 14,
                                             15, 13, 17, 18, 19, 20, 21, 20, 13, 24, 25, 26, 27, 28, 27};
constexpr std::array<std::string_view, 31> kMotionBuilderNames = {
    "Hips",         "LHipJoint",      "LeftUpLeg",      "LeftLeg",         "LeftFoot",
    "LeftToeBase",  "RHipJoint",      "RightUpLeg",     "RightLeg",        "RightFoot",
    "RightToeBase", "LowerBack",      "Spine",          "Spine1",          "Neck",
    "Neck1",        "Head",           "LeftShoulder",   "LeftArm",         "LeftForeArm",
    "LeftHand",     "LeftFingerBase", "LeftHandIndex1", "LThumb",          "RightShoulder",
    "RightArm",     "RightForeArm",   "RightHand",      "RightFingerBase", "RightHandIndex1",
    "RThumb"};
constexpr std::array<std::string_view, 31> kMaxNames = {
    "Hips",      "LHipJoint", "LeftHip",    "LeftKnee",    "LeftAnkle",     "LeftToe",    "RHipJoint",
    "RightHip",  "RightKnee", "RightAnkle", "RightToe",    "lowerback",     "Chest",      "Chest2",
    "lowerneck", "Neck",      "Head",       "LeftCollar",  "LeftShoulder",  "LeftElbow",  "LeftWrist",
    "lhand",     "LFingers",  "LThumb",     "RightCollar", "RightShoulder", "RightElbow", "RightWrist",
    "rhand",     "RFingers",  "RThumb"};
// The CMU ASF bone names; joint 0 is "hip" in amc2bvh output and "root" in our ASF reading.
constexpr std::array<std::string_view, 31> kAsfNames = {
    "root",      "lhipjoint", "lfemur",   "ltibia",    "lfoot",     "ltoes",    "rhipjoint", "rfemur",
    "rtibia",    "rfoot",     "rtoes",    "lowerback", "upperback", "thorax",   "lowerneck", "upperneck",
    "head",      "lclavicle", "lhumerus", "lradius",   "lwrist",    "lhand",    "lfingers",  "lthumb",
    "rclavicle", "rhumerus",  "rradius",  "rwrist",    "rhand",     "rfingers", "rthumb"};
// The cgspeed Daz-friendly conversion: the CMU motion on a fixed Daz figure (43 joints).
constexpr std::array<int, 43> kDazParents = {-1, 0,  1,  2,  3,  4,  4,  2,  7,  8,  9,  10, 11, 10, 13,
                                             10, 15, 10, 17, 10, 19, 2,  21, 22, 23, 24, 25, 24, 27, 24,
                                             29, 24, 31, 24, 33, 0,  35, 36, 37, 0,  39, 40, 41};
constexpr std::array<std::string_view, 43> kDazNames = {
    "hip",      "abdomen", "chest",   "neck",     "head",    "leftEye",  "rightEye", "rCollar", "rShldr",
    "rForeArm", "rHand",   "rThumb1", "rThumb2",  "rIndex1", "rIndex2",  "rMid1",    "rMid2",   "rRing1",
    "rRing2",   "rPinky1", "rPinky2", "lCollar",  "lShldr",  "lForeArm", "lHand",    "lThumb1", "lThumb2",
    "lIndex1",  "lIndex2", "lMid1",   "lMid2",    "lRing1",  "lRing2",   "lPinky1",  "lPinky2", "rButtock",
    "rThigh",   "rShin",   "rFoot",   "lButtock", "lThigh",  "lShin",    "lFoot"};

template <std::size_t N>
bool same_topology(const Skeleton& s, const std::array<int, N>& parents) noexcept {
  if (s.joints.size() != N) return false;
  for (std::size_t j = 0; j < N; ++j) {
    if (s.joints[j].parent != parents[j]) return false;
  }
  return true;
}

// Names equal in order; the first joint of the ASF set may also be amc2bvh's "hip".
template <std::size_t N>
bool same_names(const Skeleton& s, const std::array<std::string_view, N>& names,
                std::size_t from = 0) noexcept {
  for (std::size_t j = from; j < N; ++j) {
    if (!text::iequals(s.joints[j].name, names[j])) return false;
  }
  return true;
}

struct PoseHeight {
  bool standing = false;
  double units = 0.0;
  int axis = 1;
  int sign = 1;
};

// Height of one pose (points: joints, then End Sites, as Pose lays them out).
PoseHeight pose_height(const Layout& l, std::span<const Vec3> points) {
  PoseHeight h;
  if (points.empty()) return h;
  if (l.head) {
    const Vec3& head = points[*l.head];
    const Vec3& pelvis = points[l.pelvis];
    const std::array<double, 3> d = {head.x - pelvis.x, head.y - pelvis.y, head.z - pelvis.z};
    const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (std::abs(d[static_cast<std::size_t>(a)]) > std::abs(d[static_cast<std::size_t>(axis)])) axis = a;
    }
    const double along = std::abs(d[static_cast<std::size_t>(axis)]);
    if (!(norm > 0) || along < 0.5 * norm) return h;  // the head is not above the pelvis along an axis
    h.axis = axis;
    h.sign = d[static_cast<std::size_t>(axis)] > 0 ? 1 : -1;
  }
  const auto up = [&](const Vec3& p) { return h.sign * axis_component(p, h.axis); };
  double top = -std::numeric_limits<double>::infinity();
  double bottom = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double u = up(points[i]);
    bottom = std::min(bottom, u);
    if (!l.head || l.in_head[i]) top = std::max(top, u);
  }
  if (l.head) {
    // Feet below the pelvis by at least half the head's height above it: a figure standing, not
    // lying with its legs along the head's direction. Every leg (branch below the pelvis without
    // the head) must reach that low; without legs, the lowest point must.
    const double pelvis_up = up(points[l.pelvis]);
    const double low_enough = pelvis_up - 0.5 * (up(points[*l.head]) - pelvis_up);
    std::vector<double> leg_low(l.legs, std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (l.leg_of[i] >= 0) {
        double& low = leg_low[static_cast<std::size_t>(l.leg_of[i])];
        low = std::min(low, up(points[i]));
      }
    }
    if (bottom > low_enough) return h;
    for (double low : leg_low) {
      if (low > low_enough) return h;
    }
  }
  h.units = top - bottom;
  h.standing = h.units > 0;
  return h;
}

struct Candidate {
  const char* name;
  const char* plural;  // "162.6 cm in inches": English plurals are not name + "s"
  double cm;
};
constexpr std::array<Candidate, 5> kCandidates = {
    {{"millimetre", "millimetres", 0.1},
     {"centimetre", "centimetres", 1.0},
     {"inch", "inches", kInchCm},
     {"CMU unit (1/0.45 inch)", "CMU units (1/0.45 inch each)", kCmuUnitCm},
     {"metre", "metres", 100.0}}};

// "the CMU MotionBuilder-friendly skeleton"; the amc2bvh one is named after the CMU's ASF bones
// already ("the CMU ASF bones skeleton", not "the CMU CMU ASF bones skeleton").
std::string cmu_joint_set_text(CmuSkeleton kind) {
  const std::string_view name = cmu_skeleton_name(kind);
  return name.starts_with("CMU ") ? fmt::format("the {} skeleton", name)
                                  : fmt::format("the CMU {} skeleton", name);
}

}  // namespace

const char* unit_source_name(UnitSource source) noexcept {
  switch (source) {
    case UnitSource::kCmuStructure: return "cmu-structure";
    case UnitSource::kAsfUnits: return "asf-units";
    case UnitSource::kRestHeight: return "rest-height";
    case UnitSource::kUser: return "user";
    case UnitSource::kDefault: return "default";
    case UnitSource::kFileUnit: return "file-unit";
  }
  return "default";
}

const char* cmu_skeleton_name(CmuSkeleton kind) noexcept {
  switch (kind) {
    case CmuSkeleton::kMotionBuilder: return "MotionBuilder-friendly";
    case CmuSkeleton::kMax: return "3ds Max-friendly";
    case CmuSkeleton::kAmc: return "CMU ASF bones";
    case CmuSkeleton::kDaz: return "Daz-friendly";
    case CmuSkeleton::kNone: return "none";
  }
  return "none";
}

CmuSkeleton cmu_skeleton(const Skeleton& skeleton) noexcept {
  if (same_topology(skeleton, kCmuParents)) {
    if (same_names(skeleton, kMotionBuilderNames)) return CmuSkeleton::kMotionBuilder;
    if (same_names(skeleton, kMaxNames)) return CmuSkeleton::kMax;
    if (same_names(skeleton, kAsfNames, 1) &&
        (text::iequals(skeleton.joints[0].name, "root") || text::iequals(skeleton.joints[0].name, "hip")))
      return CmuSkeleton::kAmc;
  }
  if (same_topology(skeleton, kDazParents) && same_names(skeleton, kDazNames)) return CmuSkeleton::kDaz;
  return CmuSkeleton::kNone;
}

Result<FigureHeight> figure_height(const Motion& motion, const UnitOptions& options) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  FigureHeight out;
  const Skeleton& s = motion.skeleton;
  if (s.joints.empty()) {
    out.note = "no joints";
    return out;
  }
  const Layout layout = layout_of(s);
  const std::string top_text = layout.head ? fmt::format("top of {}", s.joints[*layout.head].name)
                                           : std::string("no joint named *head*: the whole figure along +Y");
  const std::vector<Vec3> rest = rest_points(s);
  const PoseHeight r = pose_height(layout, rest);
  if (r.standing) {
    out.units = r.units;
    out.up_axis = r.axis;
    out.up_sign = r.sign;
    out.note = fmt::format("rest pose, {} to the feet along {}", top_text, signed_axis_name(r.axis, r.sign));
    return out;
  }
  out.from_rest = false;
  if (!layout.head || motion.frames == 0) {
    out.note = "the rest pose does not stand upright and there are no frames to measure";
    return out;
  }
  const std::size_t count = std::max<std::size_t>(1, std::min(options.posed_frames, motion.frames));
  std::vector<double> heights;
  std::vector<int> axes;
  Pose pose;
  std::vector<Vec3> points;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t f = count == 1 ? 0 : i * (motion.frames - 1) / (count - 1);
    detail::forward_kinematics(s, motion.frame(f), pose);
    points.assign(pose.joints.begin(), pose.joints.end());
    points.insert(points.end(), pose.end_sites.begin(), pose.end_sites.end());
    const PoseHeight h = pose_height(layout, points);
    if (!h.standing) continue;
    heights.push_back(h.units);
    axes.push_back(h.sign * (h.axis + 1));
  }
  if (heights.empty()) {
    out.note = fmt::format("neither the rest pose nor any of {} posed frames stands upright", count);
    return out;
  }
  auto mid = heights.begin() + static_cast<std::ptrdiff_t>(heights.size() / 2);
  std::nth_element(heights.begin(), mid, heights.end());
  out.units = *mid;
  // The most frequent up axis of the upright frames, for the note.
  std::array<std::size_t, 7> votes{};
  for (int a : axes) ++votes[static_cast<std::size_t>(a + 3)];
  const auto best = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin()) - 3;
  out.up_axis = std::abs(best) - 1;
  out.up_sign = best > 0 ? 1 : -1;
  out.frames_used = heights.size();
  out.note = fmt::format("rest pose does not stand; median of {} of {} posed frames, {} to the feet along {}",
                         heights.size(), count, top_text, signed_axis_name(out.up_axis, out.up_sign));
  return out;
}

Result<UnitChoice> detect_unit(const Motion& motion, const UnitHints& hints, const UnitOptions& options) {
  auto height_or = figure_height(motion, options);
  if (!height_or) return std::unexpected(height_or.error());
  const FigureHeight& height = *height_or;
  UnitChoice u;
  const auto plausible = [&](double cm_per_unit) {
    const double cm = height.units * cm_per_unit;
    return height.units > 0 && cm >= options.min_height_cm && cm <= options.max_height_cm;
  };
  const bool user_ok =
      hints.user_cm_per_unit && *hints.user_cm_per_unit > 0 && std::isfinite(*hints.user_cm_per_unit);
  const CmuSkeleton cmu = cmu_skeleton(motion.skeleton);
  const double cmu_cm = cmu == CmuSkeleton::kDaz ? 1.0 : kCmuUnitCm;
  std::string rescaled;  // why a CMU joint set did not decide
  const bool file_ok =
      hints.file_cm_per_unit && *hints.file_cm_per_unit > 0 && std::isfinite(*hints.file_cm_per_unit);
  std::string declared;  // why a scene file's own unit did not decide
  if (file_ok && !plausible(*hints.file_cm_per_unit) && height.units > 0) {
    declared = fmt::format(
        "; the file declares 1 unit = {:.6g} cm ({}), which makes the figure {:.4g} cm tall: "
        "not a person's height, so not used",
        *hints.file_cm_per_unit, hints.file_unit_note, height.units * *hints.file_cm_per_unit);
  }
  if (user_ok) {
    u.cm_per_unit = *hints.user_cm_per_unit;
    u.source = UnitSource::kUser;
    u.unit_name = "user";
    u.reason = "given by the user";
  } else if (hints.asf_length_unit && *hints.asf_length_unit > 0 && std::isfinite(*hints.asf_length_unit)) {
    u.cm_per_unit = kInchCm / *hints.asf_length_unit;
    u.source = UnitSource::kAsfUnits;
    u.unit_name = fmt::format("1/{:g} inch", *hints.asf_length_unit);
    u.reason = fmt::format("ASF :units length {:g}", *hints.asf_length_unit);
  } else if (file_ok && plausible(*hints.file_cm_per_unit)) {
    u.cm_per_unit = *hints.file_cm_per_unit;
    u.source = UnitSource::kFileUnit;
    u.unit_name = "file";
    u.reason = fmt::format("declared by the file: {}", hints.file_unit_note);
  } else if (cmu != CmuSkeleton::kNone && plausible(cmu_cm)) {
    u.cm_per_unit = cmu_cm;
    u.source = UnitSource::kCmuStructure;
    u.unit_name = cmu == CmuSkeleton::kDaz ? "centimetre" : "CMU unit (1/0.45 inch)";
    u.reason = fmt::format("joint set of {}", cmu_joint_set_text(cmu));
  } else if (height.units > 0) {
    if (cmu != CmuSkeleton::kNone) {
      rescaled = fmt::format("; joint set of {}, but {:.4g} cm tall in its unit (rescaled)",
                             cmu_joint_set_text(cmu), height.units * cmu_cm);
    }
    const Candidate* best = &kCandidates[0];
    for (const Candidate& c : kCandidates) {
      if (std::abs(std::log(height.units * c.cm / kReferenceHeightCm)) <
          std::abs(std::log(height.units * best->cm / kReferenceHeightCm)))
        best = &c;
    }
    u.cm_per_unit = best->cm;
    u.source = UnitSource::kRestHeight;
    u.unit_name = best->name;
    u.reason = fmt::format("the figure is {:.4g} units tall ({}): {:.4g} cm in {}{}", height.units,
                           height.note, height.units * best->cm, best->plural, rescaled);
  } else {
    u.cm_per_unit = kCmuUnitCm;
    u.source = UnitSource::kDefault;
    u.unit_name = "CMU unit (1/0.45 inch)";
    u.reason = fmt::format("no known joint set, no ASF units and no measurable height ({})", height.note);
  }
  if (u.source != UnitSource::kUser) u.reason += declared;
  if (hints.user_cm_per_unit && !user_ok)
    u.reason += fmt::format("; the given unit {} is not > 0, ignored", *hints.user_cm_per_unit);
  u.rest_height_cm = height.units * u.cm_per_unit;
  u.plausible_human = plausible(u.cm_per_unit);
  if (!u.plausible_human) {
    u.warning =
        height.units > 0
            ? fmt::format(
                  "the figure is {:.4g} cm tall at {:.6g} cm per unit ({}), outside the {:g} - {:g} cm "
                  "of a person: centimetres may be wrong",
                  u.rest_height_cm, u.cm_per_unit, unit_source_name(u.source), options.min_height_cm,
                  options.max_height_cm)
            : fmt::format("the figure's height cannot be measured ({}): {:.6g} cm per unit ({}) is a guess",
                          height.note, u.cm_per_unit, unit_source_name(u.source));
  }
  return u;
}

std::string unit_line(const UnitChoice& unit) {
  // A figure whose height could not be measured has rest_height_cm 0: said so, not "0 cm tall".
  const std::string height = unit.rest_height_cm > 0
                                 ? fmt::format("figure {:.4g} cm tall", unit.rest_height_cm)
                                 : std::string("figure height not measured");
  return fmt::format("1 unit = {:.6g} cm (source: {}, {}; {})", unit.cm_per_unit,
                     unit_source_name(unit.source), unit.reason, height);
}

UnitHints unit_hints(const LoadedMotion& loaded, UnitHints given) {
  if (!given.asf_length_unit) given.asf_length_unit = loaded.asf_length_unit;
  if (!given.file_cm_per_unit && loaded.scene) {
    given.file_cm_per_unit = loaded.scene->declared_cm_per_unit;
    given.file_unit_note = loaded.scene->declared_unit_note;
  }
  return given;
}

Result<UnitChoice> resolve_unit(const LoadedMotion& loaded, std::optional<double> user_cm_per_unit) {
  UnitHints hints;
  hints.user_cm_per_unit = user_cm_per_unit;
  return detect_unit(loaded.motion, unit_hints(loaded, std::move(hints)));
}

}  // namespace keypose
