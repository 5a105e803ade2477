#pragma once
// Small text helpers shared by the core and the readers (src/core and src/io; header-only, so the
// fuzz build, which compiles those two folders alone, needs nothing more).

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <string>
#include <string_view>

namespace keypose::text {

/// True when a and b are equal ignoring letter case, byte by byte (std::tolower of each byte as
/// unsigned char; ASCII letters in the "C" locale the library runs in). Keywords of BVH, ASF and
/// AMC, and channel names, are matched this way.
inline bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

/// A token quoted for an error message: at most 40 characters, control bytes, '"' and '\\'
/// escaped as \xNN, so that a 100 MB line or binary garbage gives a short readable message.
inline std::string quote(std::string_view token) {
  std::string out = "\"";
  const std::size_t n = std::min<std::size_t>(token.size(), 40);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      out += static_cast<char>(c);
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  if (token.size() > n) out += "...";
  out += '"';
  return out;
}

/// Text made safe for a terminal and for one-line messages, kept whole: control bytes (newline,
/// escape, DEL, ...) written as \xNN, everything else (UTF-8 included) as it is; '\\' stays,
/// so that text already escaped by quote() is not escaped twice. File
/// names and joint names are printed through it, so that a name can neither split a message
/// over two lines nor send escape sequences to the terminal.
inline std::string escape_controls(std::string_view raw) {
  std::string out;
  out.reserve(raw.size());
  for (const char ch : raw) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace keypose::text
