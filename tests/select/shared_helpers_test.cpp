// Small pieces shared by several stages: greedy_remove_keys (src/select/common/greedy_removal.h, the loop
// of select_greedy and of select_max_error's greedy), text::iequals (src/core/text.h, keywords
// of the readers), detail::squared_distance (src/select/common/distance.h, kmeans and t-SNE), detail::lloyd
// (src/select/common/lloyd.h, the Lloyd iterations of kmeans and afsa), base64_encode (keypose/io.h).
// Hand-made inputs whose answers are worked out in the comments. rename_fields (keypose/field_names.h): the
// library's option messages with the CLI's and Python's names. The private headers are included by path.

#include "core/text.h"
#include "keypose/field_names.h"
#include "keypose/io.h"
#include "select/common/distance.h"
#include "select/common/greedy_removal.h"
#include "select/common/lloyd.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace keypose {
namespace {

// The cost of removing k is the height of frame k above the chord of its neighbours p and q:
// removing flat frames first keeps the peaks, like an error-driven selector.
struct ChordCost {
  std::vector<double> y;
  int* calls = nullptr;
  double operator()(std::size_t p, std::size_t k, std::size_t q) const {
    if (calls != nullptr) ++*calls;
    const double t = static_cast<double>(k - p) / static_cast<double>(q - p);
    return std::abs(y[k] - (y[p] + t * (y[q] - y[p])));
  }
};

TEST(GreedyRemoval, KeepsTheFramesOffTheChordUntilTheCount) {
  // Peaks at 3 and 7; frames 1, 2, 4, 5, 6, 8 lie on the lines between them.
  const ChordCost cost{{0, 1, 2, 3, 2, 1, 0, 4, 2, 0}};
  // Frames 1, 2, 4, 8, and 5 once 4 is gone (it then lies on the chord 3..6), cost nothing and go
  // first; 3 (3 above the chord 0..6), 6 (3.25 under the chord 3..7) and 7 (4) stay.
  auto keys =
      detail::greedy_remove_keys(cost.y.size(), cost, [](double, std::size_t left) { return left <= 5; });
  EXPECT_EQ(keys, (std::vector<std::size_t>{0, 3, 6, 7, 9}));
  // One more: 3 (cost 3) goes before 6 (3.25) and 7 (4).
  keys = detail::greedy_remove_keys(cost.y.size(), cost, [](double, std::size_t left) { return left <= 4; });
  EXPECT_EQ(keys, (std::vector<std::size_t>{0, 6, 7, 9}));
}

TEST(GreedyRemoval, StopsOnTheCostAndComputesOnlyChangedCosts) {
  int calls = 0;
  const ChordCost cost{{0, 1, 2, 3, 2, 1, 0, 4, 2, 0}, &calls};
  // Remove while the cheapest removal costs at most 3.1: the five zero-cost frames go, then 3
  // (cost 3); then 6 lies 24/7 = 3.43 under the chord 0..7, over the bound: stop.
  auto keys = detail::greedy_remove_keys(cost.y.size(), cost, [](double c, std::size_t) { return c > 3.1; });
  EXPECT_EQ(keys, (std::vector<std::size_t>{0, 6, 7, 9}));
  // 8 interior costs at the start, then only the interior neighbours of each removal: 2 after
  // removing 1, 3 after 2, 3 and 5 after 4, 3 and 6 after 5, 7 after 8, 6 after 3.
  EXPECT_EQ(calls, 8 + 8);
}

TEST(GreedyRemoval, TiesGoToTheEarlierFrame) {
  // Every removal costs the same: keys go from the front, so the last interior one stays.
  auto keys = detail::greedy_remove_keys(
      6, [](std::size_t, std::size_t, std::size_t) { return 1.0; },
      [](double, std::size_t left) { return left <= 3; });
  EXPECT_EQ(keys, (std::vector<std::size_t>{0, 4, 5}));
}

TEST(GreedyRemoval, EndsAreAlwaysKept) {
  const auto never = [](double, std::size_t) { return false; };
  const auto zero = [](std::size_t, std::size_t, std::size_t) { return 0.0; };
  EXPECT_EQ(detail::greedy_remove_keys(7, zero, never), (std::vector<std::size_t>{0, 6}));
  EXPECT_EQ(detail::greedy_remove_keys(2, zero, never), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(detail::greedy_remove_keys(1, zero, never), (std::vector<std::size_t>{0}));
  EXPECT_TRUE(detail::greedy_remove_keys(0, zero, never).empty());
  // Stop at once: nothing removed.
  const auto inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(detail::greedy_remove_keys(
                4, [&](std::size_t, std::size_t, std::size_t) { return inf; },
                [&](double c, std::size_t) { return c == inf; }),
            (std::vector<std::size_t>{0, 1, 2, 3}));
}

TEST(Text, IequalsIgnoresCaseOnly) {
  EXPECT_TRUE(text::iequals("HIERARCHY", "hierarchy"));
  EXPECT_TRUE(text::iequals("Xrotation", "XROTATION"));
  EXPECT_TRUE(text::iequals(":FULLY-SPECIFIED", ":fully-specified"));
  EXPECT_TRUE(text::iequals("", ""));
  EXPECT_FALSE(text::iequals("ROOT", "ROOTS"));
  EXPECT_FALSE(text::iequals("End", "Eno"));
  EXPECT_FALSE(text::iequals("a", ""));
  // Bytes beyond ASCII compare as they are.
  EXPECT_TRUE(text::iequals("\xc3\xa9", "\xc3\xa9"));
  EXPECT_FALSE(text::iequals("\xc3\xa9", "\xc3\x89"));
}

// One quote() for the BVH and the ASF/AMC readers' messages: printable ASCII kept, quotes,
// backslashes and other bytes as \xNN, cut after 40 characters.
TEST(Text, QuoteEscapesAndCuts) {
  EXPECT_EQ(text::quote("Hips"), "\"Hips\"");
  EXPECT_EQ(text::quote(""), "\"\"");
  EXPECT_EQ(text::quote(std::string_view("a\"b\\c\n\x00\xff", 8)), "\"a\\x22b\\x5cc\\x0a\\x00\\xff\"");
  const std::string long_word(41, 'x');
  EXPECT_EQ(text::quote(long_word), "\"" + std::string(40, 'x') + "...\"");
  EXPECT_EQ(text::quote(std::string(40, 'y')), "\"" + std::string(40, 'y') + "\"");
}

TEST(Distance, SquaredDistanceSumsSquaredDifferences) {
  const double a[3] = {1.0, -2.0, 0.5};
  const double b[3] = {4.0, 2.0, 0.5};
  EXPECT_EQ(detail::squared_distance(a, b, 3), 25.0);  // 3^2 + 4^2 + 0
  EXPECT_EQ(detail::squared_distance(a, b, 1), 9.0);
  EXPECT_EQ(detail::squared_distance(a, b, 0), 0.0);
  EXPECT_EQ(detail::squared_distance(b, a, 3), 25.0);
}

// Points 0, 1, 10, 11 on a line, centres 0.5 and 100. Pass 1: every point is nearest 0.5, so
// cluster 1 is empty and takes the point farthest from its centre, 11 (10.5 away); the centres
// move to 11/3 and 11. Pass 2: 10 is nearer 11 (1 away) than 11/3 (6.3); the centres move to
// 0.5 and 10.5. Pass 3 changes nothing and is not counted.
TEST(Lloyd, EmptyClusterTakesTheFarthestPointThenSettles) {
  const std::vector<double> x{0.0, 1.0, 10.0, 11.0};
  std::vector<double> centres{0.5, 100.0};
  const detail::LloydClusters c = detail::lloyd(x.data(), 4, 1, 2, 100, centres);
  EXPECT_EQ(c.label, (std::vector<std::size_t>{0, 0, 1, 1}));
  EXPECT_EQ(c.iterations, 2u);
  EXPECT_EQ(centres, (std::vector<double>{0.5, 10.5}));
}

// Four equal points and three equal centres: every pass puts all points in cluster 0 (ties go to
// the lowest index), then cluster 1 takes point 0 (all distances are 0, the first point of a
// cluster of two or more wins) and cluster 2 point 1 (point 0 is alone now). The next pass moves
// them back, so it never settles and runs max_iterations; every cluster ends with a point.
TEST(Lloyd, EqualPointsKeepEveryClusterFilled) {
  const std::vector<double> x{2.0, -1.0, 2.0, -1.0, 2.0, -1.0, 2.0, -1.0};
  std::vector<double> centres{2.0, -1.0, 2.0, -1.0, 2.0, -1.0};
  const detail::LloydClusters c = detail::lloyd(x.data(), 4, 2, 3, 5, centres);
  EXPECT_EQ(c.label, (std::vector<std::size_t>{1, 2, 0, 0}));
  EXPECT_EQ(c.iterations, 5u);
  EXPECT_EQ(centres, (std::vector<double>{2.0, -1.0, 2.0, -1.0, 2.0, -1.0}));
  // No pass at all: the centres stay and no point has a cluster (labels are k).
  const detail::LloydClusters none = detail::lloyd(x.data(), 4, 2, 3, 0, centres);
  EXPECT_EQ(none.label, (std::vector<std::size_t>{3, 3, 3, 3}));
  EXPECT_EQ(none.iterations, 0u);
}

// base64_encode (keypose/io.h: a .gltf's data: URI, the report's embedded .glb): the test
// vectors of RFC 4648, section 10, and bytes beyond ASCII.
TEST(FieldNames, WholeNamesOnly) {
  static constexpr FieldName kNames[] = {
      {"max_deg", "--max-angle"}, {"method", "--method"}, {"unit.user_cm_per_unit", "--unit-cm"}};
  EXPECT_EQ(rename_fields("an angle budget (max_deg) needs method optimal, not greedy", kNames),
            "an angle budget (--max-angle) needs --method optimal, not greedy");
  // Part of a longer name (budget.max_deg, max_degrees, methods) is not the field; a sentence's
  // full stop ends a name; a dotted field is one name.
  EXPECT_EQ(rename_fields("budget.max_deg, max_degrees and methods stay; max_deg.", kNames),
            "budget.max_deg, max_degrees and methods stay; --max-angle.");
  EXPECT_EQ(rename_fields("unit.user_cm_per_unit must be > 0, got -1", kNames),
            "--unit-cm must be > 0, got -1");
  EXPECT_EQ(rename_fields("max_deg", kNames), "--max-angle");
  EXPECT_EQ(rename_fields("", kNames), "");
  EXPECT_EQ(rename_fields("no field here", {}), "no field here");
}

TEST(Base64, EncodesTheRfcVectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode(std::string("\0\xff\xfe", 3)), "AP/+");
}

}  // namespace
}  // namespace keypose
