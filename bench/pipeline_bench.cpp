// Speed of every stage of the pipeline over the CMU files (../shared/data/cmu, all .bvh), with a
// bare std::from_chars loop over the same bytes as the reference in the same run: the fastest a
// text reader can be on this machine. Every benchmark processes all the files once per iteration
// and reports bytes/s of BVH text, so the ratio to BM_FromCharsReference is read off directly.
//   build-NAME/bench/pipeline_bench --benchmark_min_time=1
// (KEYPOSE_DATA_DIR overrides the data folder.) BM_Batch runs the library's batch (what `keypose
// batch` runs: discover_inputs, run_batch_file per file on run_parallel's workers, the summaries)
// over the same folder with 1 and 2 jobs (the file reads come from the page cache); the whole
// process, the keypose executable, is timed by bench/whole_process.sh;
// BM_BatchVsReference and BM_TwoJobsVsOne measure the two ratios the batch targets are stated in
// (issue 7) by alternating both sides in every iteration, and the program prints them at the end.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "bench_data.h"
#include "keypose/batch.h"
#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/io.h"
#include "keypose/metrics.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "ratio_reporter.h"

namespace {

namespace fs = std::filesystem;
using namespace keypose;

struct Corpus {
  std::vector<std::string> texts;
  std::vector<std::string> names;
  std::int64_t bytes = 0;
  std::vector<Motion> motions;                 // parsed
  std::vector<Motion> analysed;                // T-pose dropped
  std::vector<FeatureMatrix> features;         // of analysed
  std::vector<std::vector<std::size_t>> keys;  // cosine keys, alpha 0.95
  std::vector<Motion> reconstructed;
};

const Corpus& corpus() {
  static const Corpus c = [] {
    Corpus k;
    const std::vector<fs::path> files = bench::cmu_bvh_files();
    for (const auto& f : files) {
      auto text = read_file(f);
      auto m = text ? parse_bvh(*text, f.string()) : Result<Motion>(std::unexpected(text.error()));
      if (!m) {
        std::fprintf(stderr, "pipeline_bench: %s\n", m.error().located_message().c_str());
        std::exit(1);
      }
      k.bytes += static_cast<std::int64_t>(text->size());
      k.texts.push_back(std::move(*text));
      k.names.push_back(f.filename().string());
      const std::size_t first = first_analysed_frame(*m, false).value();
      Motion a = slice_frames(*m, first, m->frames - first).value();
      std::vector<std::size_t> rows(a.frames);
      for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = i;
      auto fm = extract_features(a, rows);
      auto sel = fm ? select_cosine(*fm) : Result<KeySelection>(std::unexpected(fm.error()));
      if (!sel) {
        std::fprintf(stderr, "pipeline_bench: %s\n", sel.error().located_message().c_str());
        std::exit(1);
      }
      k.reconstructed.push_back(reconstruct(a, sel->keys).value());
      k.keys.push_back(sel->keys);
      k.features.push_back(std::move(*fm));
      k.analysed.push_back(std::move(a));
      k.motions.push_back(std::move(*m));
    }
    return k;
  }();
  return c;
}

// The reference: bench::from_chars_reference over the same bytes (bench_data.h), the loop
// read_bench measures the reader against; once over every text of the corpus.
void scan_corpus(const Corpus& c) {
  for (const std::string& t : c.texts) {
    const bench::NumberScan scan = bench::from_chars_reference(t);
    benchmark::DoNotOptimize(scan);
  }
}

void BM_FromCharsReference(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) scan_corpus(c);
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
// Wall clock, like BM_Batch (whose work runs on worker threads), so that the ratio compares like
// with like also when the machine is shared.
BENCHMARK(BM_FromCharsReference)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Read(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    for (std::size_t i = 0; i < c.texts.size(); ++i) {
      auto m = parse_bvh(c.texts[i], c.names[i]);
      benchmark::DoNotOptimize(m);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_Read)->Unit(benchmark::kMillisecond);

// T-pose detection and the copy of the analysed frames, the first step of extract_keys.
void BM_TposeAndSlice(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    for (const Motion& m : c.motions) {
      const std::size_t first = first_analysed_frame(m, false).value();
      Motion a = slice_frames(m, first, m.frames - first).value();
      benchmark::DoNotOptimize(a);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_TposeAndSlice)->Unit(benchmark::kMillisecond);

void BM_Features(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    for (const Motion& a : c.analysed) {
      std::vector<std::size_t> rows(a.frames);
      for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = i;
      auto fm = extract_features(a, rows);
      benchmark::DoNotOptimize(fm);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_Features)->Unit(benchmark::kMillisecond);

void BM_SelectCosine(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    for (const FeatureMatrix& fm : c.features) {
      auto sel = select_cosine(fm);
      benchmark::DoNotOptimize(sel);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_SelectCosine)->Unit(benchmark::kMillisecond);

void BM_Reconstruct(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    for (std::size_t i = 0; i < c.analysed.size(); ++i) {
      auto r = reconstruct(c.analysed[i], c.keys[i]).value();
      benchmark::DoNotOptimize(r);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_Reconstruct)->Unit(benchmark::kMillisecond);

void BM_Metrics(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    for (std::size_t i = 0; i < c.analysed.size(); ++i) {
      double e = paper_error(c.analysed[i], c.reconstructed[i]).value();
      double f = feature_error(c.analysed[i], c.reconstructed[i], c.features[i]).value();
      benchmark::DoNotOptimize(e);
      benchmark::DoNotOptimize(f);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_Metrics)->Unit(benchmark::kMillisecond);

// The whole extract from the bytes: parse + extract_keys (features, cosine, reconstruct, E), the
// work of one batch job without the file read and the JSON.
void BM_ExtractWhole(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    for (std::size_t i = 0; i < c.texts.size(); ++i) {
      auto m = parse_bvh(c.texts[i], c.names[i]);
      if (!m) continue;
      auto ex = extract_keys(*m);
      benchmark::DoNotOptimize(ex);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_ExtractWhole)->Unit(benchmark::kMillisecond);

// Position error after forward kinematics (both motions posed), as extract and batch report it
// (angles = 0) and with the angular error per joint as well (angles = 1).
void BM_PositionError(benchmark::State& state) {
  const Corpus& c = corpus();
  const PositionErrorOptions options{.unit_cm = kCmuUnitCm, .angles = state.range(0) != 0};
  for (auto _ : state) {
    for (std::size_t i = 0; i < c.analysed.size(); ++i) {
      auto e = position_error(c.analysed[i], c.reconstructed[i], options);
      benchmark::DoNotOptimize(e);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_PositionError)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The library's batch of the CMU folder into a scratch folder with N jobs, every result
// recomputed (`keypose batch <the CMU folder> -o <scratch> --jobs N --force` without the command
// line): reads, extracts, poses, writes one JSON per file and the summaries.
class BatchRun {
 public:
  explicit BatchRun(long jobs) : jobs_(static_cast<std::size_t>(jobs)) {
    // In memory (/dev/shm) where there is one: every result is written atomically with an fsync,
    // and what a disk makes of that is not the work measured here.
    std::error_code ec;
    const fs::path root = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    out_ = root / ("keypose_pipeline_bench_" + std::to_string(jobs));
    folder_ = bench::cmu_bvh_files().front().parent_path();
  }
  BatchRun(const BatchRun&) = delete;
  BatchRun& operator=(const BatchRun&) = delete;
  ~BatchRun() {
    std::error_code ec;
    fs::remove_all(out_, ec);
  }

  /// Runs the batch once; false (with the error in state) when it fails.
  bool run(benchmark::State& state) const {
    auto inputs = discover_inputs(std::span<const fs::path>(&folder_, 1));
    if (!inputs) {
      state.SkipWithError(inputs.error().located_message().c_str());
      return false;
    }
    std::error_code ec;
    fs::create_directories(out_, ec);
    BatchJobOptions job;
    job.output_dir = out_;
    job.recompute = true;
    const std::vector<BatchRow> rows = run_batch_files(*inputs, job, jobs_);
    for (const BatchRow& row : rows) {
      if (row.status != "ok") {
        state.SkipWithError(("batch failed: " + row.error).c_str());
        return false;
      }
    }
    if (!write_file_atomic(out_ / "summary.csv", batch_summary_csv(rows)) ||
        !write_file_atomic(out_ / "summary.json", batch_summary_json(rows))) {
      state.SkipWithError("batch: the summaries could not be written");
      return false;
    }
    return true;
  }

 private:
  std::size_t jobs_;
  fs::path out_;
  fs::path folder_;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_Batch(benchmark::State& state) {
  const Corpus& c = corpus();
  const BatchRun batch(state.range(0));
  for (auto _ : state) {
    if (!batch.run(state)) break;
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_Batch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The two ratios the batch targets are stated in, each measured by alternating its two sides
// within every iteration: on this VM a vCPU's speed changes from minute to minute (the
// reference loop alone runs at 300-600 MB/s) and a thread moves between the vCPUs, so two
// benchmarks run one after the other may each have met a different machine. Counters:
// batch_pct = 100 x reference time / one-job batch time (= the batch's throughput as a
// percentage of the reference's), speedup = one-job time / two-job time.
void BM_BatchVsReference(benchmark::State& state) {
  const Corpus& c = corpus();
  const BatchRun batch(1);
  double reference_s = 0.0;
  double batch_s = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    scan_corpus(c);
    reference_s += seconds_since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    if (!batch.run(state)) break;
    batch_s += seconds_since(t1);
  }
  if (batch_s > 0) state.counters["batch_pct"] = 100.0 * reference_s / batch_s;
}
BENCHMARK(BM_BatchVsReference)->Unit(benchmark::kMillisecond)->UseRealTime();

// Two jobs against one, alternating. Each is run twice in a row and the second run is timed:
// a two-job run right after a one-job run first grows the heap for its second file in flight
// (fresh pages, ~10 % of its time), which a batch pays once, not per run.
void BM_TwoJobsVsOne(benchmark::State& state) {
  const BatchRun one(1);
  const BatchRun two(2);
  double one_s = 0.0;
  double two_s = 0.0;
  for (auto _ : state) {
    if (!one.run(state)) break;
    const auto t0 = std::chrono::steady_clock::now();
    if (!one.run(state)) break;
    one_s += seconds_since(t0);
    if (!two.run(state)) break;
    const auto t1 = std::chrono::steady_clock::now();
    if (!two.run(state)) break;
    two_s += seconds_since(t1);
  }
  if (two_s > 0) state.counters["speedup"] = one_s / two_s;
}
BENCHMARK(BM_TwoJobsVsOne)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // The library's batch under the default allocator, as a program that embeds it runs it (the
  // keypose executable's own malloc tuning, src/cli/cli.cpp, is part of bench/whole_process.sh).
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  keypose::bench::RatioReporter reporter([](const keypose::bench::RatioReporter& r) {
    // Each repetition's ratio, then the lowest: the figure a target is judged by.
    const auto print_each = [&](const char* what, const std::string& name, const char* counter,
                                const char* unit, const char* target) {
      const std::vector<double> v = r.values(name, counter);
      if (v.empty()) return;
      std::printf("%s, alternating in each iteration:", what);
      for (double x : v) std::printf(" %.2f%s", x, unit);
      std::printf("; lowest %.2f%s (%s)\n", *std::min_element(v.begin(), v.end()), unit, target);
    };
    print_each("batch 1 job / reference", "BM_BatchVsReference/real_time", "batch_pct", " %",
               "target >= 50 %");
    print_each("batch 2 jobs / 1 job", "BM_TwoJobsVsOne/real_time", "speedup", "x", "target >= 1.7x");
  });
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
