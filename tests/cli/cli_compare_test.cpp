// keypose compare, and the position error / --max-error of keypose extract, run in-process.

#include <gtest/gtest.h>

#include <algorithm>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

TEST(CliCompare, EveryMethodAtTheCosineCountOnTheWalk) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_01.bvh").string();
  auto r =
      test::run_cli({"compare", file, "--json", "--methods", "cosine,uniform,curve,kmeans,greedy,optimal"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["file"], file);
  EXPECT_EQ(j["keys"], 20);  // the paper's walk: 20 keys at alpha 0.95
  EXPECT_EQ(j["keys_from"], "cosine at alpha 0.95");
  EXPECT_EQ(j["frames"], 343);
  // The cosine row is the run at alpha that set the count (not a bisection to it): extract's keys.
  auto alone = test::run_cli({"extract", file, "--json"});
  ASSERT_EQ(alone.code, 0) << alone.err;
  EXPECT_EQ(j["methods"][0]["method"], "cosine");
  EXPECT_EQ(j["methods"][0]["keys"], nlohmann::json::parse(alone.out)["keys"]);
  ASSERT_EQ(j["methods"].size(), 6u);
  double optimal_E = -1;
  for (const auto& m : j["methods"]) {
    EXPECT_EQ(m["key_count"], 20) << m["method"];
    for (const char* field : {"paper_E", "position_mean_cm", "position_max_cm", "time_ms"}) {
      ASSERT_TRUE(m.contains(field)) << field;
      EXPECT_GE(m[field].get<double>(), 0.0);
    }
    EXPECT_LE(m["position_mean_cm"].get<double>(), m["position_max_cm"].get<double>());
    // The foot slide of each row, as extract measures it for the same keys.
    ASSERT_TRUE(m["foot_slide"].is_object()) << m["method"];
    EXPECT_GT(m["foot_slide"]["reconstruction_cm_per_s"].get<double>(), 0.0);
    EXPECT_LE(m["foot_slide"]["max_contact_error_cm"].get<double>(), m["position_max_cm"].get<double>());
    EXPECT_EQ(m["keys"].front(), 1);  // file frame of the first analysed frame (T-pose skipped)
    EXPECT_EQ(m["keys"].back(), 343);
    if (m["method"] == "optimal") optimal_E = m["paper_E"].get<double>();
  }
  ASSERT_GE(optimal_E, 0.0);
  for (const auto& m : j["methods"])
    EXPECT_LE(optimal_E, m["paper_E"].get<double>() * (1 + 1e-9)) << m["method"];
}

TEST(CliCompare, KeysOptionAndTextTable) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto r = test::run_cli(
      {"compare", (dir / "cmu/02_03.bvh").string(), "--keys", "8", "--methods", "uniform,optimal"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("optimal"), std::string::npos);
  EXPECT_NE(r.out.find("keys: 8"), std::string::npos);
  auto j = test::run_cli(
      {"compare", (dir / "cmu/02_03.bvh").string(), "--keys", "8", "--methods", "uniform", "--json"});
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_EQ(nlohmann::json::parse(j.out)["keys_from"], "given");  // a count given, not found
}

// --objective position applies to the optimal row only: its mean cm is the lowest of all rows,
// and the other selectors are unaffected.
TEST(CliCompare, OptimalPositionObjective) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_03.bvh").string();
  auto e = test::run_cli({"compare", file, "--keys", "8", "--methods", "uniform,greedy,optimal", "--json"});
  auto p = test::run_cli({"compare", file, "--keys", "8", "--methods", "uniform,greedy,optimal", "--json",
                          "--objective", "position"});
  ASSERT_EQ(e.code, 0) << e.err;
  ASSERT_EQ(p.code, 0) << p.err;
  const auto je = nlohmann::json::parse(e.out);
  const auto jp = nlohmann::json::parse(p.out);
  ASSERT_EQ(jp["methods"].size(), 3u);
  double best_other = 1e300;
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(jp["methods"][i]["keys"], je["methods"][i]["keys"]);  // uniform, greedy unchanged
    best_other = std::min(best_other, jp["methods"][i]["position_mean_cm"].get<double>());
  }
  const auto& opt = jp["methods"][2];
  EXPECT_EQ(opt["method"], "optimal");
  EXPECT_TRUE(opt["params"].contains("position_mean_cm"));
  EXPECT_LE(opt["position_mean_cm"].get<double>(), best_other * (1 + 1e-9));
  EXPECT_LE(opt["position_mean_cm"].get<double>(),
            je["methods"][2]["position_mean_cm"].get<double>() * (1 + 1e-9));
  EXPECT_EQ(test::run_cli({"compare", file, "--objective", "cm"}).code, 1);
}

TEST(CliCompare, Errors) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_03.bvh").string();
  EXPECT_EQ(test::run_cli({"compare", file, "--methods", "nonsense"}).code, 1);
  EXPECT_EQ(test::run_cli({"compare", file, "--keys", "1"}).code, 1);
  EXPECT_EQ(test::run_cli({"compare", file, "--keys", "100000"}).code, 2);
  EXPECT_EQ(test::run_cli({"compare", (dir / "missing.bvh").string()}).code, 2);
}

TEST(CliExtract, PositionErrorInTheJson) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto r = test::run_cli({"extract", (dir / "cmu/02_01.bvh").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& e = j["error"];
  ASSERT_TRUE(e.contains("position_mean_cm"));
  ASSERT_TRUE(e.contains("position_max_cm"));
  ASSERT_TRUE(e.contains("worst"));
  EXPECT_GT(e["position_max_cm"].get<double>(), e["position_mean_cm"].get<double>());
  EXPECT_EQ(e["worst"]["cm"], e["position_max_cm"]);
  EXPECT_GE(e["worst"]["frame"].get<int>(), 1);
}

TEST(CliExtract, MaxErrorBudget) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_01.bvh").string();
  for (const char* method : {"greedy", "optimal"}) {
    auto r = test::run_cli({"extract", file, "--method", method, "--max-error", "2.5", "--json"});
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_LE(j["error"]["position_max_cm"].get<double>(), 2.5) << method;
    EXPECT_LT(j["key_count"].get<int>(), 100) << method;
    EXPECT_EQ(j["params"]["max_error_cm"], 2.5);
    // The budget's own measure and the reported error are one computation.
    EXPECT_EQ(j["params"]["measured_max_cm"], j["error"]["position_max_cm"]) << method;
  }
  EXPECT_EQ(test::run_cli({"extract", file, "--max-error", "2", "--keys", "5"}).code, 1);
  EXPECT_EQ(test::run_cli({"extract", file, "--max-error", "-1"}).code, 1);
}

}  // namespace
}  // namespace keypose
