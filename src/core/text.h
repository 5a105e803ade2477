#pragma once
// Small text helpers shared by the core and the readers (src/core and src/io; header-only, so the
// fuzz build, which compiles those two folders alone, needs nothing more).

#include <cctype>
#include <cstddef>
#include <string_view>

namespace keypose::text {

/// True when a and b are equal ignoring letter case, byte by byte (std::tolower of each byte as
/// unsigned char; ASCII letters in the "C" locale the library runs in). Keywords of BVH, ASF and
/// AMC, and channel names, are matched this way.
inline bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  }
  return true;
}

}  // namespace keypose::text
