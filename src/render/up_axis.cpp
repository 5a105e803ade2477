// The up axis and facing of a drawing (keypose/up_axis.h): world to drawing coordinates, the rule
// that finds a skeleton's up axis from its rest pose, and the quarter turn that makes the figure
// face the front camera, from the rest pose or from the motion.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <vector>

#include "core/skeleton_geometry.h"
#include "keypose/kinematics.h"
#include "keypose/up_axis.h"
#include "kinematics/fk_kernels.h"
#include "sides.h"
#include "unchecked.h"

namespace keypose {

std::string up_axis_name(UpAxis up) { return detail::signed_axis_name(up.axis, up.sign); }

namespace {

// The rotation (determinant +1) taking the up axis to +Y, so left stays left.
Vec3 up_to_y(UpAxis up, const Vec3& p) noexcept {
  const bool neg = up.sign < 0;
  switch (up.axis) {
    case 0: return neg ? Vec3{p.y, -p.x, p.z} : Vec3{-p.y, p.x, p.z};
    case 2: return neg ? Vec3{p.x, -p.z, p.y} : Vec3{p.x, p.z, -p.y};
    default: return neg ? Vec3{p.x, -p.y, -p.z} : p;
  }
}

// n quarter turns about +Y, each (x, y, z) -> (z, y, -x); exact (no trigonometry).
Vec3 quarter_turns(std::uint8_t n, const Vec3& p) noexcept {
  switch (n % 4) {
    case 1: return {p.z, p.y, -p.x};
    case 2: return {-p.x, p.y, -p.z};
    case 3: return {-p.z, p.y, p.x};
    default: return p;
  }
}

// The best of four quarter turns for a facing direction (fx, fz) in the drawn horizontal plane:
// the one bringing it closest to +Z, the smallest on a tie. After n turns its z is f.z, -f.x,
// -f.z, f.x for n = 0..3.
std::uint8_t turns_towards_plus_z(double fx, double fz) {
  const std::array<double, 4> z_after = {fz, -fx, -fz, fx};
  std::uint8_t best = 0;
  for (std::uint8_t n = 1; n < 4; ++n) {
    if (z_after[n] > z_after[best]) best = n;
  }
  return best;
}

}  // namespace

Vec3 to_drawing(UpAxis up, const Vec3& p) noexcept { return quarter_turns(up.turns, up_to_y(up, p)); }

namespace detail {

Result<void> check_skeleton_alone(const Skeleton& skeleton, std::string_view name) {
  if (auto ok = check_skeleton(skeleton, name); !ok) return ok;
  if (skeleton.joints.empty())
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, fmt::format("{}: has no joints", name));
  return {};
}

std::uint8_t facing_turns_unchecked(const Skeleton& skeleton, UpAxis up) {
  if (skeleton.joints.empty()) return 0;
  up.turns = 0;
  const std::vector<Vec3> rest = rest_points(skeleton);  // joints first
  Vec3 left{0, 0, 0};
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    const auto [side, twin] = detail::name_side(skeleton, skeleton.joints[j].name);
    if (side != BodySide::kLeft || !twin) continue;
    const Vec3 a = to_drawing(up, rest[j]);
    const Vec3 b = to_drawing(up, rest[*twin]);
    left = {left.x + a.x - b.x, left.y + a.y - b.y, left.z + a.z - b.z};
  }
  // Facing = left x up, up = +Y: (-left.z, 0, left.x).
  return turns_towards_plus_z(-left.z, left.x);
}

}  // namespace detail

Result<std::uint8_t> facing_turns(const Skeleton& skeleton, UpAxis up) {
  if (auto ok = detail::check_skeleton_alone(skeleton, "skeleton"); !ok) return std::unexpected(ok.error());
  return detail::facing_turns_unchecked(skeleton, up);
}

namespace {

// Left joints that start a limb, paired with their right twins: a joint whose name gives it a
// side, with at most one sided ancestor before the centre line (CMU's lhipjoint and lfemur,
// LeftShoulder and LeftArm). Hands, fingers and feet, which a boxer or a dancer swings across,
// are left out: the hips and shoulders say where the body faces.
std::vector<std::pair<std::size_t, std::size_t>> limb_root_pairs(const Skeleton& skeleton) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    const auto [side, twin] = detail::name_side(skeleton, skeleton.joints[j].name);
    if (side != BodySide::kLeft || !twin) continue;
    int sided_ancestors = 0;
    for (int k = skeleton.joints[j].parent; k >= 0; k = skeleton.joints[static_cast<std::size_t>(k)].parent) {
      if (detail::name_side(skeleton, skeleton.joints[static_cast<std::size_t>(k)].name).first ==
          BodySide::kCentre) {
        break;
      }
      ++sided_ancestors;
    }
    if (sided_ancestors <= 1) pairs.emplace_back(j, *twin);
  }
  return pairs;
}

}  // namespace

