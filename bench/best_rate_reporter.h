#pragma once
// The console reporter of the bench programs, plus the ratios their targets are stated in,
// printed at the end from the best bytes_per_second of each benchmark over its repetitions.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace keypose::bench {

class BestRateReporter : public benchmark::ConsoleReporter {
 public:
  /// Called once after every benchmark has run, to print the program's ratios.
  using Summary = std::function<void(const BestRateReporter&)>;

  explicit BestRateReporter(Summary summary) : summary_(std::move(summary)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const auto it = r.counters.find("bytes_per_second");
      if (it != r.counters.end()) rates_[r.benchmark_name()].push_back(it->second.value);
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    summary_(*this);
  }

  /// Best bytes/s of the benchmark named name (benchmark_name(): "BM_BatchCli/1/real_time"),
  /// 0 when it did not run.
  [[nodiscard]] double best(const std::string& name) const {
    const auto it = rates_.find(name);
    if (it == rates_.end() || it->second.empty()) return 0;
    return *std::max_element(it->second.begin(), it->second.end());
  }

 private:
  Summary summary_;
  std::map<std::string, std::vector<double>> rates_;
};

}  // namespace keypose::bench
