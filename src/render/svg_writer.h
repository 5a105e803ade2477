#pragma once
// The pieces every hand-written SVG of keypose_render starts from: the font, coordinates as
// compact text, the opening <svg> element with its white background. Shared by the key strip
// (key_strip.cpp) and the plots (plots.cpp). Internal to keypose_render.

#include <fmt/format.h>

#include <cmath>
#include <string>

namespace keypose::detail {

inline constexpr const char* kSvgFont = "DejaVu Sans, Arial, Helvetica, sans-serif";

/// Coordinates with two decimals, trailing zeros dropped: enough for pixels, compact text.
inline std::string svg_number(double v) {
  if (!std::isfinite(v)) v = 0.0;
  std::string s = fmt::format("{:.2f}", v);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

/// The <svg> element of a picture width x height pixels, with a white background rectangle.
inline std::string svg_open(double width, double height) {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"{2}\">\n<rect class=\"background\" x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" "
      "fill=\"#ffffff\"/>\n",
      svg_number(width), svg_number(height), kSvgFont);
}

}  // namespace keypose::detail
