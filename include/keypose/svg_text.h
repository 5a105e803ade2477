#pragma once
// Text in the hand-written SVG and HTML: XML escaping, and the estimated width of a line of
// text, so that a layout wraps and sizes its titles and captions without clipping them. Part of
// keypose_render (keypose/render.h includes it).

#include <string>
#include <string_view>
#include <vector>

namespace keypose {

/// Estimated width in pixels of one line of text in DejaVu Sans (the first font the SVGs name,
/// and wider than the Arial and Helvetica after it) at font_size_px, from per-character advance
/// widths (bold: 10 % wider), rounded up by 5 %, so that a layout made with it does not clip.
/// UTF-8 aware (one advance per code point).
double estimated_text_width_px(std::string_view text, double font_size_px, bool bold = false);

/// text broken at spaces into lines whose estimated width is at most max_width_px; a word wider
/// than that stays whole on its own line (the caller widens the picture for it).
std::vector<std::string> wrap_text(std::string_view text, double font_size_px, double max_width_px,
                                   bool bold = false);
/// Escapes &, <, >, " and ' for XML text and attribute values; the control bytes XML 1.0 cannot hold
/// (all below 0x20 but tab, LF and CR) and DEL become the text \xNN, as in the CLI's messages.
/// The bytes are first made UTF-8 text by name_text (keypose/name_text.h), so a file or joint name
/// that is not UTF-8 still gives a well-formed SVG or page.
std::string xml_escape(std::string_view text);

}  // namespace keypose
