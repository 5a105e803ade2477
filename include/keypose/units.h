#pragma once
// Which length a skeleton unit is: centimetres per unit of a motion, chosen from what the file is
// (docs/conventions.md, "Units"). Position errors are reported in centimetres; the CMU factor
// (1/0.45 inch) is right for the CMU skeletons only, so every other figure needs its own unit.
//
// The rule, first match wins (a unit the user gives wins over all):
//  1. ASF/AMC input: the ASF's `:units length` (1 unit = 1 / length inch); a scene file: the
//     unit it declares, when that makes the figure a plausible person;
//  2. the joint set (names and hierarchy) of a known CMU conversion: the cgspeed MotionBuilder-
//     and 3ds Max-friendly BVH and amc2bvh (CMU units, kCmuUnitCm) or the cgspeed
//     Daz-friendly BVH (a fixed Daz figure in centimetres), when the figure's height in that
//     unit is a plausible person's (else the file was rescaled and rule 3 decides);
//  3. the figure's height (figure_height): the unit that brings it closest to
//     kReferenceHeightCm, among millimetres, centimetres, inches, CMU units and metres;
//  4. nothing measurable: the CMU unit, as before this stage existed, with a warning.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "keypose/cmu_unit.h"
#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/position_error.h"

namespace keypose {

/// Why a unit was chosen.
enum class UnitSource : std::uint8_t {
  kCmuStructure,  ///< "cmu-structure": the joint set of a known CMU conversion
  kAsfUnits,      ///< "asf-units": the ASF's `:units length`
  kRestHeight,    ///< "rest-height": the figure's height (rest pose, else posed frames)
  kUser,          ///< "user": given by the caller (--unit-cm)
  kDefault,       ///< "default": nothing to go by; the CMU unit
  kFileUnit,      ///< "file-unit": the unit a scene file declares (FBX UnitScaleFactor, glTF metres)
};
/// "cmu-structure", "asf-units", "rest-height", "user", "default", "file-unit".
const char* unit_source_name(UnitSource source) noexcept;

/// Thresholds of the unit choice.
struct UnitOptions {
  /// A figure whose height (figure_height) lies in [min, max] cm is a plausible person. A person
  /// is about 140 - 210 cm tall; the measure runs short of the body height (the head's End Site
  /// lies below the crown, the CMU rest pose spreads the legs by about 20 degrees: cmu-variants/
  /// max/94_01.bvh measures 128 cm), hence the wider band.
  double min_height_cm = 120.0;
  double max_height_cm = 220.0;
  /// Frames posed to measure a figure whose rest pose does not stand (evenly spaced, first and
  /// last included); the median of the upright ones is the height.
  std::size_t posed_frames = 31;
};

/// The centimetre figure the height rule aims at (log scale): a person.
inline constexpr double kReferenceHeightCm = 165.0;

/// Which known CMU conversion a skeleton's joint set is.
enum class CmuSkeleton : std::uint8_t {
  kNone,
  kMotionBuilder,  ///< cgspeed MotionBuilder-friendly BVH (Hips, LHipJoint, LeftUpLeg, ...)
  kMax,            ///< cgspeed 3ds Max-friendly BVH (Hips, LHipJoint, LeftHip, ...)
  kAmc,            ///< the CMU ASF bone names: amc2bvh output (root "hip") or ASF/AMC ("root")
  kDaz,            ///< cgspeed Daz-friendly BVH (hip, abdomen, chest, ...), centimetres
};
/// "MotionBuilder-friendly", "3ds Max-friendly", "CMU ASF bones", "Daz-friendly", "none".
const char* cmu_skeleton_name(CmuSkeleton kind) noexcept;

/// The known CMU conversion whose joint set this is: the same joint count, the same parent of
/// every joint, and the same names in order (ASCII case ignored); kNone otherwise.
CmuSkeleton cmu_skeleton(const Skeleton& skeleton) noexcept;

/// A figure's height in skeleton units.
struct FigureHeight {
  double units = 0.0;           ///< 0: not measurable
  int up_axis = 1;              ///< 0 x, 1 y, 2 z: the axis it was measured along
  int up_sign = 1;              ///< +1 or -1
  bool from_rest = true;        ///< measured on the rest pose; false: the median of posed frames
  std::size_t frames_used = 0;  ///< posed frames that stood upright (from_rest false)
  std::string note;             ///< how it was measured, one line
};

/// The height of the figure standing upright: along the up axis, from the top of the head (the
/// highest point of the first joint named *head*, any case, and everything below it in the
/// hierarchy, End Sites included) down to the lowest point of the figure (its feet). The up axis
/// is the world axis along which the head lies farthest from the pelvis (the first joint with two
/// or more children down the single-child chain from the root); the pose stands when that axis
/// carries at least half of the head's distance from the pelvis and the lowest point lies below
/// the pelvis by at least half the head's height above it. Measured on the rest pose (every
/// joint at its parent plus its OFFSET, no rotation, position channels ignored) when it stands,
/// else the median over the posed frames that stand (skeletons whose OFFSETs are in the bones'
/// local frames, as the Bandai files', have a rest pose that does not stand). Without a head
/// joint: +Y and the whole figure's extent, rest pose only. kInvalidArgument when the motion
/// fails check_motion.
Result<FigureHeight> figure_height(const Motion& motion, const UnitOptions& options = {});

/// What the caller knows beyond the motion.
struct UnitHints {
  std::optional<double> asf_length_unit;   ///< the ASF's `:units length`, for ASF/AMC input
  std::optional<double> user_cm_per_unit;  ///< a unit given by the user (wins over the rule)
  /// The unit a scene file declares (SceneMotion::declared_cm_per_unit) and where it comes from.
  /// Used after the ASF's when it makes the figure a plausible person; otherwise the rule goes
  /// on (a Blender export of a CMU BVH declares metres for CMU units) and the reason says so.
  std::optional<double> file_cm_per_unit;
  std::string file_unit_note;
};

/// The chosen unit and why.
struct UnitChoice {
  double cm_per_unit = kCmuUnitCm;
  UnitSource source = UnitSource::kDefault;
  std::string unit_name;         ///< "CMU unit (1/0.45 inch)", "centimetre", "inch", ... or "user"
  std::string reason;            ///< one line: the evidence
  double rest_height_cm = 0;     ///< the figure's height (figure_height) in cm; 0: not measurable
  bool plausible_human = false;  ///< rest_height_cm within the options' band
  std::string warning;           ///< non-empty exactly when !plausible_human
};

/// The unit of a motion by the rule at the top of this file. kInvalidArgument when the motion
/// fails check_motion; a bad user unit (<= 0 or not finite) is the caller's to refuse: here it is
/// ignored with a warning.
Result<UnitChoice> detect_unit(const Motion& motion, const UnitHints& hints = {},
                               const UnitOptions& options = {});

/// "1 unit = 5.644 cm (source: cmu-structure, CMU unit (1/0.45 inch): ...)": the line the
/// commands print.
std::string unit_line(const UnitChoice& unit);

struct LoadedMotion;  // keypose/load.h

/// The hints a loaded file gives to detect_unit: the ASF's `:units length` of an ASF/AMC pair and
/// the unit a scene file declares (LoadedMotion::scene), each where given leaves it unset. The
/// one place a file's hints are taken: extract_keys and compare_selectors of a LoadedMotion,
/// resolve_unit, and the Python package's Motion (read keeps them for extract and compare).
UnitHints unit_hints(const LoadedMotion& loaded, UnitHints given = {});

/// The unit of a loaded file: user_cm_per_unit when given, else detect_unit with the file's
/// hints (unit_hints). The one rule every command and the Python package use.
/// Errors as detect_unit.
Result<UnitChoice> resolve_unit(const LoadedMotion& loaded,
                                std::optional<double> user_cm_per_unit = std::nullopt);

}  // namespace keypose
