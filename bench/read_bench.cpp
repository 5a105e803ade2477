// BVH read speed (issue 2 point 9): parse_bvh over every ../shared/data/cmu/*.bvh from memory,
// next to a bare std::from_chars loop over the same bytes as the reference, in the same run.
// Prints MB/s and frames/s of each and the ratio reader / reference (target: >= 60 %).
//
//   cmake --build build --target read_bench && build/bench/read_bench
//   (KEYPOSE_DATA_DIR overrides the data folder)
//
// Peak memory of one read_bvh (growth of the process's peak RSS across the call, measured
// before anything else is loaded), against the bound file size + 2 x channel matrix:
//
//   build/bench/read_bench --peak-memory=../shared/data/cmu/01_06.bvh

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_data.h"
#include "keypose/bvh.h"
#include "keypose/io.h"
#include "ratio_reporter.h"

namespace {

namespace fs = std::filesystem;

struct Corpus {
  std::vector<std::string> names;
  std::vector<std::string> texts;
  std::size_t bytes = 0;
  std::size_t frames = 0;
};

// The CMU files, read once before any timing.
const Corpus& corpus() {
  static const Corpus c = [] {
    Corpus out;
    const std::vector<fs::path> files = keypose::bench::cmu_bvh_files();
    for (const auto& f : files) {
      auto text = keypose::read_file(f);
      auto m = text ? keypose::parse_bvh(*text, f.string())
                    : keypose::Result<keypose::Motion>(std::unexpected(text.error()));
      if (!m) {  // skipping a file would quietly change what the rates are measured on
        std::fprintf(stderr, "read_bench: %s\n", m.error().located_message().c_str());
        std::exit(1);
      }
      out.frames += m->frames;
      out.bytes += text->size();
      out.names.push_back(f.filename().string());
      out.texts.push_back(std::move(*text));
    }
    return out;
  }();
  return c;
}

void set_rates(benchmark::State& state, const Corpus& c) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(c.bytes));
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(c.frames), benchmark::Counter::kIsRate);
  state.counters["files"] = static_cast<double>(c.texts.size());
  state.counters["MB"] = static_cast<double>(c.bytes) / 1e6;
}

// The reader: full parse of every file (hierarchy, validation, the channel matrix).
void BM_ReadBvh(benchmark::State& state) {
  const Corpus& c = corpus();
  if (c.texts.empty()) {
    state.SkipWithError("no BVH files in the data folder (set KEYPOSE_DATA_DIR)");
    return;
  }
  for (auto _ : state) {
    for (const auto& text : c.texts) {
      auto m = keypose::parse_bvh(text, "bench.bvh");
      benchmark::DoNotOptimize(m);
    }
  }
  set_rates(state, c);
}
BENCHMARK(BM_ReadBvh)->Unit(benchmark::kMillisecond);

// The reference: bench::from_chars_reference over the same bytes (bench_data.h).
void BM_FromCharsReference(benchmark::State& state) {
  const Corpus& c = corpus();
  if (c.texts.empty()) {
    state.SkipWithError("no BVH files in the data folder (set KEYPOSE_DATA_DIR)");
    return;
  }
  for (auto _ : state) {
    for (const auto& text : c.texts) {
      const keypose::bench::NumberScan scan = keypose::bench::from_chars_reference(text);
      benchmark::DoNotOptimize(scan);
    }
  }
  set_rates(state, c);
}
BENCHMARK(BM_FromCharsReference)->Unit(benchmark::kMillisecond);

// Console output plus, at the end, the ratio of the reader to the reference from this run.
long peak_rss_kib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;  // KiB on Linux
}

int peak_memory(const std::string& path) {
  std::error_code ec;
  const auto file_bytes = static_cast<double>(fs::file_size(path, ec));
  if (ec) {
    fmt::print(stderr, "read_bench: cannot stat {}: {}\n", path, ec.message());
    return 1;
  }
  const long before = peak_rss_kib();
  auto m = keypose::read_bvh(path);
  const long after = peak_rss_kib();
  if (!m) {
    fmt::print(stderr, "read_bench: {}\n", m.error().located_message());
    return 2;
  }
  const double matrix = static_cast<double>(m->values.size() * sizeof(double));
  const double peak = static_cast<double>(after - before) * 1024.0;
  const double bound = file_bytes + 2 * matrix;
  fmt::print(
      "{}: file {:.2f} MB, channel matrix {} x {} = {:.2f} MB, peak RSS growth of read_bvh "
      "{:.2f} MB, bound file + 2 x matrix = {:.2f} MB: {}\n",
      path, file_bytes / 1e6, m->frames, m->channels(), matrix / 1e6, peak / 1e6, bound / 1e6,
      peak <= bound ? "within" : "EXCEEDED");
  return peak <= bound ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  // --peak-memory=FILE runs before the benchmark library or the corpus allocate anything.
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.starts_with("--peak-memory=")) return peak_memory(arg.substr(14));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const Corpus& c = corpus();
  fmt::print("corpus: {} CMU files, {:.1f} MB, {} frames\n", c.texts.size(),
             static_cast<double>(c.bytes) / 1e6, c.frames);
  keypose::bench::RatioReporter reporter([](const keypose::bench::RatioReporter& r) {
    const double reader = r.best("BM_ReadBvh");
    const double reference = r.best("BM_FromCharsReference");
    if (reader <= 0 || reference <= 0) return;
    fmt::print(
        "reader {:.0f} MB/s, from_chars reference {:.0f} MB/s: reader/reference = {:.1f} % "
        "(target >= 60 %; best repetition of each)\n",
        reader / 1e6, reference / 1e6, 100.0 * reader / reference);
  });
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
