// Forward kinematics kernels on the long walk cmu/02_07.bvh (31 joints, 96 channels): the scalar
// pose, four lanes (forward_kinematics_lanes, what position_error uses), eight lanes from rows
// (forward_kinematics_wide_lanes) and eight lanes on a line between two keys
// (forward_kinematics_wide_lanes_linear, what optimal --objective position poses with). Every
// benchmark poses the same frames and reports frames/s as items_per_second; the ratios to the
// four-lane kernel, measured in the same run, are printed at the end.
//   cmake --build build/release --target fk_bench
//   build/release/bench/fk_bench
// (KEYPOSE_DATA_DIR overrides the data folder.)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "kinematics/fk_kernels.h"
#include "ratio_reporter.h"

namespace {

using namespace keypose;
using detail::kFkLanes;
using detail::kFkWideLanes;

const Motion& walk() {
  static const Motion motion = [] {
    namespace fs = std::filesystem;
    const char* env = std::getenv("KEYPOSE_DATA_DIR");
    const fs::path file =
        fs::path(env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR) / "cmu" / "02_07.bvh";
    auto loaded = load_motion(file);
    if (!loaded) {
      std::fprintf(stderr, "fk_bench: cannot read %s (set KEYPOSE_DATA_DIR)\n", file.c_str());
      std::exit(1);
    }
    return std::move(loaded->motion);
  }();
  return motion;
}

// Frames posed per iteration: the first kFrames of the motion, so that every kernel poses the same.
constexpr std::size_t kFrames = 2048;

void BM_Scalar(benchmark::State& state) {
  const Motion& m = walk();
  std::vector<Vec3> points(fk_point_count(m.skeleton));
  std::vector<Mat3> rotations(m.skeleton.joints.size());
  for (auto _ : state) {
    for (std::size_t f = 0; f < kFrames; ++f) {
      detail::forward_kinematics(m.skeleton, m.frame(f), points, rotations);
      benchmark::DoNotOptimize(points.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kFrames));
}
BENCHMARK(BM_Scalar)->Unit(benchmark::kMillisecond);

template <std::size_t L, bool Wide>
void rows_benchmark(benchmark::State& state) {
  const Motion& m = walk();
  std::vector<double> out(m.skeleton.joints.size() * 3 * L);
  std::vector<double> scratch(detail::fk_lanes_scratch_size(m.skeleton, L));
  std::array<const double*, L> rows{};
  for (auto _ : state) {
    for (std::size_t f = 0; f < kFrames; f += L) {
      for (std::size_t l = 0; l < L; ++l) rows[l] = m.frame(f + l).data();
      if constexpr (Wide) {
        detail::forward_kinematics_wide_lanes(m.skeleton, rows, out, scratch);
      } else {
        detail::forward_kinematics_lanes(m.skeleton, rows, out, scratch);
      }
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kFrames));
}

void BM_Lanes(benchmark::State& state) { rows_benchmark<kFkLanes, false>(state); }
BENCHMARK(BM_Lanes)->Unit(benchmark::kMillisecond);

void BM_WideLanes(benchmark::State& state) { rows_benchmark<kFkWideLanes, true>(state); }
BENCHMARK(BM_WideLanes)->Unit(benchmark::kMillisecond);

// Eight frames at a time between keys f and f + 8 (t = 1/8 .. 7/8, and the key f + 8 itself):
// the channels are built by the kernel from the start and the change.
void BM_WideLanesLinear(benchmark::State& state) {
  const Motion& m = walk();
  const std::size_t channels = m.channels();
  std::vector<double> out(m.skeleton.joints.size() * 3 * kFkWideLanes);
  std::vector<double> scratch(detail::fk_lanes_scratch_size(m.skeleton, kFkWideLanes));
  std::vector<double> change(channels);
  std::array<double, kFkWideLanes> t{};
  for (std::size_t l = 0; l < kFkWideLanes; ++l) t[l] = static_cast<double>(l + 1) / kFkWideLanes;
  for (auto _ : state) {
    for (std::size_t f = 0; f < kFrames; f += kFkWideLanes) {
      const auto a = m.frame(f);
      const auto b = m.frame(f + kFkWideLanes);
      for (std::size_t c = 0; c < channels; ++c) change[c] = b[c] - a[c];
      detail::forward_kinematics_wide_lanes_linear(m.skeleton, a, change, t, out, scratch);
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kFrames));
}
BENCHMARK(BM_WideLanesLinear)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  bench::RatioReporter reporter([](const bench::RatioReporter& r) {
    auto best = [&](const char* name) {
      const std::vector<double> v = r.values(name, "items_per_second");
      return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
    };
    const double lanes = best("BM_Lanes");
    if (lanes <= 0.0) return;
    std::printf("\nframes/s relative to forward_kinematics_lanes (%zu lanes), this run:\n", kFkLanes);
    for (const char* name : {"BM_Scalar", "BM_WideLanes", "BM_WideLanesLinear"}) {
      const double v = best(name);
      if (v > 0.0) std::printf("  %-20s %.2fx\n", name, v / lanes);
    }
  });
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
