// gltf_export (keypose/gltf_export.h): the options every glTF export is written with.

#include "keypose/gltf_export.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

namespace keypose {

namespace {

// Measured by bench/blender_gltf_deviation.py over the 42 motions of the shared data, 10 % of
// the frames as keys (docs/formats.md, glTF output): per file, the largest distance of a joint in
// Blender 3.4 from keypose's rebuilt frame between keys; the range over the files.
#define KEYPOSE_BLENDER_SLERP_MM "0.001-46.7"
#define KEYPOSE_BLENDER_CUBIC_MM "0.08-887"

// The rotation of to_drawing without facing turns (up to +Y, a proper rotation) as a quaternion:
// its matrix's columns are the images of the world axes.
Quat up_to_y_rotation(UpAxis up) {
  up.turns = 0;
  const Vec3 ex = to_drawing(up, {1, 0, 0});
  const Vec3 ey = to_drawing(up, {0, 1, 0});
  const Vec3 ez = to_drawing(up, {0, 0, 1});
  Mat3 m;
  m.m = {ex.x, ey.x, ez.x, ex.y, ey.y, ez.y, ex.z, ey.z, ez.z};
  Quat q = to_quat(m);
  if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};
  return q;
}

}  // namespace

std::vector<std::string> gltf_client_warnings(Interpolation interpolation, bool every_frame_a_key) {
  if (every_frame_a_key) return {};
  switch (interpolation) {
    case Interpolation::kSlerp:
      return {
          "Blender 3.4 blends quaternion components linearly between keys instead of slerping them: its "
          "in-betweens differ from what keypose measured, by " KEYPOSE_BLENDER_SLERP_MM
          " mm per file on the shared data (docs/formats.md, glTF output)"};
    case Interpolation::kCubic:
      return {
          "Blender 3.4's glTF importer drops the CUBICSPLINE tangents (automatic Bezier handles instead): "
          "between keys it plays another motion than the one keypose measured, off by " KEYPOSE_BLENDER_CUBIC_MM
          " mm per file on the shared data; use --interp slerp for Blender (docs/formats.md, glTF output)"};
    case Interpolation::kLinear:  // no glTF form: refused before export (gltf_bytes)
    case Interpolation::kNlerp: return {};
  }
  return {};
}

Result<GltfExport> gltf_export(const Motion& motion, std::span<const std::size_t> file_keys,
                               Interpolation interpolation, double unit_cm, std::size_t first_frame) {
  auto up = detect_up_axis(motion.skeleton);
  if (!up) return std::unexpected(up.error());
  GltfExport out;
  out.up = std::move(*up);
  out.options.unit_cm = unit_cm;
  out.options.first_frame = first_frame;
  out.options.up_rotation = up_to_y_rotation(out.up.up);
  out.warnings = gltf_client_warnings(interpolation, file_keys.size() >= motion.frames);
  if (!out.up.warning.empty()) out.warnings.push_back(out.up.warning);
  return out;
}

Result<GltfExport> gltf_export(const Extraction& ex) {
  return gltf_export(ex.analysed, ex.file_keys(), ex.reconstruct.interpolation, ex.unit.cm_per_unit,
                     ex.first_frame);
}

Result<std::string> extraction_glb(const Extraction& ex) {
  auto exported = gltf_export(ex);
  if (!exported) return std::unexpected(exported.error());
  return gltf_bytes(ex.analysed, ex.file_keys(), ex.reconstruct, exported->options, GltfContainer::kGlb);
}

std::string gltf_export_json(const GltfExport& exported, const std::string& file) {
  const Quat& q = exported.options.up_rotation;
  nlohmann::ordered_json j;
  j["file"] = file;
  j["up"] = up_axis_name(exported.up.up);
  j["up_source"] = exported.up.automatic ? "auto" : "requested";
  j["up_reason"] = exported.up.reason;
  j["up_rotation"] = {q.x, q.y, q.z, q.w};
  j["warnings"] = exported.warnings;
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace keypose
