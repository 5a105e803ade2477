// Foot contacts (keypose/contacts.h): what finding them costs beside a whole extraction, and what
// the contact promise costs the exact error budget (issue 27's targets: detection under 5 % of an
// extract; the exact budget with the promise within 2x of the same budget without it on
// cmu/01_06.bvh). Stated, not asserted (a loaded machine would make an assertion flaky).
//   cmake --build build/release --target contacts_bench
//   build/release/bench/contacts_bench
// (KEYPOSE_DATA_DIR overrides the data folder.)

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "keypose/contacts.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "metrics/contact_promise.h"
#include "select/exact_budget.h"

namespace {

using namespace keypose;

// The analysed frames of a CMU file (T-pose skipped), read once.
const Motion& analysed(const std::string& name) {
  static std::map<std::string, Motion> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  namespace fs = std::filesystem;
  const char* env = std::getenv("KEYPOSE_DATA_DIR");
  const fs::path file =
      fs::path(env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR) / "cmu" / name;
  auto loaded = load_motion(file);
  if (!loaded) {
    std::fprintf(stderr, "contacts_bench: cannot read %s (set KEYPOSE_DATA_DIR)\n", file.c_str());
    std::exit(1);
  }
  const std::size_t first = first_analysed_frame(loaded->motion, false).value();
  return cache.emplace(name, slice_frames(loaded->motion, first, loaded->motion.frames - first).value())
      .first->second;
}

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
