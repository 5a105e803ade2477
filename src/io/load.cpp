#include "keypose/load.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <new>
#include <string>
#include <string_view>

#include <unistd.h>

#include "core/stage_storage.h"
#include "core/text.h"
#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/io.h"

namespace keypose {

namespace {
std::string lower_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// AMC needs its ASF: the one given, else the subject's skeleton beside it (02_01.amc -> 02.asf).
Result<LoadedMotion> load_amc(const std::filesystem::path& path, const LoadOptions& options) {
  std::error_code exists_ec;
  if (!std::filesystem::exists(path, exists_ec)) {
    return fail(ErrorCode::kIo, path.string(), 0, 0, "cannot open: no such file");
  }
  std::filesystem::path asf = options.skeleton;
  if (asf.empty()) {
    const auto candidates = asf_candidates_for(path);
    std::error_code ec;
    for (const auto& c : candidates) {
      if (std::filesystem::is_regular_file(c, ec)) {
        asf = c;
        break;
      }
    }
    if (asf.empty()) {
      std::string tried;
      for (const auto& c : candidates) tried += (tried.empty() ? "" : " or ") + c.string();
      return fail(ErrorCode::kIo, path.string(), 0, 0,
                  "no ASF skeleton given and none found beside it (looked for " + tried +
                      "); give its ASF file as the skeleton option");
    }
  }
  if (options.fps) {
    if (auto ok = check_frame_rate(*options.fps, "LoadOptions::fps"); !ok)
      return fail(ErrorCode::kInvalidArgument, path.string(), 0, 0, ok.error().message);
  }
  // read_asf_amc in its steps, to keep the ASF's length unit (keypose/units.h).
  auto skeleton = read_asf(asf);
  if (!skeleton) return std::unexpected(skeleton.error());
  auto amc = read_amc(path, *skeleton);
  if (!amc) return std::unexpected(amc.error());
  auto m = amc_to_motion(*skeleton, *amc, options.fps.value_or(kCmuAmcFps));
  if (!m) {
    Error e = m.error();
    e.file = path.string();
    return std::unexpected(std::move(e));
  }
  return LoadedMotion{std::move(*m), asf, !options.fps.has_value(), skeleton->length_unit, {}, std::nullopt};
}

// "-": standard input, read up to kStandardInputMaxBytes. A BVH says so in its first word; any
// other text is read as AMC when a skeleton is given (an AMC has no header to recognise it by).
Result<LoadedMotion> load_standard_input(const LoadOptions& options) {
  constexpr std::string_view kName = "<stdin>";
  auto text = read_text_stream(STDIN_FILENO, kName, kStandardInputMaxBytes);
  if (!text) return std::unexpected(text.error());
  const std::size_t first = text->find_first_not_of(" \t\r\n\f\v");
  const std::string_view head =
      first == std::string::npos ? std::string_view{} : std::string_view(*text).substr(first, 9);
  if (text::iequals(head, "HIERARCHY")) {
    auto m = parse_bvh(*text, kName);
    if (!m) return std::unexpected(m.error());
    return LoadedMotion{std::move(*m), {}, false, std::nullopt, {}, std::nullopt};
  }
  // Said in the terms of every caller: the skeleton option is --skeleton on the command line,
  // skeleton= in Python and LoadOptions::skeleton in C++.
  if (options.skeleton.empty() && first == std::string::npos) {
    return fail(
        ErrorCode::kSyntax, std::string(kName), 0, 0,
        "standard input is empty (no BVH, and no AMC with its ASF file given as the skeleton option)");
  }
  if (options.skeleton.empty()) {
    return fail(ErrorCode::kInvalidArgument, std::string(kName), 0, 0,
                "standard input is not BVH (it does not start with HIERARCHY); AMC on standard input needs "
                "its ASF file given as the skeleton option (there is no folder to look for one in)");
  }
  if (options.fps) {
    if (auto ok = check_frame_rate(*options.fps, "LoadOptions::fps"); !ok)
      return fail(ErrorCode::kInvalidArgument, std::string(kName), 0, 0, ok.error().message);
  }
  auto skeleton = read_asf(options.skeleton);
  if (!skeleton) return std::unexpected(skeleton.error());
  auto amc = parse_amc(*text, kName, *skeleton);
  if (!amc) return std::unexpected(amc.error());
  auto m = amc_to_motion(*skeleton, *amc, options.fps.value_or(kCmuAmcFps));
  if (!m) {
    Error e = m.error();
    e.file = std::string(kName);
    return std::unexpected(std::move(e));
  }
  return LoadedMotion{std::move(*m), options.skeleton, !options.fps.has_value(), skeleton->length_unit, {},
                      std::nullopt};
}

// A BVH file: read_bvh, with the text and the channel matrix in workspace's spares when given.
Result<Motion> load_bvh(const std::filesystem::path& path, Workspace* workspace) {
  if (workspace == nullptr) return read_bvh(path);
  const BvhReadOptions options;
  std::error_code ec;  // a file that cannot be sized is the reader's to report
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  const std::size_t room = ec || size > options.max_file_bytes ? 0 : static_cast<std::size_t>(size);
  auto text = detail::read_text_file_into(path, options.max_file_bytes, workspace->take_text(room));
  if (!text) return std::unexpected(text.error());
  auto m = detail::parse_bvh_with(*text, path.string(), options, workspace);
  workspace->give_back(std::move(*text));
  return m;
}

Result<LoadedMotion> load_by_extension(const std::filesystem::path& path, const LoadOptions& options,
                                       Workspace* workspace) {
  if (path == "-") return load_standard_input(options);
  const std::string ext = lower_extension(path);
  if (ext == ".bvh") {
    auto m = load_bvh(path, workspace);
    if (!m) return std::unexpected(m.error());
    return LoadedMotion{std::move(*m), {}, false, std::nullopt, {}, std::nullopt};
  }
  if (ext == ".amc") return load_amc(path, options);
  if (scene_format_of(path)) {
    SceneReadOptions scene_options;
    scene_options.fps = options.fps;
    scene_options.animation = options.animation;
    auto scene = read_scene(path, scene_options);
    if (!scene) return std::unexpected(scene.error());
    LoadedMotion loaded;
    loaded.motion = std::move(scene->motion);
    scene->motion = Motion{};
    loaded.fps_defaulted = false;
    loaded.scene = std::move(*scene);
    return loaded;
  }
  return fail(
      ErrorCode::kInvalidArgument, path.string(), 0, 0,
      "unknown file type (expected .bvh, .amc, .fbx, .gltf, .glb, .dae or .x, or - for standard input)");
}

Result<LoadedMotion> load_motion_with(const std::filesystem::path& path, const LoadOptions& options,
                                      Workspace* workspace) {
  try {
    auto loaded = load_by_extension(path, options, workspace);
    if (loaded) loaded->path = path;
    return loaded;
  } catch (const std::bad_alloc&) {
    // The readers turn their own allocation failures into errors; this catches the rest (the
    // Motion of an ASF/AMC pair is built after both files are read).
    return fail(ErrorCode::kLimit, path.string(), 0, 0, "out of memory loading the motion");
  }
}

}  // namespace

Result<LoadedMotion> load_motion(const std::filesystem::path& path, const LoadOptions& options) {
  return load_motion_with(path, options, nullptr);
}

Result<LoadedMotion> load_motion(const std::filesystem::path& path, const LoadOptions& options,
                                 Workspace& workspace) {
  return load_motion_with(path, options, &workspace);
}

}  // namespace keypose
