// keypose batch: discovery, shards, skip-existing, --force, summaries, --merge, exit codes; run
// in-process on a scratch folder with a few small real files and one broken file.
// Its command-line cases, moved here from tests/batch/batch_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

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

#include "input_guard.h"
#include "keypose/batch.h"
#include "keypose/io.h"
#include "keypose/scene.h"
#include "keypose/version.h"
#include "keypose/workspace.h"

#include "batch/batch_support.h"
#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kBrokenBvh;
using test::make_batch_fixture;

namespace fs = std::filesystem;
using Json = nlohmann::json;

// The summary.csv rows (header dropped) as {result -> status}.
std::map<std::string, std::string> statuses(const fs::path& csv) {
  std::map<std::string, std::string> out;
  std::istringstream in(test::slurp(csv));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(
      line,
      "file,result,status,frames,keys,ratio_pct,paper_E,position_mean_cm,position_max_cm,slide_cm_per_s,"
      "max_contact_error_cm,time_ms,error");
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (cells.size() >= 3) out[cells[1]] = cells[2];
  }
  return out;
}

// Files whose name starts with '.' (write_file_atomic's temporaries) anywhere under dir.
std::size_t hidden_files(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    n += e.path().filename().string().starts_with(".") ? 1 : 0;
  return n;
}

const std::set<std::string> kGood = {"in/small/09_02.bvh.json", "in/small/rotation_first_root.bvh.json",
                                     "in/other/bvh_test2.bvh.json"};

TEST(BatchLibrary, ParseShard) {
  auto s = cli::parse_shard("2/5");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 2u);
  EXPECT_EQ(s->count, 5u);
  for (const char* bad : {"5/5", "1/0", "1", "a/2", "1/2x", "-1/2", "/2", "1/"}) {
    SCOPED_TRACE(bad);
    auto r = cli::parse_shard(bad);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  }
}

// The folder search takes every format keypose reads, in any letter case, and only those; the
// help of `keypose batch` names the same list.
TEST(BatchLibrary, FoldersYieldEveryReadableFormatAndTheHelpNamesThem) {
  for (std::string_view ext : kBatchMotionExtensions) {
    std::string upper(ext);
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    EXPECT_TRUE(is_batch_motion_file("walk" + std::string(ext))) << ext;
    EXPECT_TRUE(is_batch_motion_file("walk" + upper)) << upper;
    if (ext != ".bvh" && ext != ".amc") {
      EXPECT_TRUE(scene_format_of("walk" + std::string(ext)).has_value()) << ext;
    }
  }
  for (const char* other : {"walk.asf", "walk.json", "walk.glb.part", "walk", "walk.obj", "walk.csv"}) {
    EXPECT_FALSE(is_batch_motion_file(other)) << other;
  }
  const auto help = test::run_cli({"batch", "--help"});
  ASSERT_EQ(help.code, 0) << help.err;
  EXPECT_NE(help.out.find("every motion file (.bvh .amc .fbx .gltf .glb .dae .x) under the inputs"),
            std::string::npos)
      << help.out;
}

// The per-file job is the library's (run_batch_file): without an output folder it writes nothing
// and returns the row `keypose batch` lists for the same file and options (keypose.dask's row);
// with one it writes the result and, run again, skips it.
TEST(BatchLibrary, FileJobIsTheCliRowAndSkipsWhatIsDone) {
  KEYPOSE_REQUIRE_DATA(data);
  auto f = make_batch_fixture(data, "batch_file_job");
  ASSERT_TRUE(f);
  const std::vector<BatchInput> inputs{{f->in / "small/09_02.bvh", "09_02.bvh"},
                                       {f->in / "broken.bvh", "broken.bvh"}};
  BatchJobOptions job;
  job.extract.budget = KeyBudget::keys(12);
  Workspace workspace;
  std::vector<BatchRow> rows;
  for (const BatchInput& in : inputs) rows.push_back(run_batch_file(in, job, workspace));
  EXPECT_EQ(std::distance(fs::directory_iterator(f->root), fs::directory_iterator()), 1);  // only in/
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].status, "ok");
  EXPECT_EQ(rows[0].keys, 12u);
  EXPECT_EQ(rows[0].frames, 130u);
  EXPECT_EQ(rows[1].status, "error");
  EXPECT_NE(rows[1].error.find("broken.bvh:5:"), std::string::npos) << rows[1].error;

  const fs::path out = f->root / "out";
  auto r = test::run_cli({"batch", inputs[0].path.string(), inputs[1].path.string(), "-o", out.string(),
                          "--keys", "12", "--jobs", "1"});
  EXPECT_EQ(r.code, 2) << r.err;
  const Json listed = Json::parse(test::slurp(out / "summary.json"))["results"];
  ASSERT_EQ(listed.size(), 2u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    Json mine = Json::parse(batch_row_json(rows[i]));
    Json cli = listed[i];
    EXPECT_GT(mine["time_ms"].get<double>(), 0.0);
    mine.erase("time_ms");  // measured by each run
    cli.erase("time_ms");
    EXPECT_EQ(mine, cli) << i;
  }

  // With the CLI's output folder and options the job finds the CLI's result current: skipped.
  job.output_dir = out;
  EXPECT_TRUE(check_batch_results_current(inputs, job));
  const BatchRow again = run_batch_file(inputs[0], job, workspace);
  EXPECT_EQ(again.status, "skipped");
  EXPECT_EQ(again.paper_E, rows[0].paper_E);
  EXPECT_EQ(again.file, inputs[0].path.string());
  EXPECT_EQ(hidden_files(out), 0u);
}

