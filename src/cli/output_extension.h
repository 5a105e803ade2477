#pragma once
// One check of an output file's extension for the commands that write pictures and pages
// (render: .svg or .png, --png: .png; report: .html or .htm), so that a wrong name is the same
// usage error everywhere instead of, say, SVG text in a file named x.png.

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

namespace keypose::cli {

/// The extension of path, lower case, with its dot (".svg"); "" without one.
inline std::string lower_extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// The usage-error message when path's extension (any case) is none of `allowed`, e.g.
/// "-o x.txt: the output must end in .svg or .png"; nullopt when it is one of them.
inline std::optional<std::string> wrong_extension(std::string_view option, const std::string& path,
                                                  std::initializer_list<std::string_view> allowed) {
  const std::string ext = lower_extension_of(path);
  std::string list;
  std::size_t i = 0;
  for (std::string_view a : allowed) {
    if (ext == a) return std::nullopt;
    list += i == 0 ? "" : (i + 1 == allowed.size() ? " or " : ", ");
    list += a;
    ++i;
  }
  return fmt::format("{} {}: the file name must end in {}", option, path, list);
}

}  // namespace keypose::cli
