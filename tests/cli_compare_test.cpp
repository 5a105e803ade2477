// keypose compare, and the position error / --max-error of keypose extract, run in-process.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "test_support.h"

namespace keypose {
namespace {

TEST(CliCompare, EveryMethodAtTheCosineCountOnTheWalk) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = (dir / "cmu/02_01.bvh").string();
  auto r = test::run_cli({"compare", file, "--json", "--methods", "cosine,uniform,curve,kmeans,greedy,optimal"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["file"], file);
  EXPECT_EQ(j["keys"], 20);  // the paper's walk: 20 keys at alpha 0.95
  EXPECT_EQ(j["frames"], 343);
  ASSERT_EQ(j["methods"].size(), 6u);
  double optimal_E = -1;
  for (const auto& m : j["methods"]) {
    EXPECT_EQ(m["key_count"], 20) << m["method"];
    for (const char* field : {"paper_E", "position_mean_cm", "position_max_cm", "time_ms"}) {
      ASSERT_TRUE(m.contains(field)) << field;
      EXPECT_GE(m[field].get<double>(), 0.0);
    }
    EXPECT_LE(m["position_mean_cm"].get<double>(), m["position_max_cm"].get<double>());
    EXPECT_EQ(m["keys"].front(), 1);  // file frame of the first analysed frame (T-pose skipped)
    EXPECT_EQ(m["keys"].back(), 343);
    if (m["method"] == "optimal") optimal_E = m["paper_E"].get<double>();
  }
  ASSERT_GE(optimal_E, 0.0);
  for (const auto& m : j["methods"]) EXPECT_LE(optimal_E, m["paper_E"].get<double>() * (1 + 1e-9)) << m["method"];
}

TEST(CliCompare, KeysOptionAndTextTable) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto r = test::run_cli({"compare", (dir / "cmu/02_03.bvh").string(), "--keys", "8", "--methods", "uniform,optimal"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("optimal"), std::string::npos);
  EXPECT_NE(r.out.find("keys: 8"), std::string::npos);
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
  }
  EXPECT_EQ(test::run_cli({"extract", file, "--max-error", "2", "--keys", "5"}).code, 1);
  EXPECT_EQ(test::run_cli({"extract", file, "--max-error", "-1"}).code, 1);
}

}  // namespace
}  // namespace keypose
