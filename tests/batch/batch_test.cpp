// keypose batch: discovery, shards, skip-existing, --force, summaries, --merge, exit codes; run
// in-process on a scratch folder with a few small real files and one broken file.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "batch/batch_support.h"
#include "keypose/batch.h"
#include "keypose/io.h"
#include "keypose/scene.h"
#include "keypose/version.h"
#include "keypose/workspace.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kBrokenBvh;
using test::make_batch_fixture;

namespace fs = std::filesystem;
using Json = nlohmann::json;

TEST(BatchLibrary, DiscoverySortsNamesAndDeduplicates) {
  KEYPOSE_REQUIRE_DATA(data);
  auto f = make_batch_fixture(data, "batch_discover");
  ASSERT_TRUE(f);
  // A second root with the same folder name gets its own label; a file reached twice is kept once.
  fs::create_directories(f->root / "b" / "in");
  std::ofstream(f->root / "b/in/x.BVH") << kBrokenBvh;
  const std::vector<fs::path> inputs{f->in, f->root / "b/in", f->in / "small/09_02.bvh"};
  auto found = discover_inputs(inputs);
  ASSERT_TRUE(found) << found.error().located_message();
  std::vector<std::string> names;
  for (const auto& i : *found) names.push_back(i.name);
  EXPECT_EQ(names, (std::vector<std::string>{"in/broken.bvh", "in/other/bvh_test2.bvh", "in/small/09_02.bvh",
                                             "in/small/rotation_first_root.bvh", "in-2/x.BVH"}));
  const std::vector<fs::path> missing{f->root / "nope"};
  auto none = discover_inputs(missing);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::kIo);
}

TEST(BatchLibrary, LargestFirstOrderKeepsTiesAndMissingFilesInSortedOrder) {
  const fs::path dir = fs::temp_directory_path() / "keypose_largest_first";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto file = [&](const char* name, std::size_t bytes) {
    std::ofstream(dir / name) << std::string(bytes, 'x');
    return BatchInput{dir / name, name};
  };
  const std::vector<BatchInput> inputs{file("a", 10),  file("b", 300), BatchInput{dir / "gone", "gone"},
                                       file("c", 300), file("d", 0),   file("e", 20)};
  EXPECT_EQ(largest_first_order(inputs), (std::vector<std::size_t>{1, 3, 5, 0, 2, 4}));
  EXPECT_TRUE(largest_first_order({}).empty());
  fs::remove_all(dir);
}

// One job takes the files largest first too (its workspace is then sized by the first file); the
// rows keep the sorted order. Files that fail to parse, so that no data is needed.
TEST(BatchLibrary, OneJobTakesTheLargestFirstAndKeepsTheRowsSorted) {
  const fs::path dir = test::scratch_dir("keypose_one_job_order");
  const auto file = [&](const char* name, std::size_t bytes) {
    std::ofstream(dir / name) << "HIERARCHY\n" << std::string(bytes, '#');
    return BatchInput{dir / name, name};
  };
  const std::vector<BatchInput> inputs{file("a.bvh", 10), file("b.bvh", 300), file("c.bvh", 20)};
  std::vector<std::string> taken;
  const auto rows = run_batch_files(inputs, {}, 1, [&](const BatchRow& row) { taken.push_back(row.file); });
  EXPECT_EQ(taken, (std::vector<std::string>{inputs[1].path.string(), inputs[2].path.string(),
                                             inputs[0].path.string()}));
  ASSERT_EQ(rows.size(), std::size_t{3});
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].file, inputs[i].path.string());
    EXPECT_EQ(rows[i].status, "error");
  }
  fs::remove_all(dir);
}

TEST(BatchLibrary, ShardsPartitionTheSortedList) {
  std::vector<BatchInput> all;
  for (int i = 0; i < 11; ++i) all.push_back({fs::path(std::to_string(i)), std::to_string(i)});
  for (std::size_t n : {1u, 2u, 3u, 4u, 11u, 13u}) {
    SCOPED_TRACE(n);
    std::multiset<std::string> seen;
    std::size_t smallest = all.size();
    std::size_t largest = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto part = select_shard(all, Shard{i, n});
      smallest = std::min(smallest, part.size());
      largest = std::max(largest, part.size());
      for (const auto& p : part) seen.insert(p.name);
    }
    EXPECT_EQ(seen.size(), all.size());
    for (const auto& a : all) EXPECT_EQ(seen.count(a.name), 1u);
    EXPECT_LE(largest - smallest, 1u);
  }
}

TEST(BatchLibrary, RunParallelRunsEveryIndexOnce) {
  for (std::size_t jobs : {1u, 2u, 5u}) {
    std::vector<int> hits(37, 0);
    std::size_t last_tick = 0;
    run_parallel(
        hits.size(), jobs, [&](std::size_t i) { ++hits[i]; }, [&](std::size_t done) { last_tick = done; });
    EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), 37);
    EXPECT_EQ(last_tick, 37u);
  }
}

