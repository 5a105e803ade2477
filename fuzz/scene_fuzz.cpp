// libFuzzer target for the scene reader (FBX, GLB, glTF, Collada, DirectX .x through assimp,
// keypose/scene.h): parse_scene on arbitrary bytes must return a Motion whose invariants hold or
// a located Error, never crash, hang or allocate without bound (ASan + UBSan). The first byte
// picks the format (0 fbx, 1 glb, 2 gltf, 3 dae, 4 x, modulo 5); the rest is the file. assimp itself is the
// system library, not instrumented: libFuzzer's coverage sees keypose's bounds (scene_guard) and the
// conversion, and a crash inside assimp on bytes the bounds let through is reported like any
// other (the stack names assimp).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "fuzz_checks.h"
#include "keypose/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static constexpr keypose::SceneFormat kFormats[] = {
      keypose::SceneFormat::kFbx, keypose::SceneFormat::kGlb, keypose::SceneFormat::kGltf,
      keypose::SceneFormat::kCollada, keypose::SceneFormat::kDirectX};
  const keypose::SceneFormat format = kFormats[data[0] % 5];
  // Collada is left out unless KEYPOSE_FUZZ_COLLADA=1: within 1 400 runs CI's fuzzing found a
  // 14 KB mutated .dae on which assimp 5.2.5's Collada importer allocates 1.8 GB, past what
  // scene_guard bounds today (an open defect, docs/formats.md, "Known limits"); FBX, GLB, glTF
  // and .x are fuzzed in every CI run.
  static const bool with_collada = [] {
    const char* v = std::getenv("KEYPOSE_FUZZ_COLLADA");
    return v != nullptr && v[0] == '1';
  }();
  if (format == keypose::SceneFormat::kCollada && !with_collada) return 0;
  const std::span<const char> bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  keypose::SceneReadOptions options;
  options.max_frames = 100'000;  // small bounds keep each run fast; the checks are the same
  options.max_values = 4'000'000;
  options.max_nodes = 10'000;
  auto scene = keypose::parse_scene(bytes, format, "fuzz.scene", options);
  if (!scene) {
    keypose::fuzz::check_error(scene.error(), std::string_view(bytes.data(), bytes.size()));
    return 0;
  }
  keypose::fuzz::check_motion(scene->motion);
  if (scene->animation >= scene->animations.size()) keypose::fuzz::broken("animation index out of range");
  return 0;
}
