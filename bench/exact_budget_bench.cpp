// The exact error budget (select_max_error's method optimal, src/budget/exact_budget.h) at 2 cm
// on the walk cmu/02_01.bvh (343 analysed frames) and on the longest CMU file, cmu/01_06.bvh
// (5 133), against greedy's budget on the same files. Target (issue 14): 2 cm on 01_06 within
// 10 s on this machine (stated, not asserted: a loaded machine would make an assertion flaky).
//   cmake --build build/release --target exact_budget_bench
//   build/release/bench/exact_budget_bench
// (KEYPOSE_DATA_DIR overrides the data folder.)

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "bench_data.h"
#include "budget/error_budget.h"
#include "budget/exact_budget.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"

namespace {

using namespace keypose;

const Motion& analysed(const std::string& name) { return bench::analysed_cmu(name, "exact_budget_bench"); }

const char* const kFiles[] = {"02_01.bvh", "01_06.bvh"};

void counters(benchmark::State& state, const KeySelection& sel, const Motion& m) {
  state.counters["frames"] = static_cast<double>(m.frames);
  state.counters["keys"] = static_cast<double>(sel.keys.size());
  for (const auto& [name, value] : sel.params) {
    if (name == "tested_segments" || name == "posed_frames" || name == "screened_segments")
      state.counters[name] = value;
  }
}

// The exact budget at 2 cm, the CMU unit: file, threads (0: the default), interpolation (0
// linear, 1 slerp, 2 cubic), and an angle bound in degrees (0: none).
void BM_ExactBudget(benchmark::State& state) {
  const Motion& m = analysed(kFiles[state.range(0)]);
  state.SetLabel(kFiles[state.range(0)]);
  detail::ExactBudgetOptions o;
  o.max_cm = 2.0;
  o.threads = static_cast<std::size_t>(state.range(1));
  o.reconstruct.interpolation = static_cast<Interpolation>(state.range(2));
  o.max_deg = static_cast<double>(state.range(3));
  KeySelection sel;
  for (auto _ : state) {
    auto r = detail::select_fewest_keys_within(m, o);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    sel = std::move(*r);
    benchmark::DoNotOptimize(sel.keys.data());
  }
  counters(state, sel, m);
}
// Linear on both files with 1 and 2 threads, and 2 cm + 5 degrees; then slerp and cubic (their
// rebuilt frames cost more: one repetition).
BENCHMARK(BM_ExactBudget)
    ->ArgsProduct({{0, 1}, {1, 2}, {0}, {0}})
    ->Args({0, 0, 0, 5})
    ->Args({1, 0, 0, 5})
    ->ArgNames({"file", "threads", "interp", "deg"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);
BENCHMARK(BM_ExactBudget)
    ->ArgsProduct({{0, 1}, {0}, {1, 2}, {0}})
    ->ArgNames({"file", "threads", "interp", "deg"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// Greedy removal under the same bound (select_max_error "greedy"), for scale.
void BM_GreedyBudget(benchmark::State& state) {
  const Motion& m = analysed(kFiles[state.range(0)]);
  state.SetLabel(kFiles[state.range(0)]);
  FeatureMatrix unused;  // greedy does not read the features
  detail::ErrorBudget budget;
  budget.max_cm = 2.0;
  KeySelection sel;
  for (auto _ : state) {
    auto r = detail::select_max_error({m, unused}, "greedy", SelectorOptions{}, budget);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    sel = std::move(*r);
    benchmark::DoNotOptimize(sel.keys.data());
  }
  counters(state, sel, m);
}
BENCHMARK(BM_GreedyBudget)
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

}  // namespace

BENCHMARK_MAIN();
