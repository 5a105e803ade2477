#include "keypose/load.h"

#include <algorithm>
#include <cctype>

#include "keypose/bvh.h"

namespace keypose {

namespace {
std::string lower_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}
}  // namespace

Result<LoadedMotion> load_motion(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string ext = lower_extension(path);
  if (ext == ".bvh") {
    auto m = read_bvh(path);
    if (!m) return std::unexpected(m.error());
    return LoadedMotion{std::move(*m), {}, false};
  }
  (void)options;
  return fail(ErrorCode::kInvalidArgument, path.string(), 0, 0,
              "unknown file type (expected .bvh)");
}

}  // namespace keypose
