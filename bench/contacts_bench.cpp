// Foot contacts (keypose/contacts.h): what finding them costs beside a whole extraction, and what
// the contact promise costs the exact error budget (issue 27's targets: detection under 5 % of an
// extract; the exact budget with the promise within 2x of the same budget without it on
// cmu/01_06.bvh). Stated, not asserted (a loaded machine would make an assertion flaky).
//   cmake --build build/release --target contacts_bench
//   build/release/bench/contacts_bench
// (KEYPOSE_DATA_DIR overrides the data folder.)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "bench_data.h"
#include "budget/exact_budget.h"
#include "keypose/contacts.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "kinematics/fk_kernels.h"
#include "metrics/contact_promise.h"

namespace {

using namespace keypose;

const Motion& analysed(const std::string& name) { return bench::analysed_cmu(name, "contacts_bench"); }

const char* const kFiles[] = {"02_01.bvh", "01_06.bvh"};

// CPU time of the whole process (every thread), seconds.
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// detect_contacts alone on a file.
void BM_DetectContacts(benchmark::State& state) {
  const Motion& m = analysed(kFiles[state.range(0)]);
  state.SetLabel(kFiles[state.range(0)]);
  for (auto _ : state) {
    auto c = detect_contacts(m, kCmuUnitCm);
    if (!c) {
      state.SkipWithError(c.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(c->intervals.data());
  }
}
BENCHMARK(BM_DetectContacts)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A whole extract_keys of the paper's method (which finds the contacts and measures the slide),
// for the share BM_DetectContacts takes of it.
void BM_Extract(benchmark::State& state) {
  const Motion& m = analysed(kFiles[state.range(0)]);
  state.SetLabel(kFiles[state.range(0)]);
  ExtractOptions o;
  o.keep_tpose = true;  // the frames are analysed already
  for (auto _ : state) {
    auto ex = extract_keys(m, o);
    if (!ex) {
      state.SkipWithError(ex.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(ex->selection.keys.data());
  }
}
BENCHMARK(BM_Extract)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The shares of a whole extract_keys (the paper's method, default options) that the foot contacts
// take, measured in the same run: per iteration one extraction, then detect_contacts alone on the
// same frames. Counters: detect_pct, detect_contacts' time / the extraction's (both by the
// steady clock); detect_cpu_pct, the same by the process's CPU clock (what a loaded machine
// disturbs least: time the process waits for a core is not counted); stage_pct, the extraction's
// own contacts stage (detection and foot slide, Extraction::timing.contacts_ms) / its total_ms.
void BM_ContactShare(benchmark::State& state) {
  const Motion& m = analysed(kFiles[state.range(0)]);
  state.SetLabel(kFiles[state.range(0)]);
  ExtractOptions o;
  o.keep_tpose = true;  // the frames are analysed already
  using Clock = std::chrono::steady_clock;
  double extract_ms = 0.0;
  double detect_ms = 0.0;
  double stage_ms = 0.0;
  double total_ms = 0.0;
  double extract_cpu_s = 0.0;
  double detect_cpu_s = 0.0;
  for (auto _ : state) {
    const double c0 = process_cpu_seconds();
    const auto t0 = Clock::now();
    auto ex = extract_keys(m, o);
    const auto t1 = Clock::now();
    const double c1 = process_cpu_seconds();
    auto c = detect_contacts(m, kCmuUnitCm);
    const auto t2 = Clock::now();
    const double c2 = process_cpu_seconds();
    extract_cpu_s += c1 - c0;
    detect_cpu_s += c2 - c1;
    if (!ex || !c) {
      state.SkipWithError(!ex ? ex.error().message.c_str() : c.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(ex->selection.keys.data());
    benchmark::DoNotOptimize(c->intervals.data());
    extract_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    detect_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    stage_ms += ex->timing.contacts_ms;
    total_ms += ex->timing.total_ms;
  }
  state.counters["detect_pct"] = 100.0 * detect_ms / extract_ms;
  state.counters["detect_cpu_pct"] = 100.0 * detect_cpu_s / extract_cpu_s;
  state.counters["stage_pct"] = 100.0 * stage_ms / total_ms;
}
BENCHMARK(BM_ContactShare)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The same shares of the library's file-level call, what `keypose extract FILE` and Python's
// keypose.extract(path) run: per iteration extract_file (read the file, find its analysed frames,
// extract), then detect_contacts alone on the frames it analysed (Extraction::analysed, in its
// unit). Counters as BM_ContactShare's (stage_pct of extract_file's wall time), and file_ms,
// detect_ms (mean wall times) and detect_cpu_ms (mean CPU time), for the share of a whole
// `keypose extract` process timed by hyperfine (bench/contact_share.sh).
void BM_ContactShareFile(benchmark::State& state) {
  const std::string path = bench::cmu_file(kFiles[state.range(0)]).string();
  state.SetLabel(kFiles[state.range(0)]);
  using Clock = std::chrono::steady_clock;
  double file_ms = 0.0;
  double detect_ms = 0.0;
  double stage_ms = 0.0;
  double file_cpu_s = 0.0;
  double detect_cpu_s = 0.0;
  for (auto _ : state) {
    const double c0 = process_cpu_seconds();
    const auto t0 = Clock::now();
    auto ex = extract_file(path);
    const auto t1 = Clock::now();
    const double c1 = process_cpu_seconds();
    if (!ex) {
      state.SkipWithError(ex.error().message.c_str());
      return;
    }
    auto c = detect_contacts(ex->analysed, ex->unit.cm_per_unit);
    const auto t2 = Clock::now();
    const double c2 = process_cpu_seconds();
    if (!c) {
      state.SkipWithError(c.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(ex->selection.keys.data());
    benchmark::DoNotOptimize(c->intervals.data());
    file_cpu_s += c1 - c0;
    detect_cpu_s += c2 - c1;
    file_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    detect_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    stage_ms += ex->timing.contacts_ms;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["file_ms"] = file_ms / n;
  state.counters["detect_ms"] = detect_ms / n;
  state.counters["detect_cpu_ms"] = 1000.0 * detect_cpu_s / n;
  state.counters["detect_pct"] = 100.0 * detect_ms / file_ms;
  state.counters["detect_cpu_pct"] = 100.0 * detect_cpu_s / file_cpu_s;
  state.counters["stage_pct"] = 100.0 * stage_ms / file_ms;
}
BENCHMARK(BM_ContactShareFile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// What posing the walk's source costs, every joint of every frame: (0) the scalar forward
// kinematics of world_positions; (1) the four-lane kernels the position error poses with
// (src/kinematics/fk_kernels.h, the CPU's clone); (2) the lanes the contacts pose their leg chains
// with, forward_kinematics_exact_lanes: the scalar numbers to the bit (built without contraction).
void BM_PoseSource(benchmark::State& state) {
  const Motion& m = analysed(kFiles[0]);
  const auto kind = state.range(0);
  state.SetLabel(kind == 0   ? "scalar world_positions"
                 : kind == 1 ? "forward_kinematics_lanes"
                             : "forward_kinematics_exact_lanes");
  std::vector<Vec3> positions;
  const std::size_t lanes_count = kind == 1 ? detail::kFkLanes : detail::kFkWideLanes;
  std::vector<double> lanes(m.skeleton.joints.size() * 3 * lanes_count);
  std::vector<double> scratch(detail::fk_lanes_scratch_size(m.skeleton, lanes_count));
  for (auto _ : state) {
    if (kind == 0) {
      if (!world_positions(m, positions)) {
        state.SkipWithError("world_positions failed");
        return;
      }
      benchmark::DoNotOptimize(positions.data());
      continue;
    }
    for (std::size_t f0 = 0; f0 < m.frames; f0 += lanes_count) {
      std::array<const double*, detail::kFkWideLanes> rows{};
      const std::size_t n = std::min(lanes_count, m.frames - f0);
      for (std::size_t l = 0; l < n; ++l) rows[l] = m.frame(f0 + l).data();
      if (kind == 1) {
        detail::forward_kinematics_lanes(m.skeleton, std::span(rows.data(), n), lanes, scratch);
      } else {
        detail::forward_kinematics_exact_lanes(m.skeleton, std::span(rows.data(), n), lanes, scratch);
      }
      benchmark::DoNotOptimize(lanes.data());
    }
  }
}
BENCHMARK(BM_PoseSource)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The exact budget at 2 cm on a file, without (0) and with (1) the contact promise at 1 cm.
void BM_ExactBudgetContact(benchmark::State& state) {
  const Motion& m = analysed(kFiles[state.range(0)]);
  state.SetLabel(kFiles[state.range(0)]);
  auto contacts = detect_contacts(m, kCmuUnitCm);
  if (!contacts) {
    state.SkipWithError(contacts.error().message.c_str());
    return;
  }
  const detail::ContactPromise promise = detail::make_contact_promise(m, *contacts, 1.0, kCmuUnitCm);
  detail::ExactBudgetOptions o;
  o.max_cm = 2.0;
  if (state.range(1) != 0) o.contact = &promise;
  std::size_t keys = 0;
  for (auto _ : state) {
    auto r = detail::select_fewest_keys_within(m, o);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    keys = r->keys.size();
    benchmark::DoNotOptimize(r->keys.data());
  }
  state.counters["keys"] = static_cast<double>(keys);
}
BENCHMARK(BM_ExactBudgetContact)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