Result<Facing> motion_facing(const Motion& motion, UpAxis up) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  up.turns = 0;
  Facing out;
  out.rest_turns = detail::facing_turns_unchecked(motion.skeleton, up);
  out.turns = out.rest_turns;
  const auto pairs = limb_root_pairs(motion.skeleton);
  if (pairs.empty() || motion.frames == 0) return out;
  const std::size_t samples = std::min(motion.frames, kFacingSampleFrames);
  double sum_x = 0.0;
  double sum_z = 0.0;
  Pose pose;
  for (std::size_t s = 0; s < samples; ++s) {
    // Evenly spaced over the motion, first and last frame included.
    const std::size_t f = samples == 1 ? 0 : s * (motion.frames - 1) / (samples - 1);
    detail::forward_kinematics(motion.skeleton, motion.frame(f), pose);
    double lx = 0.0;
    double lz = 0.0;
    for (const auto& [l, r] : pairs) {
      const Vec3 a = to_drawing(up, pose.joints[l]);
      const Vec3 b = to_drawing(up, pose.joints[r]);
      lx += a.x - b.x;
      lz += a.z - b.z;
    }
    const double len = std::hypot(lx, lz);
    if (!(len > 0) || !std::isfinite(len)) continue;
    ++out.frames_counted;
    // Facing = left x up with up = +Y: (-left.z, 0, left.x), one unit per frame.
    sum_x += -lz / len;
    sum_z += lx / len;
  }
  if (out.frames_counted == 0) return out;
  out.agreement = std::hypot(sum_x, sum_z) / static_cast<double>(out.frames_counted);
  if (out.agreement < kFacingMinAgreement) return out;
  out.from_motion = true;
  out.turns = turns_towards_plus_z(sum_x, sum_z);
  return out;
}

std::string facing_turn_note(UpAxis up) {
  if (up.turns % 4 == 0) return "";
  return fmt::format(", turned {}° to face the camera", 90 * (up.turns % 4));
}

const char* up_request_name(UpRequest request) noexcept {
  switch (request) {
    case UpRequest::kY: return "y";
    case UpRequest::kZ: return "z";
    case UpRequest::kAuto: break;
  }
  return "auto";
}

std::optional<UpRequest> parse_up(std::string_view text) noexcept {
  if (text == "auto") return UpRequest::kAuto;
  if (text == "y") return UpRequest::kY;
  if (text == "z") return UpRequest::kZ;
  return std::nullopt;
}

