// Text of the hand-written SVG and HTML: estimated widths of DejaVu Sans, wrapping to a width,
// XML escaping (keypose/svg_text.h).

#include "keypose/svg_text.h"

#include <fmt/format.h>

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/name_text.h"

namespace keypose {

namespace {

// Advance widths of DejaVu Sans in em (its hmtx table / 2048), for the characters the pictures
// print; others count as a wide lowercase letter.
double advance_em(char32_t c) {
  if (c >= '0' && c <= '9') return 0.637;
  if (c >= 'a' && c <= 'z') {
    static constexpr std::array<double, 26> kLower = {
        0.613, 0.635, 0.550, 0.635, 0.615, 0.352, 0.635, 0.634, 0.278, 0.278, 0.579, 0.278, 0.974,
        0.634, 0.612, 0.635, 0.635, 0.411, 0.521, 0.392, 0.634, 0.592, 0.818, 0.592, 0.592, 0.525};
    return kLower[static_cast<std::size_t>(c - 'a')];
  }
  if (c >= 'A' && c <= 'Z') {
    static constexpr std::array<double, 26> kUpper = {
        0.684, 0.686, 0.698, 0.770, 0.632, 0.575, 0.775, 0.752, 0.295, 0.295, 0.656, 0.557, 0.863,
        0.748, 0.787, 0.603, 0.787, 0.695, 0.635, 0.611, 0.732, 0.684, 0.989, 0.685, 0.611, 0.685};
    return kUpper[static_cast<std::size_t>(c - 'A')];
  }
  switch (c) {
    case ' ':
    case '.':
    case ',': return 0.318;
    case ':':
    case ';': return 0.337;
    case '(':
    case ')':
    case '[':
    case ']': return 0.390;
    case '-': return 0.361;
    case '/':
    case '\\': return 0.337;
    case '\'': return 0.275;
    case '"': return 0.460;
    case '_': return 0.500;
    case '=':
    case '+':
    case '<':
    case '>':
    case '~': return 0.838;
    case '%': return 0.950;
    case '&': return 0.780;
    case '#': return 0.838;
    case '*': return 0.500;
    case '!':
    case '|': return 0.400;
    case 0xB0: return 0.500;  // degree sign
    default: return 0.700;
  }
}

}  // namespace

double estimated_text_width_px(std::string_view text, double font_size_px, bool bold) {
  double em = 0.0;
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    char32_t c = b;
    std::size_t len = 1;
    if (b >= 0xF0) {
      len = 4;
    } else if (b >= 0xE0) {
      len = 3;
    } else if (b >= 0xC0) {
      len = 2;
      if (i + 1 < text.size())
        c = static_cast<char32_t>(((b & 0x1Fu) << 6) | (static_cast<unsigned char>(text[i + 1]) & 0x3Fu));
    }
    if (len > 1 && len != 2) c = 0xFFFF;  // outside the table: counted wide
    em += advance_em(c);
    i += len;
  }
  return em * font_size_px * (bold ? 1.10 : 1.0) * 1.05;
}

std::vector<std::string> wrap_text(std::string_view text, double font_size_px, double max_width_px,
                                   bool bold) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t space = text.find(' ', at);
    const std::string_view word =
        text.substr(at, space == std::string_view::npos ? std::string_view::npos : space - at);
    at = space == std::string_view::npos ? text.size() : space + 1;
    if (word.empty()) continue;
    const std::string candidate = line.empty() ? std::string(word) : line + " " + std::string(word);
    if (line.empty() || estimated_text_width_px(candidate, font_size_px, bold) <= max_width_px) {
      line = candidate;
    } else {
      lines.push_back(line);
      line = std::string(word);
    }
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

std::string xml_escape(std::string_view bytes) {
  // Names in titles and captions are bytes; SVG and HTML are UTF-8 text (name_text, the one rule).
  const std::string text = name_text(bytes);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default:
        // XML 1.0 has no form for the other control bytes (not even &#1;): a file or joint name
        // holding one would make the whole SVG or page malformed. Shown as \xNN, as in messages.
        if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == '\x7f') {
          out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
        } else {
          out += c;
        }
    }
  }
  return out;
}

}  // namespace keypose
