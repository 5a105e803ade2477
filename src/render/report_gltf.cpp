// report_gltf (keypose/report.h): the report's glTF download, the bytes of the glTF export.

#include <fmt/format.h>

#include <filesystem>

#include "keypose/gltf.h"
#include "keypose/gltf_export.h"
#include "keypose/report.h"

namespace keypose {

Result<ReportGltf> report_gltf(const Motion& analysed, std::span<const std::size_t> file_keys,
                               const ReconstructOptions& reconstruct, const GltfOptions& options,
                               std::string_view source_file) {
  ReportGltf out;
  if (auto refusal = gltf_form_refusal(reconstruct.interpolation)) {
    // Not an error: the page says why there is no file (the paper's interpolation is linear).
    out.note = fmt::format("No glTF download: {}.", *refusal);
    return out;
  }
  auto glb = gltf_bytes(analysed, file_keys, reconstruct, options, GltfContainer::kGlb);
  if (!glb) {
    Error e = glb.error();
    if (e.file.empty()) e.file = std::string(source_file);
    return std::unexpected(std::move(e));
  }
  out.glb = std::move(*glb);
  const char* interp = interpolation_name(reconstruct.interpolation);
  const std::string stem = std::filesystem::path(source_file).stem().string();
  out.file_name = fmt::format("{}.keys.{}.glb", stem.empty() || stem == "-" ? "motion" : stem, interp);
  out.note = fmt::format(
      "The {} keys at their file times with {} samplers ({} interpolation), the file that keypose's glTF "
      "export writes for the same run (docs/formats.md, glTF output): a glTF viewer plays the "
      "reconstructed figure of this player.",
      file_keys.size(), gltf_form(reconstruct.interpolation).sampler, interp);
  return out;
}

Result<ReportGltf> report_gltf(const Extraction& ex) {
  // As the glTF export of the same run: the user's unit, else detected; the up axis turned to +Y.
  auto exported = gltf_export(ex);
  if (!exported) return std::unexpected(exported.error());
  return report_gltf(ex.analysed, ex.file_keys(), ex.reconstruct, exported->options, ex.source_file);
}

}  // namespace keypose