namespace detail {

UpChoice detect_up_axis_unchecked(const Skeleton& skeleton) {
  UpChoice choice;
  choice.automatic = true;
  if (skeleton.joints.empty()) {
    choice.warning = "automatic up axis (UpRequest::kAuto): the skeleton has no joints; drawing +Y up";
    return choice;
  }
  // The rest pose: the joints, then the End Sites from index joints.size().
  const std::vector<Vec3> points = rest_points(skeleton);
  std::array<double, 3> extent{};
  for (int a = 0; a < 3; ++a) {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (const Vec3& p : points) {
      lo = std::min(lo, axis_component(p, a));
      hi = std::max(hi, axis_component(p, a));
    }
    extent[static_cast<std::size_t>(a)] = hi - lo;
  }
  // (1) Lateral axis: left/right twins lie apart along it (the arms of a T-pose make the rest
  // pose as wide as it is tall, so the plain tallest extent cannot tell up from sideways).
  std::array<double, 3> apart{};
  std::size_t pairs = 0;
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    const auto [side, twin] = detail::name_side(skeleton, skeleton.joints[j].name);
    if (side != BodySide::kLeft || !twin) continue;
    ++pairs;
    for (int a = 0; a < 3; ++a) {
      apart[static_cast<std::size_t>(a)] +=
          std::abs(axis_component(points[j], a) - axis_component(points[*twin], a));
    }
  }
  int lateral = -1;
  if (pairs > 0) {
    const auto it = std::max_element(apart.begin(), apart.end());
    if (*it > 0) lateral = static_cast<int>(it - apart.begin());
  }
  // (2) Up: the tallest of the other axes, clearly taller than the next.
  int up = -1;
  int second = -1;
  for (int a = 0; a < 3; ++a) {
    if (a == lateral) continue;
    const double e = extent[static_cast<std::size_t>(a)];
    if (up < 0 || e > extent[static_cast<std::size_t>(up)]) {
      second = up;
      up = a;
    } else if (second < 0 || e > extent[static_cast<std::size_t>(second)]) {
      second = a;
    }
  }
  const double tall = extent[static_cast<std::size_t>(up)];
  const double next = extent[static_cast<std::size_t>(second)];
  const std::string lateral_text =
      lateral < 0 ? std::string("no left/right joint pairs")
                  : fmt::format("{} left/right pairs apart along {}", pairs, axis_letter(lateral));
  const double widest = *std::max_element(extent.begin(), extent.end());
  if (!(tall > 0) || tall < kUpAxisMinRatio * next || tall < kUpMinShareOfWidest * widest) {
    choice.warning = fmt::format(
        "the automatic up axis (UpRequest::kAuto) cannot be told: the rest pose is {:.4g} units along {}, {:.4g} along {} and "
        "{:.4g} at its widest ({}); drawing +Y up (request y or z)",
        tall, axis_letter(up), next, axis_letter(second), widest, lateral_text);
    choice.reason = "fallback";
    return choice;
  }
  // (3) Sign: the head (or the top of the centre line) is above the root.
  const Vec3 root = points.front();
  std::optional<double> lift;
  std::string by;
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    if (detail::contains_head(skeleton.joints[j].name)) {
      lift = axis_component(points[j], up) - axis_component(root, up);
      by = fmt::format("joint {}", skeleton.joints[j].name);
      break;
    }
  }
  if (!lift) {
    std::size_t site = 0;
    double best = -1.0;
    for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
      for (std::size_t e = 0; e < skeleton.joints[j].end_sites.size(); ++e, ++site) {
        // A centre-line End Site: neither the joint nor any ancestor is on a side.
        bool centre = true;
        for (int k = static_cast<int>(j); k >= 0; k = skeleton.joints[static_cast<std::size_t>(k)].parent) {
          if (detail::name_side(skeleton, skeleton.joints[static_cast<std::size_t>(k)].name).first !=
              BodySide::kCentre) {
            centre = false;
            break;
          }
        }
        if (!centre) continue;
        const double d = axis_component(points[skeleton.joints.size() + site], up) - axis_component(root, up);
        if (std::abs(d) > best) {
          best = std::abs(d);
          lift = d;
          by = fmt::format("End Site of {}", skeleton.joints[j].name);
        }
      }
    }
  }
  choice.up.axis = static_cast<std::uint8_t>(up);
  if (!lift || std::abs(*lift) < kUpSignMinShare * tall) {
    choice.warning = fmt::format(
        "the automatic up axis (UpRequest::kAuto) is {} but its sign is not decided (no head joint or centre End Site clearly above or "
        "below the root); drawing +{} up",
        axis_letter(up), axis_letter(up));
    choice.reason = fmt::format(
        "rest pose tallest along {} ({:.4g} vs {:.4g} units, widest {:.4g}; {}), sign not decided",
        axis_letter(up), tall, next, widest, lateral_text);
    return choice;
  }
  choice.up.sign = *lift < 0 ? std::int8_t{-1} : std::int8_t{1};
  choice.reason = fmt::format(
      "rest pose tallest along {} ({:.4g} vs {:.4g} units, widest {:.4g}; {}), {} on the {} side of the root",
      axis_letter(up), tall, next, widest, lateral_text, by, *lift < 0 ? "-" : "+");
  return choice;
}

UpChoice resolve_up_unchecked(const Skeleton& skeleton, UpRequest request) {
  UpChoice choice;
  switch (request) {
    case UpRequest::kY:
      choice.up = {1, 1};
      choice.reason = "requested y";
      break;
    case UpRequest::kZ:
      choice.up = {2, 1};
      choice.reason = "requested z";
      break;
    case UpRequest::kAuto: choice = detect_up_axis_unchecked(skeleton); break;
  }
  choice.up.turns = facing_turns_unchecked(skeleton, choice.up);
  return choice;
}

}  // namespace detail

Result<UpChoice> detect_up_axis(const Skeleton& skeleton) {
  if (auto ok = detail::check_skeleton_alone(skeleton, "skeleton"); !ok) return std::unexpected(ok.error());
  return detail::detect_up_axis_unchecked(skeleton);
}

Result<UpChoice> resolve_up(const Skeleton& skeleton, UpRequest request) {
  if (auto ok = detail::check_skeleton_alone(skeleton, "skeleton"); !ok) return std::unexpected(ok.error());
  return detail::resolve_up_unchecked(skeleton, request);
}

Result<UpChoice> resolve_up(const Motion& motion, UpRequest request) {
  // Checked before the rest pose is read through the parents; a motion without joints is well
  // formed (check_motion) and gets the fallback +Y with a warning.
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  UpChoice choice = detail::resolve_up_unchecked(motion.skeleton, request);
  auto facing_or = motion_facing(motion, choice.up);
  if (!facing_or) return std::unexpected(facing_or.error());
  const Facing& facing = *facing_or;
  choice.up.turns = facing.turns;
  choice.facing =
      facing.from_motion
          ? fmt::format("the heading of the hips and shoulders over {} frames (agreement {:.2f})",
                        facing.frames_counted, facing.agreement)
      : facing.frames_counted > 0
          ? fmt::format("the rest pose (the motion faces every way: agreement {:.2f})", facing.agreement)
          : std::string("the rest pose");
  return choice;
}

}  // namespace keypose