TEST(BatchCli, BadFileIsReportedTheRestGoesOnAndRerunsSkip) {
  KEYPOSE_REQUIRE_DATA(data);
  auto f = make_batch_fixture(data, "batch_cli");
  ASSERT_TRUE(f);
  const fs::path out = f->root / "out";
  auto r = test::run_cli({"batch", f->in.string(), "-o", out.string(), "--jobs", "2"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("keypose: error: " + (f->in / "broken.bvh").string() + ":5:"), std::string::npos)
      << r.err;
  auto st = statuses(out / "summary.csv");
  ASSERT_EQ(st.size(), 4u);
  EXPECT_EQ(st["in/broken.bvh.json"], "error");
  for (const auto& g : kGood) EXPECT_EQ(st[g], "ok") << g;
  for (const auto& g : kGood) EXPECT_TRUE(fs::exists(out / g)) << g;
  EXPECT_TRUE(fs::exists(out / "in/broken.bvh.error.json"));
  EXPECT_FALSE(fs::exists(out / "in/broken.bvh.json"));
  EXPECT_EQ(hidden_files(out), 0u);

  // summary.json agrees, with the numbers of the result files.
  const Json sj = Json::parse(test::slurp(out / "summary.json"));
  EXPECT_EQ(sj["files"], 4);
  EXPECT_EQ(sj["ok"], 3);
  EXPECT_EQ(sj["failed"], 1);
  const Json walk = Json::parse(test::slurp(out / "in/small/09_02.bvh.json"));
  bool found = false;
  for (const auto& row : sj["results"]) {
    if (row["result"] != "in/small/09_02.bvh.json") continue;
    found = true;
    EXPECT_EQ(row["frames"], walk["frames"]);
    EXPECT_EQ(row["frames"], 130);  // 131 in the file, T-pose frame 0 skipped
    EXPECT_EQ(row["keys"], walk["key_count"]);
    EXPECT_DOUBLE_EQ(row["paper_E"].get<double>(), walk["error"]["paper_E"].get<double>());
    EXPECT_DOUBLE_EQ(row["slide_cm_per_s"].get<double>(),
                     walk["error"]["foot_slide"]["reconstruction_cm_per_s"].get<double>());
    EXPECT_DOUBLE_EQ(row["max_contact_error_cm"].get<double>(),
                     walk["error"]["foot_slide"]["max_contact_error_cm"].get<double>());
  }
  EXPECT_TRUE(found);

  // Second run: everything good is skipped, the broken file fails again.
  r = test::run_cli({"batch", f->in.string(), "-o", out.string(), "--jobs", "2"});
  EXPECT_EQ(r.code, 2);
  st = statuses(out / "summary.csv");
  for (const auto& g : kGood) EXPECT_EQ(st[g], "skipped") << g;
  EXPECT_EQ(st["in/broken.bvh.json"], "error");

  // One result deleted: only that one is recomputed; the summary still lists all.
  fs::remove(out / "in/small/rotation_first_root.bvh.json");
  const auto walk_time = fs::last_write_time(out / "in/small/09_02.bvh.json");
  r = test::run_cli({"batch", f->in.string(), "-o", out.string(), "--jobs", "1"});
  EXPECT_EQ(r.code, 2);
  st = statuses(out / "summary.csv");
  EXPECT_EQ(st["in/small/rotation_first_root.bvh.json"], "ok");
  EXPECT_EQ(st["in/small/09_02.bvh.json"], "skipped");
  EXPECT_EQ(st["in/other/bvh_test2.bvh.json"], "skipped");
  EXPECT_EQ(fs::last_write_time(out / "in/small/09_02.bvh.json"), walk_time);
  EXPECT_TRUE(fs::exists(out / "in/small/rotation_first_root.bvh.json"));

  // --force recomputes everything; once the broken file is fixed the run exits 0 and its error
  // record is gone.
  fs::copy_file(data / "other/full_precision_frame_time.bvh", f->in / "broken.bvh",
                fs::copy_options::overwrite_existing);
  r = test::run_cli({"batch", f->in.string(), "-o", out.string(), "--force"});
  EXPECT_EQ(r.code, 0) << r.err;
  st = statuses(out / "summary.csv");
  for (const auto& [name, status] : st) EXPECT_EQ(status, "ok") << name;
  EXPECT_FALSE(fs::exists(out / "in/broken.bvh.error.json"));
  EXPECT_EQ(hidden_files(out), 0u);
}

TEST(BatchCli, ResultIsTheExtractJson) {
  KEYPOSE_REQUIRE_DATA(data);
  const fs::path root = test::scratch_dir("batch_same_json");
  const fs::path file = data / "cmu/09_02.bvh";
  auto b = test::run_cli({"batch", file.string(), "-o", (root / "out").string(), "--alpha", "0.9"});
  ASSERT_EQ(b.code, 0) << b.err;
  auto e = test::run_cli({"extract", file.string(), "--json", "--alpha", "0.9"});
  ASSERT_EQ(e.code, 0) << e.err;
  Json from_batch = Json::parse(test::slurp(root / "out/09_02.bvh.json"));
  Json from_extract = Json::parse(e.out);
  ASSERT_TRUE(from_batch.contains("batch_time_ms"));
  // What made the result: the version and every option (docs/batch.md, "Reruns").
  ASSERT_TRUE(from_batch.contains("run"));
  EXPECT_EQ(from_batch["run"]["keypose_version"], kVersion);
  EXPECT_EQ(from_batch["run"]["options"]["method"], "cosine");
  EXPECT_EQ(from_batch["run"]["options"]["selector"]["alpha"], 0.9);
  EXPECT_EQ(from_batch["run"]["options"]["budget"]["kind"], "none");
  from_batch.erase("run");
  for (Json* j : {&from_batch, &from_extract}) {
    j->erase("batch_time_ms");
    j->erase("timing_ms");  // wall-clock times differ from run to run
  }
  EXPECT_EQ(from_batch, from_extract);

  // With --angles both carry the same angular errors per joint.
  auto ba = test::run_cli({"batch", file.string(), "-o", (root / "angles").string(), "--angles"});
  ASSERT_EQ(ba.code, 0) << ba.err;
  auto ea = test::run_cli({"extract", file.string(), "--json", "--angles"});
  ASSERT_EQ(ea.code, 0) << ea.err;
  const Json batch_angles = Json::parse(test::slurp(root / "angles/09_02.bvh.json"))["error"];
  const Json extract_angles = Json::parse(ea.out)["error"];
  ASSERT_TRUE(batch_angles.contains("joint_angles"));
  EXPECT_EQ(batch_angles["joint_angles"], extract_angles["joint_angles"]);
  EXPECT_EQ(batch_angles["angle_max_deg"], extract_angles["angle_max_deg"]);
}

TEST(BatchCli, ShardsCoverEveryFileOnceAndMergeIntoOneSummary) {
  KEYPOSE_REQUIRE_DATA(data);
  auto f = make_batch_fixture(data, "batch_shards");
  ASSERT_TRUE(f);
  std::multiset<std::string> results;
  std::vector<std::string> merge_args{"batch", "--merge"};
  for (int i = 0; i < 3; ++i) {
    const fs::path out = f->root / ("out" + std::to_string(i));
    auto r =
        test::run_cli({"batch", f->in.string(), "-o", out.string(), "--shard", std::to_string(i) + "/3"});
    EXPECT_TRUE(r.code == 0 || r.code == 2) << r.err;
    EXPECT_TRUE(fs::exists(out / ("summary.shard-" + std::to_string(i) + "-of-3.csv")));
    for (const auto& [name, status] : statuses(out / ("summary.shard-" + std::to_string(i) + "-of-3.csv")))
      results.insert(name);
    merge_args.push_back(out.string());
  }
  EXPECT_EQ(results.size(), 4u);
  for (const auto& g : kGood) EXPECT_EQ(results.count(g), 1u) << g;
  EXPECT_EQ(results.count("in/broken.bvh.json"), 1u);

  merge_args.insert(merge_args.end(), {"-o", (f->root / "merged").string()});
  auto m = test::run_cli(merge_args);
  ASSERT_EQ(m.code, 2) << m.err;  // the merged results hold broken.bvh's failure
  auto st = statuses(f->root / "merged/summary.csv");
  EXPECT_EQ(st.size(), 4u);
  for (const auto& g : kGood) EXPECT_EQ(st[g], "ok") << g;
  EXPECT_EQ(st["in/broken.bvh.json"], "error");
}

TEST(BatchCli, UsageErrors) {
  KEYPOSE_REQUIRE_DATA(data);
  const fs::path root = test::scratch_dir("batch_usage");
  const std::string file = (data / "other/rotation_first_root.bvh").string();
  EXPECT_EQ(test::run_cli({"batch", file, "-o", (root / "o").string(), "--shard", "3/3"}).code, 1);
  EXPECT_EQ(test::run_cli({"batch", file, "-o", (root / "o").string(), "--jobs", "0"}).code, 1);
  EXPECT_EQ(test::run_cli({"batch", file}).code, 1);
  EXPECT_EQ(test::run_cli({"batch", file, "-o", (root / "o").string(), "--alpha", "1.5"}).code, 1);
  EXPECT_EQ(test::run_cli({"batch", (root / "missing").string(), "-o", (root / "o").string()}).code, 2);
}

// A rerun with other options never reuses the first run's results (issue 16 item 2): it is
// refused before any work, naming the file, the field and --force; --force recomputes; merging
// folders of different options is refused the same way.
TEST(BatchCli, RerunWithOtherOptionsIsRefusedUnlessForced) {
  KEYPOSE_REQUIRE_DATA(data);
  const fs::path root = test::scratch_dir("batch_rerun_options");
  const std::string file = (data / "cmu/09_02.bvh").string();
  const std::string out = (root / "out").string();
  auto first = test::run_cli({"batch", file, "-o", out});
  ASSERT_EQ(first.code, 0) << first.err;
  auto same = test::run_cli({"batch", file, "-o", out});
  ASSERT_EQ(same.code, 0) << same.err;
  EXPECT_NE(same.out.find("0 done, 1 skipped"), std::string::npos) << same.out;
  auto other = test::run_cli({"batch", file, "-o", out, "--method", "uniform", "--keys", "10"});
  EXPECT_EQ(other.code, 1);
  EXPECT_NE(other.err.find("09_02.bvh.json: this result was made with other options"), std::string::npos)
      << other.err;
  EXPECT_NE(other.err.find("options.method: \"cosine\" in the result, \"uniform\" now"), std::string::npos)
      << other.err;
  EXPECT_NE(other.err.find("--force"), std::string::npos) << other.err;
  EXPECT_EQ(Json::parse(test::slurp(root / "out/09_02.bvh.json"))["method"], "cosine")
      << "the refused run changed nothing";
  auto forced = test::run_cli({"batch", file, "-o", out, "--method", "uniform", "--keys", "10", "--force"});
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_EQ(Json::parse(test::slurp(root / "out/09_02.bvh.json"))["key_count"], 10);
  // A result without a run record (written before results recorded options) counts as different.
  Json old = Json::parse(test::slurp(root / "out/09_02.bvh.json"));
  old.erase("run");
  { std::ofstream(root / "out/09_02.bvh.json") << old.dump(2); }
  auto unrecorded = test::run_cli({"batch", file, "-o", out, "--method", "uniform", "--keys", "10"});
  EXPECT_EQ(unrecorded.code, 1);
  EXPECT_NE(unrecorded.err.find("did not record its options"), std::string::npos) << unrecorded.err;
  // --merge of two folders made with different options.
  auto a = test::run_cli({"batch", file, "-o", (root / "a").string()});
  auto b = test::run_cli({"batch", file, "-o", (root / "b").string(), "--alpha", "0.9"});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  auto merged = test::run_cli(
      {"batch", "--merge", (root / "a").string(), (root / "b").string(), "-o", (root / "m").string()});
  EXPECT_EQ(merged.code, 1);
  EXPECT_NE(merged.err.find("options.selector.alpha: 0.95 in the result, 0.9 now"), std::string::npos)
      << merged.err;
  auto merged_forced = test::run_cli({"batch", "--merge", (root / "a").string(), (root / "b").string(), "-o",
                                      (root / "m").string(), "--force"});
  EXPECT_EQ(merged_forced.code, 0) << merged_forced.err;
}

}  // namespace
}  // namespace keypose
