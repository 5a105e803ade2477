// What writing the glTF of the keys adds to an extract (issue 12: at most 10 % on cmu/01_06.bvh,
// 5 133 analysed frames). Both sides alternate within every iteration (the VM's speed drifts
// between benchmarks, see pipeline_bench.cpp): extract = parse the file's bytes + extract_keys
// (--interp slerp); gltf = gltf_bytes of its keys (.glb in memory; the file write is the same
// write_file_atomic as every other output). Counter gltf_pct = 100 x gltf time / extract time.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "keypose/bvh.h"
#include "keypose/gltf.h"
#include "keypose/io.h"
#include "keypose/pipeline.h"

namespace {

using namespace keypose;

std::string long_file_text() {
  const char* env = std::getenv("KEYPOSE_DATA_DIR");
  const std::filesystem::path dir = env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR;
  auto text = read_file(dir / "cmu" / "01_06.bvh");
  if (!text) {
    std::fprintf(stderr, "bench: %s\n", text.error().located_message().c_str());
    std::exit(1);
  }
  return *text;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_GltfVsExtract(benchmark::State& state) {
  const std::string text = long_file_text();
  ExtractOptions options;
  options.reconstruct.interpolation = state.range(0) == 0 ? Interpolation::kSlerp : Interpolation::kCubic;
  double extract_s = 0;
  double gltf_s = 0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto motion = parse_bvh(text, "01_06.bvh");
    auto ex = extract_keys(std::move(*motion), options);
    extract_s += seconds_since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    GltfOptions g;
    g.first_frame = ex->first_frame;
    auto glb = gltf_bytes(ex->analysed, ex->file_keys(), ex->reconstruct, g, GltfContainer::kGlb);
    gltf_s += seconds_since(t1);
    bytes = glb->size();
    benchmark::DoNotOptimize(glb);
  }
  if (extract_s > 0) state.counters["gltf_pct"] = 100.0 * gltf_s / extract_s;
  state.counters["glb_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_GltfVsExtract)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
