// Reading a Blender FBX export against assimp's own load of the same file (issue 28's target:
// keypose's read at most 1.2 x assimp's, i.e. the conversion on top of assimp within 20 %).
// The file is made at bench time: Blender 3.4 (`blender -b`, tests/blender/export_scene.py)
// exports ../shared/data/cmu/01_06.bvh as FBX without key simplification; KEYPOSE_BENCH_FBX
// names another file instead. BM_AssimpLoad is what `assimp info` pays to load it:
// Assimp::Importer::ReadFile with assimp's default properties and no post-processing. The parts
// of keypose's share: BM_FbxGuard, the checks before assimp (scene_guard.h) on the file's bytes
// in memory; the conversion is what is left of BM_ReadScene.
//   build/ci/bench/scene_bench --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <assimp/scene.h>
#include <fmt/format.h>
#include <assimp/Importer.hpp>

#include "io/scene_guard.h"
#include "keypose/scene.h"
#include "ratio_reporter.h"

namespace {

std::filesystem::path bench_fbx() {
  static const std::filesystem::path path = [] {
    if (const char* env = std::getenv("KEYPOSE_BENCH_FBX"); env != nullptr && *env != '\0')
      return std::filesystem::path(env);
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "keypose-scene-bench";
    std::filesystem::create_directories(dir);
    const std::filesystem::path out = dir / "exact.fbx";
    if (!std::filesystem::exists(out)) {
      const std::string cmd = fmt::format(
          "blender -b --python '{}/tests/blender/export_scene.py' -- '{}/cmu/01_06.bvh' '{}' >/dev/null 2>&1",
          KEYPOSE_SOURCE_DIR, KEYPOSE_DEFAULT_DATA_DIR, dir.string());
      if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "scene_bench: blender failed: %s\n", cmd.c_str());
    }
    return out;
  }();
  return path;
}

void BM_AssimpLoad(benchmark::State& state) {
  const std::string path = bench_fbx().string();
  for (auto _ : state) {
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path, 0);
    if (scene == nullptr) {
      state.SkipWithError(importer.GetErrorString());
      return;
    }
    benchmark::DoNotOptimize(scene->mNumAnimations);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(std::filesystem::file_size(path)));
}

void BM_ReadScene(benchmark::State& state) {
  const std::filesystem::path path = bench_fbx();
  for (auto _ : state) {
    auto scene = keypose::read_scene(path);
    if (!scene) {
      state.SkipWithError(scene.error().located_message().c_str());
      return;
    }
    benchmark::DoNotOptimize(scene->motion.values.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(std::filesystem::file_size(path)));
}

void BM_FbxGuard(benchmark::State& state) {
  const std::filesystem::path path = bench_fbx();
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const keypose::SceneReadOptions options;
  for (auto _ : state) {
    auto checked = keypose::detail::check_fbx_bytes(bytes, path.string(), options);
    if (!checked) {
      state.SkipWithError(checked.error().located_message().c_str());
      return;
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(bytes.size()));
}

BENCHMARK(BM_AssimpLoad)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadScene)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FbxGuard)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  fmt::print("file: {} ({} bytes)\n", bench_fbx().string(),
             std::filesystem::exists(bench_fbx()) ? std::filesystem::file_size(bench_fbx()) : 0);
  keypose::bench::RatioReporter reporter([](const keypose::bench::RatioReporter& r) {
    const double assimp = r.best("BM_AssimpLoad");
    const double keypose = r.best("BM_ReadScene");
    if (assimp <= 0 || keypose <= 0) return;
    fmt::print("read_scene costs {:.2f} x assimp's load (target <= 1.2; best repetition of each)\n",
               assimp / keypose);
  });
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
