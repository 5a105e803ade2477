// Leading synthetic frames (keypose/tpose.h): the T-pose and all-zero bind poses that copies of the
// CMU BVH put before the capture. Hand-made variants of the shared files (frames prepended in
// memory), the shared files themselves (nothing new fires), the cosine method on all-zero
// feature vectors, and what info / extract report.
// Its command-line cases, moved here from tests/core/synthetic_frames_test.cpp so that only tests/cli links
// the CLI (they run it in-process); the library cases stay there.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/select.h"
#include "keypose/tpose.h"

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::with_zero_frames;
using test::zero_root_position;

TEST(SyntheticFramesData, InfoAndExtractReportThem) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion(dir / "cmu/09_02.bvh");
  ASSERT_TRUE(loaded);
  Motion variant = with_zero_frames(loaded->motion, 1, 1);
  zero_root_position(variant, 0);
  const auto scratch = test::scratch_dir("synthetic_frames");
  const auto file = (scratch / "09_02_bind.bvh").string();
  ASSERT_TRUE(write_bvh(variant, file));
  const auto info = test::run_cli({"info", "--json", file});
  ASSERT_EQ(info.code, 0) << info.err;
  const auto ij = nlohmann::json::parse(info.out);
  EXPECT_EQ(ij.at("tpose_frame"), 0);
  EXPECT_EQ(ij.at("leading_synthetic_frames"),
            nlohmann::json::parse(R"([{"frame":0,"kind":"t-pose"},{"frame":1,"kind":"all-zero"}])"));
  const auto info_text = test::run_cli({"info", file});
  EXPECT_NE(info_text.out.find("synthetic:    0 t-pose, 1 all-zero\n"), std::string::npos) << info_text.out;
  const auto ex = test::run_cli({"extract", "--json", file});
  ASSERT_EQ(ex.code, 0) << ex.err;
  const auto ej = nlohmann::json::parse(ex.out);
  EXPECT_EQ(ej.at("skipped_frames"), nlohmann::json::parse("[0, 1]"));
  EXPECT_EQ(ej.at("first_frame"), 2);
  EXPECT_EQ(ej.at("leading_synthetic_frames"), ij.at("leading_synthetic_frames"));
  const auto text = test::run_cli({"extract", file});
  EXPECT_NE(text.out.find("(skipped frames 0 t-pose, 1 all-zero)"), std::string::npos) << text.out;
  const auto kept = test::run_cli({"extract", "--json", "--keep-tpose", file});
  ASSERT_EQ(kept.code, 0) << kept.err;
  const auto kj = nlohmann::json::parse(kept.out);
  EXPECT_EQ(kj.at("skipped_frames"), nlohmann::json::array());
  EXPECT_EQ(kj.at("leading_synthetic_frames").size(), 2u);
  // The original file: one T-pose frame, as before.
  const auto plain = test::run_cli({"extract", "--json", (dir / "cmu/09_02.bvh").string()});
  const auto pj = nlohmann::json::parse(plain.out);
  EXPECT_EQ(pj.at("leading_synthetic_frames"), nlohmann::json::parse(R"([{"frame":0,"kind":"t-pose"}])"));
  EXPECT_EQ(pj.at("skipped_frames"), nlohmann::json::parse("[0]"));
  std::filesystem::remove_all(scratch);
}

}  // namespace
}  // namespace keypose
