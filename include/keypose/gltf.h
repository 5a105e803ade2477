#pragma once
// glTF 2.0 export: the skeleton as a node hierarchy with a skinned box per bone, and the key
// frames as an animation at their original times, interpolated the way keypose rebuilds them
// (docs/formats.md, "glTF output").

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "keypose/cmu_unit.h"
#include "keypose/error.h"
#include "keypose/kinematics.h"
#include "keypose/motion.h"
#include "keypose/reconstruct.h"

namespace keypose {

/// The two containers of glTF 2.0.
enum class GltfContainer : unsigned char {
  kGlb,   ///< binary .glb: JSON chunk + BIN chunk
  kGltf,  ///< .gltf JSON with the buffer embedded as a base64 data URI
};

struct GltfOptions {
  /// Centimetres per skeleton unit (default the CMU unit, kCmuUnitCm). glTF is in metres.
  double unit_cm = kCmuUnitCm;
  /// File frame of the motion's row 0 (1 when a T-pose frame 0 was skipped): a key at file frame
  /// f plays at t = f x frame_time seconds, so t = 0 is the file's frame 0.
  std::size_t first_frame = 0;
  /// Also write the motion itself, every frame a key (LINEAR), as a second animation "original".
  bool include_original = false;
  /// Name of the key animation.
  std::string animation_name = "keys";
  /// The rotation that turns the skeleton's up axis to glTF's +Y, written as the rotation of a node
  /// "keypose_up" above the root joints (the joints' own rotations stay those of the file); the
  /// identity writes no such node. gltf_export (gltf_export.h) sets it from the up axis that
  /// `keypose render` detects.
  Quat up_rotation{};
};

/// Whether glTF 2.0 has a sampler that plays an interpolation as reconstruct() rebuilds it: the
/// one rule behind gltf_bytes, the CLI's --write-gltf and batch --gltf checks, the report's
/// download and Python's write_gltf.
struct GltfForm {
  std::string_view sampler;   ///< the sampler that plays it ("LINEAR", "CUBICSPLINE"); empty: none
  std::string_view why_none;  ///< empty when there is a sampler; else why none plays it
};

/// slerp: LINEAR (glTF slerps rotations, lerps translations); cubic: CUBICSPLINE (with the tangents
/// reconstruct() uses); linear (Euler angles lerped) and nlerp (quaternion components blended):
/// none.
GltfForm gltf_form(Interpolation interpolation) noexcept;

/// The refusal of a glTF export with `interpolation`, nullopt when it has a form: one text for
/// every front-end, naming the interpolations that have one, each written as `setting` followed by
/// its name ("" names the values alone; the CLI gives "--interp "): "glTF has no form for linear
/// interpolation (Euler angles lerped per channel: no glTF sampler plays that): choose slerp
/// (LINEAR samplers) or cubic (CUBICSPLINE samplers), so that the error reported is the error of
/// what plays".
std::optional<std::string> gltf_form_refusal(Interpolation interpolation, std::string_view setting = "");

/// The glTF of motion with the keys `file_keys` (file frames, sorted, unique, the first and the
/// last analysed frame among them, as reconstruct() needs) interpolated as `reconstruct` says:
/// slerp writes LINEAR samplers, cubic CUBICSPLINE samplers with the tangents reconstruct() uses.
/// kInvalidArgument for an interpolation without a glTF form (gltf_form_refusal: linear, nlerp),
/// a unit that is not positive and finite, keys outside the motion or unsorted,
/// a motion without frames or a frame time that is not positive.
Result<std::string> gltf_bytes(const Motion& motion, std::span<const std::size_t> file_keys,
                               const ReconstructOptions& reconstruct, const GltfOptions& options,
                               GltfContainer container);

/// The container a path names: .glb or .gltf (any case); kInvalidArgument for anything else.
Result<GltfContainer> gltf_container_for(const std::filesystem::path& path);

/// gltf_bytes in the container the extension names, written atomically (write_file_atomic: a
/// failed write leaves no file). kIo when it cannot be written.
Result<void> write_gltf(const Motion& motion, std::span<const std::size_t> file_keys,
                        const ReconstructOptions& reconstruct, const GltfOptions& options,
                        const std::filesystem::path& path);

}  // namespace keypose
