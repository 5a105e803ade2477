#pragma once
// The console reporter of the bench programs, plus the ratios their targets are stated in,
// printed at the end from the counters of each repetition (the best bytes_per_second, or a
// ratio counter the benchmark computed itself).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace keypose::bench {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  /// Called once after every benchmark has run, to print the program's ratios.
  using Summary = std::function<void(const RatioReporter&)>;

  explicit RatioReporter(Summary summary) : summary_(std::move(summary)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      for (const auto& [counter, value] : r.counters)
        counters_[r.benchmark_name()][counter].push_back(value.value);
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    summary_(*this);
  }

  /// Best bytes/s of the benchmark named name (benchmark_name(): "BM_Batch/1/real_time"),
  /// 0 when it did not run.
  [[nodiscard]] double best(const std::string& name) const {
    const std::vector<double> v = values(name, "bytes_per_second");
    return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
  }

  /// The counter's value in each repetition of the benchmark, in run order (empty when it did
  /// not run).
  [[nodiscard]] std::vector<double> values(const std::string& name, const std::string& counter) const {
    const auto it = counters_.find(name);
    if (it == counters_.end()) return {};
    const auto c = it->second.find(counter);
    return c == it->second.end() ? std::vector<double>{} : c->second;
  }

 private:
  Summary summary_;
  std::map<std::string, std::map<std::string, std::vector<double>>> counters_;  // name -> counter -> values
};

}  // namespace keypose::bench
