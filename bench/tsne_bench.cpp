// t-SNE on the longest CMU file, cmu/01_06.bvh (5 133 analysed frames, Barnes-Hut), with one
// worker thread and with two, in the same run; and select_tsne as `extract --method tsne` calls
// it (the cosine method's count, default threads). Target (issue 14): t-SNE on 01_06 within 15 s
// on this machine (stated, not asserted: a loaded machine would make an assertion flaky).
//
//   cmake --build build/release --target tsne_bench
//   build/release/bench/tsne_bench --benchmark_repetitions=3

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "keypose/tsne.h"

namespace {

using namespace keypose;

struct LongMotion {
  FeatureMatrix features;
  std::size_t keys = 0;  // the cosine count at alpha 0.95
};

const LongMotion& long_motion() {
  static const LongMotion m = [] {
    namespace fs = std::filesystem;
    const char* env = std::getenv("KEYPOSE_DATA_DIR");
    const fs::path file =
        fs::path(env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR) / "cmu/01_06.bvh";
    auto loaded = load_motion(file);
    if (!loaded) {
      std::fprintf(stderr, "tsne_bench: cannot read %s (set KEYPOSE_DATA_DIR)\n", file.c_str());
      std::exit(1);
    }
    const std::size_t first = first_analysed_frame(loaded->motion, false).value();
    const Motion analysed = slice_frames(loaded->motion, first, loaded->motion.frames - first).value();
    std::vector<std::size_t> rows(analysed.frames);
    for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = r;
    LongMotion out;
    out.features = extract_features(analysed, rows).value();
    out.keys = select_cosine(out.features, {}).value().keys.size();
    return out;
  }();
  return m;
}

// The embedding alone, state.range(0) worker threads.
void BM_TsneEmbed01_06(benchmark::State& state) {
  const FeatureMatrix& f = long_motion().features;
  TsneOptions o;
  o.threads = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) {
    auto e = tsne_embed(f.values, f.rows, f.dims, o);
    if (!e || !e->barnes_hut) state.SkipWithError("tsne_embed failed or was not Barnes-Hut");
    benchmark::DoNotOptimize(e);
  }
  state.counters["rows"] = static_cast<double>(f.rows);
}
BENCHMARK(BM_TsneEmbed01_06)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// The selector as extract calls it: embedding (default threads) and the keys on it.
void BM_SelectTsne01_06(benchmark::State& state) {
  const LongMotion& m = long_motion();
  for (auto _ : state) {
    auto sel = select_tsne(m.features, m.keys);
    if (!sel) state.SkipWithError("select_tsne failed");
    benchmark::DoNotOptimize(sel);
  }
  state.counters["keys"] = static_cast<double>(m.keys);
}
BENCHMARK(BM_SelectTsne01_06)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
