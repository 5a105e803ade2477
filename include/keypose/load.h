#pragma once
// One entry point for every motion format keypose reads, chosen by the file's extension.

#include <filesystem>
#include <optional>
#include <string>

#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/scene.h"
#include "keypose/workspace.h"

namespace keypose {

/// Options for formats that need more than the file itself.
struct LoadOptions {
  /// ASF skeleton for an .amc file; empty: the subject's ASF beside it (02_01.amc → 02.asf).
  std::filesystem::path skeleton;
  /// Frame rate for formats that store none (AMC); nullopt: the format's default (120 fps CMU).
  /// In [1 / kMaxFrameTime, 1 / kMinFrameTime] (check_frame_rate, motion.h), else kInvalidArgument.
  std::optional<double> fps;
  /// For scene files (FBX, glTF, Collada): the animation to read, by name or index (empty: the first).
  std::string animation;
};

/// What was loaded, and from where.
struct LoadedMotion {
  Motion motion;
  std::filesystem::path skeleton_file;  ///< the ASF used, for AMC input; empty otherwise
  bool fps_defaulted = false;           ///< true when the frame rate is a default, not the file's
  /// The ASF's `:units length` for AMC input (1 unit = 1/length inch; keypose/units.h).
  std::optional<double> asf_length_unit;
  std::filesystem::path path;  ///< the file as given to load_motion ("-": standard input)
  /// Scene files (FBX, glTF, Collada): what read_scene says besides the motion (scene.h); the
  /// declared unit is a hint to detect_unit (UnitHints::file_cm_per_unit).
  std::optional<SceneMotion> scene;
};

/// Reads a .bvh, an .amc with its ASF, or a scene file (.fbx, .gltf, .glb, .dae, .x: read_scene,
/// scene.h; its motion moved into LoadedMotion::motion). Other extensions are kInvalidArgument. The path "-"
/// reads standard input (at most kStandardInputMaxBytes, io.h; file name "<stdin>" in messages):
/// a BVH when it starts with HIERARCHY, else an AMC when options.skeleton names its ASF.
Result<LoadedMotion> load_motion(const std::filesystem::path& path, const LoadOptions& options = {});
/// The same, with the buffers of reading (the file's text, a BVH's channel matrix) taken from
/// workspace's spares (workspace.h): a loop over many files then reuses one file's memory for the
/// next. The motion is the same to the bit; give its buffers back (Workspace::give_back) when done.
Result<LoadedMotion> load_motion(const std::filesystem::path& path, const LoadOptions& options,
                                 Workspace& workspace);

}  // namespace keypose
