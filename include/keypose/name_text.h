#pragma once
// Names are bytes: a BVH joint name, an ASF bone name and a file name on Linux are whatever bytes
// the file or the folder holds. JSON, CSV, SVG, HTML and glTF hold text, which must be valid
// UTF-8 (nlohmann::json refuses anything else, and so do the glTF validator and browsers). Every
// writer of those formats turns a name into text here, so that one rule holds everywhere
// (docs/formats.md, "Names"); the BVH writer, whose names are bytes too, keeps them as they are.

#include <string>
#include <string_view>

namespace keypose {

/// True when bytes is valid UTF-8 (RFC 3629: shortest forms only, no surrogates U+D800–U+DFFF,
/// nothing above U+10FFFF). ASCII, control bytes included, is valid.
bool is_valid_utf8(std::string_view bytes) noexcept;

/// The text of a name, valid UTF-8 whatever the bytes: every valid UTF-8 sequence is kept as it
/// is; every other byte (0x80–0xFF, one at a time, wherever an invalid sequence starts) is read as
/// the Latin-1 (ISO 8859-1) character of that code, U+0080–U+00FF, and written as its two UTF-8
/// bytes: "Bewegung_\xe4" becomes "Bewegung_ä" (C3 A4), as a file named on an old Latin-1 system
/// was meant. Nothing is dropped, so two names that differ in their bytes differ in their text,
/// except a Latin-1 name and the UTF-8 spelling of the same characters. Control bytes stay: each
/// format escapes them its own way. Valid text is returned unchanged, so converting twice is
/// converting once.
std::string name_text(std::string_view bytes);

}  // namespace keypose
