// The cited methods (saliency, afsa, qpso) on the 801-frame kick cmu-variants/daz/10_01.bvh at
// their default settings and the cosine method's key count (29 at alpha 0.95), against the exact
// `optimal` selector on the same file and budget, timed in the same run. Target: each new
// selector within 2 s (stated, not asserted: a loaded machine would make an assertion flaky).

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/select.h"
#include "keypose/select_cited.h"
#include "keypose/select_extra.h"
#include "ratio_reporter.h"

namespace {

using namespace keypose;

struct Kick {
  Motion motion;  // the analysed frames (T-pose skipped when there is one)
  FeatureMatrix features;
  std::size_t keys = 0;  // the cosine count at alpha 0.95
};

const Kick& kick() {
  static const Kick k = [] {
    namespace fs = std::filesystem;
    const char* env = std::getenv("KEYPOSE_DATA_DIR");
    const fs::path file = fs::path(env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR) /
                          "cmu-variants/daz/10_01.bvh";
    auto loaded = load_motion(file);
    if (!loaded) {
      std::fprintf(stderr, "cited_bench: cannot read %s (set KEYPOSE_DATA_DIR)\n", file.c_str());
      std::exit(1);
    }
    Kick out;
    const std::size_t first = first_analysed_frame(loaded->motion, false).value();
    out.motion = slice_frames(loaded->motion, first, loaded->motion.frames - first).value();
    std::vector<std::size_t> rows(out.motion.frames);
    for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = r;
    out.features = extract_features(out.motion, rows).value();
    out.keys = select_cosine(out.features, {}).value().keys.size();
    return out;
  }();
  return k;
}

// Seconds per selection, as a counter the summary reads back.
void count_seconds(benchmark::State& state) {
  state.counters["seconds"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["keys"] = static_cast<double>(kick().keys);
}

void BM_Optimal(benchmark::State& state) {
  const Kick& k = kick();
  for (auto _ : state) benchmark::DoNotOptimize(select_optimal(k.motion, k.keys));
  count_seconds(state);
}
BENCHMARK(BM_Optimal)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Saliency(benchmark::State& state) {
  const Kick& k = kick();
  SaliencyOptions o;
  o.fps = k.motion.fps();
  for (auto _ : state) benchmark::DoNotOptimize(select_saliency(k.features, k.keys, o));
  count_seconds(state);
}
BENCHMARK(BM_Saliency)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Afsa(benchmark::State& state) {
  const Kick& k = kick();
  for (auto _ : state) benchmark::DoNotOptimize(select_afsa(k.features, k.keys, {}));
  count_seconds(state);
}
BENCHMARK(BM_Afsa)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Qpso(benchmark::State& state) {
  const Kick& k = kick();
  for (auto _ : state) benchmark::DoNotOptimize(select_qpso(k.motion, k.keys, {}));
  count_seconds(state);
}
BENCHMARK(BM_Qpso)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  keypose::bench::RatioReporter reporter([](const keypose::bench::RatioReporter& r) {
    const auto seconds = [&](const char* name) {
      const std::vector<double> v = r.values(std::string(name) + "/real_time", "seconds");
      return v.empty() ? 0.0 : v.front();
    };
    const double optimal = seconds("BM_Optimal");
    std::printf("kick cmu-variants/daz/10_01.bvh, %zu keys; optimal %.3f s\n", kick().keys, optimal);
    for (const char* name : {"BM_Saliency", "BM_Afsa", "BM_Qpso"}) {
      const double s = seconds(name);
      if (s == 0.0) continue;
      std::printf("%s: %.3f s = %.2fx optimal (target <= 2 s: %s)\n", name, s,
                  optimal > 0 ? s / optimal : 0.0, s <= 2.0 ? "met" : "NOT met");
    }
  });
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
