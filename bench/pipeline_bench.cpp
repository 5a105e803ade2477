// Speed of every stage of the pipeline over the CMU files (../shared/data/cmu, all .bvh), with a
// bare std::from_chars loop over the same bytes as the reference in the same run: the fastest a
// text reader can be on this machine. Every benchmark processes all the files once per iteration
// and reports bytes/s of BVH text, so the ratio to BM_FromCharsReference is read off directly.
//   build-NAME/bench/pipeline_bench --benchmark_min_time=1
// (KEYPOSE_DATA_DIR overrides the data folder.)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/io.h"
#include "keypose/metrics.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "bench_data.h"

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

// The reference: every whitespace-separated token of the files through std::from_chars<double>,
// nothing else (no structure, no error positions, no allocation).
void BM_FromCharsReference(benchmark::State& state) {
  const Corpus& c = corpus();
  for (auto _ : state) {
    double sum = 0;
    std::size_t numbers = 0;
    for (const std::string& t : c.texts) {
      const char* p = t.data();
      const char* end = p + t.size();
      while (p != end) {
        while (p != end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
        if (p == end) break;
        double v = 0;
        const auto [q, ec] = std::from_chars(p, end, v);
        if (ec == std::errc{} && q != p) {
          sum += v;
          ++numbers;
          p = q;
        } else {
          while (p != end && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r') ++p;
        }
      }
    }
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(numbers);
  }
  state.SetBytesProcessed(state.iterations() * c.bytes);
}
BENCHMARK(BM_FromCharsReference)->Unit(benchmark::kMillisecond);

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

}  // namespace

BENCHMARK_MAIN();
