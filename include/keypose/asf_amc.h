#pragma once
// Acclaim ASF (skeleton) and AMC (motion) reader, CMU's own motion-capture format, and its mapping
// into the BVH-like Motion model. What is accepted, rejected and how the mapping works is written
// in docs/formats.md ("ASF/AMC"); every rejection is an Error with a code and a 1-based line and
// column.
//
// Reading is two steps: parse_asf/parse_amc keep the files' own data (angles as written, bones with
// their axis and dof), and amc_to_motion turns it into a Motion whose forward kinematics
// (kinematics.h) gives the same world positions as the Acclaim definitions.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// CMU captures at 120 frames per second; AMC files store no rate, so this is the default.
inline constexpr double kCmuAmcFps = 120.0;

/// Limits that keep hostile input from exhausting memory or time.
struct AsfReadOptions {
  std::size_t max_bones = 4096;                        ///< more bones are kLimit (CMU: 30)
  std::size_t max_file_bytes = std::size_t{64} << 20;  ///< larger ASF files are kLimit (64 MiB)
  std::size_t max_name_bytes = 1024;  ///< longer bone names and `:name`s are kLimit (CMU: < 16)
};

/// An angle triple's composition order, as the axis letters in the file ("XYZ"): the first
/// listed rotation is applied first (about fixed axes), so "XYZ" means R = Rz * Ry * Rx.
using AxisOrder = std::array<int, 3>;  ///< axis indices 0 (x), 1 (y), 2 (z)

/// One ASF bone (a `begin ... end` block of :bonedata).
struct AsfBone {
  std::string name;
  int parent = -1;      ///< index into AsfSkeleton::bones; -1 means the bone hangs from the root
  Vec3 direction;       ///< unit direction of the bone at rest, world frame (normalized on reading)
  double length = 0.0;  ///< skeleton units, as written (see AsfSkeleton::length_unit)
  std::array<double, 3> axis_deg{};  ///< `axis` angles in degrees, in the order of axis_order
  AxisOrder axis_order{0, 1, 2};     ///< order of the `axis` angles ("XYZ")
  /// Rotation degrees of freedom in file order, as axis indices (rx = 0, ry = 1, rz = 2); the
  /// AMC values of the bone come in this order. Empty for a bone without dof.
  std::vector<int> dofs;
  /// `limits` per dof in degrees (lower, upper); may be infinite. Empty if the file gives none.
  std::vector<std::array<double, 2>> limits;
  std::uint32_t line = 0;  ///< line of the bone's `begin`, for messages
};

/// An ASF skeleton. Bones are stored parent before child in depth-first :hierarchy order
/// (children in the order the hierarchy lists them), so they map one to one onto Motion joints.
struct AsfSkeleton {
  std::string name;        ///< `:name`, empty if absent
  double mass_unit = 1.0;  ///< `:units mass`
  /// `:units length`: lengths and positions are in units of 1/length_unit inch (CMU: 0.45,
  /// kCmuAsfLengthUnit, so one unit is kCmuUnitCm, keypose/cmu_unit.h). Values are kept as written, not
  /// rescaled.
  double length_unit = 1.0;
  bool angles_in_degrees = true;  ///< `:units angle deg|rad`; stored angles here are degrees
  /// `:root order`: the AMC root values in file order, 0..2 = TX TY TZ, 3..5 = RX RY RZ.
  std::vector<int> root_order{0, 1, 2, 3, 4, 5};
  AxisOrder root_axis_order{0, 1, 2};            ///< `:root axis`, order of orientation and root rotation
  Vec3 root_position;                            ///< `:root position`, skeleton units
  std::array<double, 3> root_orientation_deg{};  ///< `:root orientation`, degrees
  std::vector<AsfBone> bones;
  std::vector<Error> warnings;  ///< accepted but worth knowing (unknown sections or keys), located

  /// Index of the bone with exactly this name, or nullopt ("root" is not a bone).
  [[nodiscard]] std::optional<std::size_t> find(std::string_view name) const noexcept;
  /// Number of AMC values on one frame: the root's plus every bone's dof.
  [[nodiscard]] std::size_t amc_width() const noexcept;
};

/// Parses ASF text. file_name is only used in error messages.
Result<AsfSkeleton> parse_asf(std::string_view text, std::string_view file_name,
                              const AsfReadOptions& options = {});
/// Reads and parses an ASF file.
Result<AsfSkeleton> read_asf(const std::filesystem::path& path, const AsfReadOptions& options = {});

/// Limits for reading AMC.
struct AmcReadOptions {
  std::size_t max_frames = 10'000'000;                ///< more frames are kLimit (23 h at 120 fps)
  std::size_t max_file_bytes = std::size_t{4} << 30;  ///< larger files are kLimit (4 GiB)
};

/// AMC motion as written: per frame, the root's values in `:root order`, then each bone's dof
/// values in the bone order of the skeleton it was read against (not the order of the lines).
struct AmcMotion {
  std::size_t frames = 0;
  std::size_t width = 0;          ///< values per frame, AsfSkeleton::amc_width()
  std::uint64_t first_frame = 1;  ///< number of the first frame in the file (CMU: 1)
  bool angles_in_degrees = true;  ///< `:DEGREES` / `:RADIANS`; the ASF's unit if neither
  std::vector<double> values;     ///< frames * width, angles in the file's unit
  std::vector<Error> warnings;    ///< accepted but worth knowing, located
};

/// Parses AMC text against its skeleton. Every frame must give each bone with dof exactly once,
/// frames numbered consecutively. file_name is only used in error messages.
Result<AmcMotion> parse_amc(std::string_view text, std::string_view file_name, const AsfSkeleton& skeleton,
                            const AmcReadOptions& options = {});
/// Reads and parses an AMC file.
Result<AmcMotion> read_amc(const std::filesystem::path& path, const AsfSkeleton& skeleton,
                           const AmcReadOptions& options = {});

/// The Motion of an ASF/AMC pair (docs/formats.md, "ASF/AMC"): joint 0 is "root" with channels
/// Xposition Yposition Zposition Zrotation Yrotation Xrotation, then one joint per bone (ASF name,
/// bone order), offset = the parent bone's direction * length, channels Zrotation Yrotation
/// Xrotation; leaf bones get an End Site at their own direction * length. Rotation values are the
/// bone's local rotation C * M * C^-1 (C from `axis`, M from the dof values) as Z-Y-X Euler angles
/// in degrees, kept continuous from frame to frame; where C is the identity and the dof are in
/// x, y, z order they are the AMC values themselves. kInvalidArgument unless fps is finite and > 0.
Result<Motion> amc_to_motion(const AsfSkeleton& skeleton, const AmcMotion& amc, double fps = kCmuAmcFps);

/// Reads an ASF and an AMC and builds their Motion (fps as in amc_to_motion).
Result<Motion> read_asf_amc(const std::filesystem::path& asf_path, const std::filesystem::path& amc_path,
                            double fps = kCmuAmcFps);

/// The ASF files to try for an AMC when none is given, best first: the subject's skeleton beside
/// it ("dir/02_01.amc" -> "dir/02.asf"), then the same stem ("dir/walk.amc" -> "dir/walk.asf").
std::vector<std::filesystem::path> asf_candidates_for(const std::filesystem::path& amc_path);

}  // namespace keypose
