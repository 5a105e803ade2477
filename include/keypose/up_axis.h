#pragma once
// Which way is up in a drawing, and which way the figure faces: the rotation from world to
// drawing coordinates (docs/conventions.md, "Up axis (drawings)"), the rule that finds a
// skeleton's up axis from its rest pose, and the quarter turn that makes the figure face the
// front camera. Part of keypose_render (keypose/render.h includes it).
//
// Drawing coordinates: the world positions rotated so that the skeleton's up axis (UpAxis; the
// CMU files are +Y-up, other/bvh_test1.bvh is +Z-up) becomes +Y, then turned about +Y by quarter
// turns so that the figure faces +Z (facing_turns, motion_facing). In drawing coordinates the
// front view looks along -Z (screen right = +X, up = +Y) and the side view looks along -X from +X
// (screen right = -Z, up = +Y).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// Which world axis points up: axis 0 (x), 1 (y) or 2 (z), sign +1 or -1. Default +Y (BVH's
/// usual convention and the CMU files').
struct UpAxis {
  std::uint8_t axis = 1;
  std::int8_t sign = 1;
  /// Quarter turns (0..3) about the drawn +Y after the up axis is turned to it, so that the rest
  /// pose faces the front camera (facing_turns); 0 draws the world as the up rotation leaves it.
  std::uint8_t turns = 0;
  friend bool operator==(const UpAxis&, const UpAxis&) = default;
};

/// "+Y", "-Z", ... (the axis only, not up.turns).
std::string up_axis_name(UpAxis up);
/// ", turned 180° to face the camera" (90°, 270°) for a drawing with up.turns quarter turns, ""
/// for none: appended where a command says which up axis it drew with.
std::string facing_turn_note(UpAxis up);

/// p (world coordinates) in drawing coordinates: the proper rotation taking `up` to +Y, chosen
/// so that +Y-up is the identity and +Z-up maps (x, y, z) to (x, z, -y) (the front view of a
/// Z-up file then looks along +Y from -Y with +X to the right, as in Blender); then up.turns
/// quarter turns about +Y, each taking (x, y, z) to (z, y, -x).
Vec3 to_drawing(UpAxis up, const Vec3& p) noexcept;

/// The quarter turns about the drawn +Y that make the rest pose face the front camera (+Z in
/// drawing coordinates), for a skeleton drawn with `up` (its turns ignored). The figure faces
/// left x up, where left is the summed offset of the joints paired by name as left/right (as
/// in detect_up_axis) from their twins, in the rest pose; of the four quarter turns the one that
/// brings that direction closest to +Z, the smallest on a tie. 0 without left/right pairs.
/// kInvalidArgument when the skeleton fails check_skeleton or has no joints.
Result<std::uint8_t> facing_turns(const Skeleton& skeleton, UpAxis up);

/// How a motion is turned to face the front camera (motion_facing).
struct Facing {
  std::uint8_t turns = 0;          ///< quarter turns to draw with (UpAxis::turns)
  std::uint8_t rest_turns = 0;     ///< what the rest pose alone gives (facing_turns)
  bool from_motion = false;        ///< true: the frames decided; false: the rest pose did
  std::size_t frames_counted = 0;  ///< sampled frames whose limb roots lie apart horizontally
  double agreement = 0.0;          ///< length of the mean unit heading, 0 (all ways) .. 1 (one way)
};

/// Frames of a motion looked at by motion_facing (evenly spaced, the first and the last included).
inline constexpr std::size_t kFacingSampleFrames = 512;
/// Below this agreement the frames face every way (a figure turning round) and the rest pose decides.
inline constexpr double kFacingMinAgreement = 0.3;

/// The quarter turns about the drawn +Y that make the figure face the front camera while it
/// moves, not only in its rest pose (other/Boxing_Toes.bvh's rest pose faces the camera, but its
/// root is turned about 180° through the whole take). Each sampled frame faces left x up, left
/// being the summed offset from their right twins of the left joints that start a limb (a joint
/// named left with at most one named-left ancestor: hips and shoulders, not hands or feet,
/// which swing across); the unit horizontal facings of the frames are averaged and the quarter
/// turn bringing the mean closest to +Z wins, the smallest on a tie. When the mean is shorter
/// than kFacingMinAgreement, or no frame has such a pair, the rest pose decides (facing_turns).
/// up.turns is ignored. kInvalidArgument when the motion fails check_motion.
Result<Facing> motion_facing(const Motion& motion, UpAxis up);

/// The --up option: auto, y (+Y) or z (+Z).
enum class UpRequest : std::uint8_t { kAuto, kY, kZ };
/// "auto", "y", "z".
const char* up_request_name(UpRequest request) noexcept;
/// Inverse of up_request_name; nullopt for any other text.
std::optional<UpRequest> parse_up(std::string_view text) noexcept;

/// The up axis to draw with and why.
struct UpChoice {
  UpAxis up;
  bool automatic = false;  ///< chosen by detect_up_axis (--up auto)
  std::string reason;      ///< one line: the rule's evidence, e.g. "rest pose tallest along Z ..."
  std::string warning;     ///< non-empty when the rule could not decide and fell back to +Y
  std::string facing;      ///< what decided up.turns (resolve_up of a Motion), e.g. "the rest pose"
};

/// The up axis of a skeleton from its rest pose (no rotation, every joint at its parent plus its
/// OFFSET, position channels ignored), docs/conventions.md "Up
/// axis": (1) the lateral axis is the one along which joints paired by name as left/right
/// (Left/Right, L/R, l/r prefixes; _L/_R, _l/_r, .L/.R suffixes) lie farthest apart, summed over
/// the pairs (none without pairs); (2) up is the remaining axis along which the rest pose is
/// tallest, which must beat the next by kUpAxisMinRatio and be at least kUpMinShareOfWidest of
/// the widest extent (a figure lying flat is not decided by its feet); (3) the sign points from the root to
/// the first joint named *head* (any case), else to the farthest End Site of the body's centre line, which
/// must be at least kUpSignMinShare of the height away. When (2) fails the choice is +Y with a warning; when
/// (3) fails, the positive axis with a warning. kInvalidArgument when the skeleton fails
/// check_skeleton or has no joints.
Result<UpChoice> detect_up_axis(const Skeleton& skeleton);
inline constexpr double kUpAxisMinRatio = 1.5;
inline constexpr double kUpMinShareOfWidest = 0.5;
inline constexpr double kUpSignMinShare = 0.05;

/// The up axis for a request: +Y / +Z as asked, or detect_up_axis for kAuto; either way with
/// the facing_turns of the skeleton for that axis. Errors as detect_up_axis.
Result<UpChoice> resolve_up(const Skeleton& skeleton, UpRequest request);
/// The same with the turns of motion_facing: what `render` and `report` draw with. choice.facing
/// says which decided ("the motion's heading over 512 frames", "the rest pose"). Errors as
/// motion_facing; a motion without joints is well formed and gets +Y with a warning.
Result<UpChoice> resolve_up(const Motion& motion, UpRequest request);

}  // namespace keypose
