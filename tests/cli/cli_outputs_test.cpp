// Output paths of the commands with several outputs (docs/cli.md, "Conventions"): one file named
// twice, in any spelling, is a usage error before any work, and nothing is written. Runs on the
// committed fixtures (no ../shared/data needed).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/cli_support.h"
#include "output_paths.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kCanonical;

namespace fs = std::filesystem;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Every pair of extract's outputs, each spelled two ways: exit 1, both options named, no file.
TEST(CliOutputs, ExtractRefusesEveryPairOfOutputsNamingOneFile) {
  const fs::path dir = test::scratch_dir("cli_outputs_pairs");
  const std::vector<std::string> options = {"-o", "--csv", "--write-keys", "--write-reconstruction",
                                            "--write-gltf"};
  const std::string plain = (dir / "same.glb").string();
  const std::string dotted = (dir / "." / "same.glb").string();
  for (std::size_t a = 0; a < options.size(); ++a) {
    for (std::size_t b = a + 1; b < options.size(); ++b) {
      auto r =
          test::run_cli({"extract", kCanonical, "--interp", "slerp", options[a], plain, options[b], dotted});
      EXPECT_EQ(r.code, 1) << options[a] << " " << options[b] << ": " << r.err;
      EXPECT_NE(
          r.err.find(options[a] + " " + plain + " and " + options[b] + " " + dotted + " name the same file"),
          std::string::npos)
          << r.err;
      EXPECT_TRUE(names_in(dir).empty()) << options[a] << " " << options[b];
    }
  }
}

