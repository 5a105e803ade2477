#pragma once
// Skeletal animation from 3D scene files: FBX (.fbx), glTF 2.0 (.gltf, .glb), Collada (.dae) and
// DirectX (.x, text only),
// read with assimp (Debian libassimp-dev 5.2.5) and turned into keypose's Motion: the skeleton
// from the node hierarchy, the animation sampled on one frame grid, rotations as ZYX Euler
// channels (docs/formats.md, "FBX, glTF and Collada"). Nothing after loading knows the format.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// The scene formats, by extension (ASCII case ignored).
enum class SceneFormat : std::uint8_t { kFbx, kGltf, kGlb, kCollada, kDirectX };
/// "fbx", "gltf", "glb", "dae", "x".
const char* scene_format_name(SceneFormat format) noexcept;
/// The format of a path's extension (.fbx, .gltf, .glb, .dae, .x), or nullopt.
std::optional<SceneFormat> scene_format_of(const std::filesystem::path& path) noexcept;

/// What the reader bounds before it hands a file to assimp (which is not hardened against hostile
/// input), and how it samples.
struct SceneReadOptions {
  /// Frames per second of the grid; nullopt: the file's frame rate (FBX), else the spacing of
  /// its key times (glTF, Collada).
  std::optional<double> fps;
  /// The animation to read: empty for the first, a decimal index from 0, or a name (exact).
  std::string animation;
  /// Largest file (and, for .gltf, largest external buffer) read, bytes.
  std::size_t max_bytes = std::size_t{512} << 20;
  /// Most frames sampled, and most frames x channels values.
  std::size_t max_frames = 10'000'000;
  std::size_t max_values = std::size_t{1} << 28;
  /// Most nodes of the hierarchy, and its deepest nesting (FBX records, glTF JSON and nodes).
  std::size_t max_nodes = 100'000;
  std::size_t max_depth = 256;
};

/// One animation of a scene.
struct SceneAnimation {
  std::string name;
  double duration_s = 0.0;   ///< from its first key to its last, seconds
  std::size_t channels = 0;  ///< nodes it animates
  std::size_t max_keys = 0;  ///< keys of its longest channel
};

/// A motion read from a scene, and what the file said about it.
struct SceneMotion {
  Motion motion;
  SceneFormat format = SceneFormat::kFbx;
  std::vector<SceneAnimation> animations;  ///< every animation of the file, in file order
  std::size_t animation = 0;               ///< the one read (index into animations)
  bool fps_from_file = false;  ///< the file states its frame rate (FBX); else from key times or the option
  /// Centimetres per skeleton unit as the file declares them (FBX UnitScaleFactor, glTF metres,
  /// times the uniform scale of the nodes above the skeleton), and how they were found; 0 for a
  /// DirectX .x file, which states no unit.
  double declared_cm_per_unit = 1.0;
  std::string declared_unit_note;
  /// The file's up axis ("+Y", "+Z", ...; FBX UpAxis, glTF +Y), recorded only: keypose keeps
  /// the file's axes, as for BVH.
  std::string declared_up;
};

/// The reader's one rule for whether a joint's translation moves over a take (docs/formats.md,
/// "Channels"): whether some frame's translation differs from the first frame's by more than
/// 1e-5 x (1 + |first|) units in some component. Float keys jitter by about 1e-6 of their size
/// (Blender bakes translation keys on every bone), so a translation that moves less is still, and
/// the joint keeps it as its OFFSET without position channels. `per_frame`: the joint's translation
/// from its parent at every frame, in time order; fewer than two frames never move. A comparison
/// with a non-finite value is false (the reader refuses non-finite transforms on its own).
/// The Blender add-on decides its bones' position channels with this, through Python's
/// keypose.translation_moves.
bool translation_moves(std::span<const Vec3> per_frame) noexcept;

/// Reads a scene file (format from the extension). Located errors (file; byte offset where the
/// format has one) for damaged, truncated or hostile input and for a file without skeletal
/// animation; kLimit past options' bounds; kInvalidArgument for a bad option (fps <= 0, an
/// animation that does not exist: the message lists them).
Result<SceneMotion> read_scene(const std::filesystem::path& path, const SceneReadOptions& options = {});

/// The same from bytes in memory (name for messages); a .gltf's external buffers are not
/// resolved (data: URIs are).
Result<SceneMotion> parse_scene(std::span<const char> bytes, SceneFormat format, std::string_view name,
                                const SceneReadOptions& options = {});

}  // namespace keypose
