#pragma once
// PNG pictures of the SVGs, drawn by rsvg-convert. Part of keypose_render (keypose/render.h
// includes it).

#include <string>
#include <string_view>

#include "keypose/error.h"

namespace keypose {

/// The PNG of an SVG, drawn by rsvg-convert (librsvg2-bin), which reads and writes anonymous
/// in-memory files (no temporary in any folder). png_name is the file named in errors. kIo when
/// rsvg-convert is not on PATH (the message says which package provides it) or fails.
Result<std::string> png_from_svg(std::string_view svg, const std::string& png_name);

/// Renders an SVG file to a PNG file (png_from_svg, then write_file_atomic).
Result<void> svg_to_png(const std::string& svg_path, const std::string& png_path);

/// True when rsvg-convert can be run.
bool have_rsvg_convert();

}  // namespace keypose