// The two cases, and the spellings: "..", a symbolic link, a hard link of an existing file.
TEST(CliOutputs, SpellingsOfOneFileClash) {
  const fs::path dir = test::scratch_dir("cli_outputs_spellings");
  fs::create_directories(dir / "sub");
  auto extract = [&](const std::vector<std::string>& outputs) {
    std::vector<std::string> args = {"extract", kCanonical};
    args.insert(args.end(), outputs.begin(), outputs.end());
    return test::run_cli(args);
  };
  auto r = extract({"-o", (dir / "x.json").string(), "--csv", (dir / "x.json").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.json"));
  r = extract({"--write-keys", (dir / "k.bvh").string(), "--write-reconstruction",
               (dir / "sub" / ".." / "k.bvh").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err, "keypose: error: --write-keys " + (dir / "k.bvh").string() +
                       " and --write-reconstruction " + (dir / "sub" / ".." / "k.bvh").string() +
                       " name the same file: give each output its own path (run 'keypose extract --help' for "
                       "usage)\n");
  EXPECT_FALSE(fs::exists(dir / "k.bvh"));
  // A link and its (not yet existing) target.
  fs::create_symlink(dir / "target.csv", dir / "link.csv");
  r = extract({"-o", (dir / "link.csv").string(), "--csv", (dir / "target.csv").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  // Two names of one existing file.
  { std::ofstream(dir / "old.json") << "old\n"; }
  fs::create_hard_link(dir / "old.json", dir / "hard.json");
  r = extract({"-o", (dir / "old.json").string(), "--csv", (dir / "hard.json").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(test::slurp(dir / "old.json"), "old\n");  // untouched
  // Different files are fine, and all are written.
  r = extract({"-o", (dir / "r.json").string(), "--csv", (dir / "sub" / "r.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = test::slurp(dir / "sub" / "r.json");
  EXPECT_EQ(csv.substr(0, 17), "key,frame,time_s\n");
  EXPECT_EQ(nlohmann::json::parse(test::slurp(dir / "r.json"))["key_count"],
            std::count(csv.begin(), csv.end(), '\n') - 1);
}

TEST(CliOutputs, RenderRefusesPngNamingItsSvgOrPngOutput) {
  const fs::path dir = test::scratch_dir("cli_outputs_render");
  auto r = test::run_cli(
      {"render", kCanonical, "-o", (dir / "k.png").string(), "--png", (dir / "." / "k.png").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("-o " + (dir / "k.png").string() + " and --png " + (dir / "." / "k.png").string() +
                       " name the same file"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(names_in(dir).empty());
}

// batch: a summary must be neither an input nor the result of one; --merge takes every result,
// also one whose name starts with "summary".
TEST(CliOutputs, BatchSummaryNeverReplacesAnInputOrAResult) {
  const fs::path dir = test::scratch_dir("cli_outputs_batch");
  fs::create_directories(dir / "out");
  fs::copy_file(kCanonical, dir / "summary");  // a motion file named "summary": result summary.json
  auto r = test::run_cli({"batch", (dir / "summary").string(), "-o", (dir / "out").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("the result of " + (dir / "summary").string() + " would be the summary too (" +
                       (dir / "out" / "summary.json").string() + ")"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(names_in(dir / "out").empty());

  { std::ofstream(dir / "out" / "summary.csv") << "not a summary\n"; }
  r = test::run_cli({"batch", (dir / "out" / "summary.csv").string(), "-o", (dir / "out").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("this input would be replaced by the summary"), std::string::npos) << r.err;
  EXPECT_EQ(test::slurp(dir / "out" / "summary.csv"), "not a summary\n");
  fs::remove(dir / "out" / "summary.csv");

  // "x" would remove the error record "x.error.json", which is the result of "x.error".
  fs::copy_file(kCanonical, dir / "x");
  fs::copy_file(kCanonical, dir / "x.error");
  r = test::run_cli(
      {"batch", (dir / "x").string(), (dir / "x.error").string(), "-o", (dir / "out").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("the result of " + (dir / "x.error").string() + " would be the error record of " +
                       (dir / "x").string() + " too"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(names_in(dir / "out").empty());
  // A summary left as a link to an input would be written through: refused.
  fs::create_symlink(dir / "x", dir / "out" / "summary.json");
  r = test::run_cli({"batch", (dir / "x").string(), "-o", (dir / "out").string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("refusing to overwrite the input file"), std::string::npos) << r.err;
  EXPECT_EQ(test::slurp(dir / "x"), test::slurp(kCanonical));
  fs::remove(dir / "out" / "summary.json");

  // With a shard the summaries are summary.shard-0-of-2.*: no clash (the file then fails in its
  // own job, as a motion without .bvh or .amc does).
  r = test::run_cli({"batch", (dir / "summary").string(), "-o", (dir / "out").string(), "--shard", "0/2"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.error.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.shard-0-of-2.json"));

  fs::create_directories(dir / "in");
  fs::copy_file(kCanonical, dir / "in" / "summary_walk.bvh");
  r = test::run_cli({"batch", (dir / "in" / "summary_walk.bvh").string(), "-o", (dir / "run").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir / "run" / "summary_walk.bvh.json"));
  r = test::run_cli({"batch", "--merge", (dir / "run").string(), "-o", (dir / "merged").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto merged = nlohmann::json::parse(test::slurp(dir / "merged" / "summary.json"));
  EXPECT_EQ(merged["files"], 1);  // the result whose name starts with "summary" is counted
  EXPECT_EQ(merged["results"][0]["result"], "summary_walk.bvh.json");
}

TEST(CliOutputs, SummaryFileNames) {
  EXPECT_TRUE(keypose::is_batch_summary_file("summary.csv"));
  EXPECT_TRUE(keypose::is_batch_summary_file("summary.json"));
  EXPECT_TRUE(keypose::is_batch_summary_file("summary.shard-3-of-12.json"));
  EXPECT_TRUE(keypose::is_batch_summary_file("summary.shard-0-of-2.csv"));
  EXPECT_FALSE(keypose::is_batch_summary_file("summary_walk.bvh.json"));
  EXPECT_FALSE(keypose::is_batch_summary_file("cmu/summary.json"));
  EXPECT_FALSE(keypose::is_batch_summary_file("summary.shard--of-2.json"));
  EXPECT_FALSE(keypose::is_batch_summary_file("summary.bvh.json"));
}

}  // namespace
}  // namespace keypose
