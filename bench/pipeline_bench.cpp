// Speed of every stage of the pipeline over the CMU files (../shared/data/cmu, all .bvh), with a
// bare std::from_chars loop over the same bytes as the reference in the same run: the fastest a
// text reader can be on this machine. Every benchmark processes all the files once per iteration
// and reports bytes/s of BVH text, so the ratio to BM_FromCharsReference is read off directly.
//   build-NAME/bench/pipeline_bench --benchmark_min_time=1
// (KEYPOSE_DATA_DIR overrides the data folder.) BM_BatchCli runs `keypose batch` itself, in
// process, over the same folder with 1 and 2 jobs (the file reads come from the page cache);
// at the end the program prints the ratios the batch targets are stated in (issue 7).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <thread>
#include <string>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/io.h"
#include "keypose/metrics.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "bench_data.h"
#include "best_rate_reporter.h"
#include "cli.h"

namespace {

namespace fs = std::filesystem;
using namespace keypose;

struct Corpus {
  std::vector<std::string> texts;
  std::vector<std::string> names;
  std::int64_t bytes = 0;
  std::vector<Motion> motions;               // parsed
  std::vector<Motion> analysed;              // T-pose dropped
  std::vector<FeatureMatrix> features;       // of analysed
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
      const std::size_t first = first_analysed_frame(*m, false);
      Motion a = slice_frames(*m, first, m->frames - first);
      std::vector<std::size_t> rows(a.frames);
      for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = i;
      auto fm = extract_features(a, rows);
      auto sel = fm ? select_cosine(*fm) : Result<KeySelection>(std::unexpected(fm.error()));
      if (!sel) {
        std::fprintf(stderr, "pipeline_bench: %s\n", sel.error().located_message().c_str());
        std::exit(1);
      }
      k.reconstructed.push_back(reconstruct(a, sel->keys));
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
// read_bench measures the reader against.
void BM_FromCharsReference(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    for (const std::string& t : c.texts) {
      const bench::NumberScan scan = bench::from_chars_reference(t);
      benchmark::DoNotOptimize(scan);
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
// Wall clock, like BM_BatchCli (whose work runs on worker threads), so that the ratio compares like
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
      const std::size_t first = first_analysed_frame(m, false);
      Motion a = slice_frames(m, first, m.frames - first);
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
      auto r = reconstruct(c.analysed[i], c.keys[i]);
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
      double e = paper_error(c.analysed[i], c.reconstructed[i]);
      double f = feature_error(c.analysed[i], c.reconstructed[i], c.features[i]);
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

// `keypose batch DATA/cmu -o /dev/shm/... --jobs N --force`, in process: reads, extracts, poses, writes one
// JSON per file and the summaries. What a user runs; compared with the reference at the end.
void BM_BatchCli(benchmark::State& state) {
  const Corpus& c = corpus();
  // In memory (/dev/shm) where there is one: every result is written atomically with an fsync,
  // and what a disk makes of that is not the work measured here.
  std::error_code shm_ec;
  const fs::path out_root = fs::is_directory("/dev/shm", shm_ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
  const fs::path out = out_root / "keypose_pipeline_bench";
  const std::string dir = bench::cmu_bvh_files().front().parent_path().string();
  const std::string jobs = std::to_string(state.range(0));
  const std::vector<std::string> args{"keypose", "batch", dir, "-o", out.string(), "--jobs", jobs, "--force"};
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  for (auto _ : state) {
    std::ostringstream sink_out;
    std::ostringstream sink_err;
    const int code = cli::run(static_cast<int>(argv.size()), argv.data(), sink_out, sink_err);
    if (code != 0) {
      state.SkipWithError(("keypose batch failed: " + sink_err.str()).c_str());
      break;
    }
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
  std::error_code ec;
  fs::remove_all(out, ec);
}
BENCHMARK(BM_BatchCli)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Console output, then the batch ratios of this run: one-job batch / reference (target >= 50 %)
// and 2 jobs / 1 job (target >= 1.7 on 2 cores). Best repetition of each.
}  // namespace

int main(int argc, char** argv) {
  // The allocator policy of the keypose executable, so BM_BatchCli measures what users run.
  keypose::cli::keep_freed_memory_for_reuse();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  keypose::bench::BestRateReporter reporter([](const keypose::bench::BestRateReporter& r) {
    const double reference = r.best("BM_FromCharsReference/real_time");
    const double one = r.best("BM_BatchCli/1/real_time");
    const double two = r.best("BM_BatchCli/2/real_time");
    if (reference > 0 && one > 0) {
      std::printf("batch 1 job %.0f MB/s, from_chars reference %.0f MB/s: batch/reference = %.1f %% (target >= 50 %%)\n",
                  one / 1e6, reference / 1e6, 100.0 * one / reference);
    }
    if (one > 0 && two > 0) {
      std::printf("batch 2 jobs / 1 job = %.2fx (target >= 1.7x on 2 cores; %u cores here)\n", two / one,
                  std::thread::hardware_concurrency());
    }
  });
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
