// Foot contacts (keypose/contacts.h): what finding them costs beside a whole extraction, and what
// the contact promise costs the exact error budget (issue 27's targets: detection under 5 % of an
// extract; the exact budget with the promise within 2x of the same budget without it on
// cmu/01_06.bvh). Stated, not asserted (a loaded machine would make an assertion flaky).
//   cmake --build build/release --target contacts_bench
//   build/release/bench/contacts_bench
// (KEYPOSE_DATA_DIR overrides the data folder.)

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "bench_data.h"
#include "keypose/contacts.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "metrics/contact_promise.h"
#include "select/exact_budget.h"

namespace {

using namespace keypose;

const Motion& analysed(const std::string& name) { return bench::analysed_cmu(name, "contacts_bench"); }

const char* const kFiles[] = {"02_01.bvh", "01_06.bvh"};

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
// steady clock); stage_pct, the extraction's own contacts stage (detection and foot slide,
// Extraction::timing.contacts_ms) / its total_ms.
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
  for (auto _ : state) {
    const auto t0 = Clock::now();
    auto ex = extract_keys(m, o);
    const auto t1 = Clock::now();
    auto c = detect_contacts(m, kCmuUnitCm);
    const auto t2 = Clock::now();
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
  state.counters["stage_pct"] = 100.0 * stage_ms / total_ms;
}
BENCHMARK(BM_ContactShare)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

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
