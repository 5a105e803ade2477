// Reading a Blender FBX export against assimp's own load of the same file (issue 28's target:
// keypose's read at most 1.2 x assimp's, i.e. the conversion on top of assimp within 20 %).
// The file is made at bench time: Blender 3.4 (`blender -b`, tests/blender/export_scene.py)
// exports ../shared/data/cmu/01_06.bvh as FBX without key simplification; KEYPOSE_BENCH_FBX
// names another file instead. BM_AssimpLoad is what `assimp info` pays to load it:
// Assimp::Importer::ReadFile with assimp's default properties and no post-processing. The parts
// of BM_ReadScene: BM_FbxGuard, the checks before assimp (scene_guard.h) on the file's bytes in
// memory, which also inflate every distinct compressed array once (detail::FbxForAssimp);
// BM_AssimpLoadInflated, assimp's load of the file so inflated (what read_scene hands it, from
// memory); the conversion onto keypose's Motion is what is left.
//   build/ci/bench/scene_bench --benchmark_repetitions=9 --benchmark_enable_random_interleaving=true
// The summary line gives the ratio of the medians and the range of the ratios of the repetitions
// taken pairwise (interleaved at random, so that a loaded machine slows both alike).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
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

// assimp's share of BM_ReadScene: the file as the guard hands it over, from memory.
void BM_AssimpLoadInflated(benchmark::State& state) {
  const std::filesystem::path path = bench_fbx();
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto checked = keypose::detail::check_fbx_for_assimp(bytes, path.string(), {});
  if (!checked) {
    state.SkipWithError(checked.error().located_message().c_str());
    return;
  }
  std::vector<char> image(checked->size() > 0 ? checked->size() : bytes.size());
  if (checked->size() > 0)
    checked->write(image);
  else
    image = bytes;
  for (auto _ : state) {
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFileFromMemory(image.data(), image.size(), 0, "fbx");
    if (scene == nullptr) {
      state.SkipWithError(importer.GetErrorString());
      return;
    }
    benchmark::DoNotOptimize(scene->mNumAnimations);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(bytes.size()));
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 == 1 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

BENCHMARK(BM_AssimpLoad)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AssimpLoadInflated)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadScene)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FbxGuard)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  fmt::print("file: {} ({} bytes)\n", bench_fbx().string(),
             std::filesystem::exists(bench_fbx()) ? std::filesystem::file_size(bench_fbx()) : 0);
  keypose::bench::RatioReporter reporter([](const keypose::bench::RatioReporter& r) {
    // bytes/s of the same file: the cost ratio is assimp's rate over keypose's.
    const std::vector<double> assimp = r.values("BM_AssimpLoad", "bytes_per_second");
    const std::vector<double> keypose = r.values("BM_ReadScene", "bytes_per_second");
    if (assimp.empty() || keypose.empty()) return;
    double low = INFINITY, high = 0;
    for (std::size_t i = 0; i < std::min(assimp.size(), keypose.size()); ++i) {
      low = std::min(low, assimp[i] / keypose[i]);
      high = std::max(high, assimp[i] / keypose[i]);
    }
    fmt::print(
        "read_scene costs {:.3f} x assimp's load (target <= 1.2; medians of {} repetitions; the repetitions "
        "pairwise {:.3f} to {:.3f}; best of each {:.3f})\n",
        median(assimp) / median(keypose), std::min(assimp.size(), keypose.size()), low, high,
        r.best("BM_AssimpLoad") / r.best("BM_ReadScene"));
  });
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