// batch_row_json is the entry of summary.json (what keypose.dask returns per file); an error row
// keeps its message and time and has no numbers.
TEST(BatchLibrary, RowJsonIsTheSummaryEntry) {
  BatchRow ok;
  ok.file = "in/a.bvh";
  ok.result = "in/a.bvh.json";
  ok.status = "ok";
  ok.frames = 10;
  ok.keys = 3;
  ok.ratio_pct = 30;
  ok.paper_E = 1.25;
  ok.slide_cm_per_s = 0.5;
  ok.time_ms = 2;
  const BatchRow failed = batch_error_row("in/b.bvh", "in/b.bvh.json", "in/b.bvh:3:1: no ROOT", 4.5);
  EXPECT_EQ(failed.status, "error");
  EXPECT_EQ(failed.error, "in/b.bvh:3:1: no ROOT");
  EXPECT_EQ(failed.time_ms, 4.5);
  EXPECT_FALSE(failed.frames || failed.keys || failed.paper_E || failed.output_failed);
  const std::vector<BatchRow> rows{ok, failed};
  const Json summary = Json::parse(batch_summary_json(rows));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(Json::parse(batch_row_json(rows[i])), summary["results"][i]) << i;
  }
  EXPECT_EQ(batch_row_json(failed),
            "{\"file\":\"in/b.bvh\",\"result\":\"in/b.bvh.json\",\"status\":\"error\",\"frames\":null,"
            "\"keys\":null,\"ratio_pct\":null,\"paper_E\":null,\"position_mean_cm\":null,\"position_max_cm\":"
            "null,\"slide_cm_per_s\":null,\"max_contact_error_cm\":null,\"time_ms\":4.5,\"error\":"
            "\"in/b.bvh:3:1: no ROOT\"}");
}

// The run record, the staleness rule and the merge (batch.h): another option set is refused by
// name, before any work, and two runs are merged only when their records agree (or on request).
TEST(BatchLibrary, RunRecordStalenessAndMerge) {
  KEYPOSE_REQUIRE_DATA(data);
  auto f = make_batch_fixture(data, "batch_record");
  ASSERT_TRUE(f);
  const std::vector<BatchInput> inputs{{f->in / "small/rotation_first_root.bvh", "a.bvh"},
                                       {f->in / "broken.bvh", "b.bvh"}};
  BatchJobOptions job;
  job.output_dir = f->root / "one";
  const Json record = Json::parse(batch_run_record(job));
  EXPECT_EQ(record["keypose_version"], kVersion);
  EXPECT_EQ(record["options"]["method"], "cosine");
  EXPECT_EQ(record["load"]["fps"], nullptr);
  EXPECT_EQ(record["gltf"], false);
  Workspace workspace;
  for (const BatchInput& in : inputs) (void)run_batch_file(in, job, workspace);
  const Json result = Json::parse(test::slurp(job.output_dir / "a.bvh.json"));
  EXPECT_EQ(result["run"]["options"], record["options"]);
  EXPECT_TRUE(result["run"].contains("input"));
  EXPECT_TRUE(fs::exists(job.output_dir / "b.bvh.error.json"));

  BatchJobOptions other = job;
  other.extract.method = "uniform";
  other.extract.budget = KeyBudget::keys(3);
  auto stale = check_batch_results_current(inputs, other);
  ASSERT_FALSE(stale);
  EXPECT_EQ(stale.error().code, ErrorCode::kMismatch);
  EXPECT_NE(stale.error().message.find("a.bvh.json: this result was made with other options"),
            std::string::npos)
      << stale.error().message;
  EXPECT_NE(stale.error().message.find("\"cosine\" in the result, \"uniform\" now"), std::string::npos)
      << stale.error().message;
  other.recompute = true;
  EXPECT_TRUE(check_batch_results_current(inputs, other));

  // A second run of the same options into another folder merges; one of other options does not.
  BatchJobOptions two = job;
  two.output_dir = f->root / "two";
  (void)run_batch_file({f->in / "other/bvh_test2.bvh", "c.bvh"}, two, workspace);
  const std::vector<fs::path> folders{job.output_dir, two.output_dir};
  auto merged = merge_batch_results(folders, false);
  ASSERT_TRUE(merged) << merged.error().message;
  ASSERT_EQ(merged->size(), 3u);
  EXPECT_EQ((*merged)[0].result, "a.bvh.json");
  EXPECT_EQ((*merged)[0].status, "ok");
  EXPECT_EQ((*merged)[1].status, "error");
  EXPECT_EQ((*merged)[2].result, "c.bvh.json");
  other.output_dir = f->root / "three";
  (void)run_batch_file({f->in / "other/bvh_test2.bvh", "d.bvh"}, other, workspace);
  const std::vector<fs::path> mixed{job.output_dir, other.output_dir};
  auto refused = merge_batch_results(mixed, false);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kMismatch);
  EXPECT_TRUE(merge_batch_results(mixed, true));
  const std::vector<fs::path> missing{f->root / "none"};
  auto none = merge_batch_results(missing, false);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::kIo);
}

}  // namespace
}  // namespace keypose

namespace keypose {
namespace {}  // namespace
}  // namespace keypose
