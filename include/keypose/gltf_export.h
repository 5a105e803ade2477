#pragma once
// How every caller exports glTF (extract --write-gltf, batch --gltf, convert, the report's download,
// Python's write_gltf): the run's unit and first frame, the skeleton turned so that its up axis
// (detect_up_axis, the rule `keypose render` draws with) is glTF's +Y, and the warnings where a
// known glTF client does not play what keypose measured (docs/formats.md, "glTF output").
// In keypose_render, beside the up detection.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "keypose/error.h"
#include "keypose/gltf.h"
#include "keypose/motion.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "keypose/render.h"

namespace keypose {

/// The options of one glTF export and what a user should be told about it.
struct GltfExport {
  GltfOptions options;  ///< unit_cm, first_frame and up_rotation set; include_original false
  UpChoice up;          ///< the skeleton's up axis (detect_up_axis), turned to glTF's +Y
  /// One line per known client that plays something else than what keypose measured, with the
  /// size measured over the shared data (gltf_client_warnings); the up rule's fallback warning.
  std::vector<std::string> warnings;
};

/// Where known glTF clients do not play `interpolation` as keypose measures it, between keys
/// (what they play at the keys is keypose's): slerp, Blender 3.4 blends quaternion components
/// linearly; cubic, Blender 3.4's importer drops the CUBICSPLINE tangents. Each line gives the
/// deviation measured by bench/blender_gltf_deviation.py over every shared data file. Empty for
/// linear (no glTF form) and when every frame is a key (nothing is played between keys).
std::vector<std::string> gltf_client_warnings(Interpolation interpolation, bool every_frame_a_key);

/// The export of `file_keys` (file frames) of `motion` (the analysed frames, whose row 0 is file
/// frame `first_frame`) with `interpolation`, at `unit_cm` centimetres per skeleton unit. Errors
/// as detect_up_axis (a skeleton that fails check_skeleton or has no joints).
Result<GltfExport> gltf_export(const Motion& motion, std::span<const std::size_t> file_keys,
                               Interpolation interpolation, double unit_cm, std::size_t first_frame);
/// The export of an extraction's keys: its analysed frames, keys, interpolation, unit and first frame.
Result<GltfExport> gltf_export(const Extraction& ex);

/// The GLB of an extraction's keys as `batch --gltf` writes it beside each result
/// (BatchJobOptions::glb): gltf_export(ex) played with its reconstruction options. Errors as
/// gltf_export and gltf_bytes (kLimit and the like for what glTF cannot hold, kIo never).
Result<std::string> extraction_glb(const Extraction& ex);

/// The record of an export, as `extract --json --write-gltf` writes it under "gltf": {"file",
/// "up" ("+Z"), "up_source" ("auto"), "up_reason", "up_rotation" ([x, y, z, w], the rotation of
/// node "keypose_up"; [0, 0, 0, 1] when none was written), "warnings": [...]}, one line.
std::string gltf_export_json(const GltfExport& exported, const std::string& file);

}  // namespace keypose
