// The exact error budget (src/budget/exact_budget.h, select_max_error's method optimal): the
// fewest keys within max_cm and/or max_deg against brute force over every key set, and against
// an all-pairs shortest path on longer motions; the least summed error among the fewest; the same
// keys for any thread count; and on every shared CMU file never more keys than greedy's budget,
// with the bound met as position_error measures it. Greedy's budget: promises that do not bind
// leave its keys, and promises posed in a workspace give the same extraction.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "budget/error_budget.h"
#include "budget/exact_budget.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"
#include "keypose/selectors.h"
#include "keypose/workspace.h"
#include "selection_params.h"
#include "test_support.h"

namespace keypose {
namespace {

using detail::ExactBudgetOptions;
using detail::select_fewest_keys_within;

// A random walk in channel space on a chain skeleton. tame: angles stay within +-80 degrees and
// change a few degrees a frame, so the cut-offs (root position, middle Euler angles) apply; wild:
// large steps that wrap across +-180, where the angle cut-off does not apply and linear, slerp and
// cubic rebuild the frames very differently.
Motion walk_motion(std::size_t frames, int chain, std::uint64_t seed, bool tame) {
  Motion m = test::chain_skeleton(chain);
  const std::size_t c = m.skeleton.channel_count();
  m.frames = frames;
  m.values.assign(frames * c, 0.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> velocity(c, 0.0);
  for (std::size_t f = 1; f < frames; ++f) {
    for (std::size_t d = 0; d < c; ++d) {
      const double prev = m.values[(f - 1) * c + d];
      double v = 0.0;
      if (d < 3) {  // root position: a drifting velocity, so that straight stretches alternate with turns
        velocity[d] = 0.7 * velocity[d] + 0.6 * unit(rng);
        v = prev + velocity[d];
      } else if (tame) {
        velocity[d] = 0.6 * velocity[d] + 6.0 * unit(rng);
        v = std::clamp(prev + velocity[d], -80.0, 80.0);
      } else {
        v = prev + 70.0 * unit(rng);
        v -= 360.0 * std::round(v / 360.0);  // stored in [-180, 180], as files do
      }
      m.values[f * c + d] = v;
    }
  }
  return m;
}

struct Measure {
  double max_cm = 0.0;
  double max_deg = 0.0;
  double mean_cm = 0.0;
};

Measure measure(const Motion& m, const std::vector<std::size_t>& keys, const ReconstructOptions& r,
                double unit_cm) {
  auto e = position_error(m, reconstruct(m, keys, r).value(), {.unit_cm = unit_cm, .angles = true});
  EXPECT_TRUE(e.has_value());
  if (!e) return {};
  return {e->max_cm, e->angle_max_deg, e->mean_cm};
}

bool within(const Measure& e, const ExactBudgetOptions& o) {
  return (o.max_cm == 0.0 || e.max_cm <= o.max_cm) && (o.max_deg == 0.0 || e.max_deg <= o.max_deg);
}

// Every key set of the motion, judged by position_error of reconstruct().
struct KeySetError {
  std::size_t keys = 0;
  Measure error;
};

std::vector<KeySetError> every_key_set(const Motion& m, const ReconstructOptions& r) {
  const std::size_t n = m.frames;
  std::vector<KeySetError> out;
  for (std::uint32_t mask = 0; mask < (1u << (n - 2)); ++mask) {
    std::vector<std::size_t> keys{0};
    for (std::size_t i = 0; i + 2 < n; ++i)
      if ((mask >> i) & 1u) keys.push_back(i + 1);
    keys.push_back(n - 1);
    out.push_back({keys.size(), measure(m, keys, r, 1.0)});
  }
  return out;
}

struct BruteForce {
  std::size_t fewest = 0;              // keys
  double best_mean_cm = 0.0;           // least mean cm among the feasible sets of `fewest` keys
  std::size_t distinct_at_fewest = 0;  // how many different mean cm values those sets have
};

BruteForce brute_force(const std::vector<KeySetError>& sets, const ExactBudgetOptions& o) {
  BruteForce bf;
  bf.fewest = std::numeric_limits<std::size_t>::max();
  std::vector<double> means;
  for (const KeySetError& set : sets) {
    if (set.keys > bf.fewest || !within(set.error, o)) continue;
    if (set.keys < bf.fewest) {
      bf.fewest = set.keys;
      means.clear();
    }
    means.push_back(set.error.mean_cm);
  }
  std::sort(means.begin(), means.end());
  bf.best_mean_cm = means.front();
  for (std::size_t i = 0; i < means.size(); ++i)
    if (i == 0 || means[i] > means[i - 1] * (1 + 1e-12)) ++bf.distinct_at_fewest;
  return bf;
}

using test::has_param;
using test::param;

// The q-quantile (0..1) of the worst error over the frames of every segment (a, a + len) rebuilt
// alone: a bound at which some segments of that length pass and others do not.
Measure segment_quantile(const Motion& m, std::size_t len, double q, const ReconstructOptions& r,
                         double unit_cm) {
  std::vector<double> cm;
  std::vector<double> deg;
  for (std::size_t a = 0; a + len < m.frames; ++a) {
    std::vector<std::size_t> keys;
    for (std::size_t f = 0; f < m.frames; ++f)
      if (f <= a || f >= a + len) keys.push_back(f);
    const Measure e = measure(m, keys, r, unit_cm);
    cm.push_back(e.max_cm);
    deg.push_back(e.max_deg);
  }
  std::sort(cm.begin(), cm.end());
  std::sort(deg.begin(), deg.end());
  const auto at = static_cast<std::size_t>(q * static_cast<double>(cm.size() - 1));
  return {cm[at], deg[at], 0.0};
}

const ReconstructOptions kLinear{};
const ReconstructOptions kSlerp{Interpolation::kSlerp, false};
const ReconstructOptions kCubic{Interpolation::kCubic, false};
const ReconstructOptions kNlerp{Interpolation::kNlerp, false};

const char* name_of(const ReconstructOptions& r) { return interpolation_name(r.interpolation); }

// Same key count as brute force over every key set, the least mean cm among the key sets of that
// count, and the bounds met, for each reconstruction and each kind of bound.
TEST(ExactBudget, MatchesBruteForceOverEveryKeySet) {
  std::size_t nontrivial = 0;  // cases where the tie-break had a choice to make
  for (const bool tame : {true, false}) {
    for (const std::uint64_t seed : {3u, 11u}) {
      const std::size_t n = tame ? 12 : 10;
      const Motion m = walk_motion(n, 3, seed, tame);
      for (const ReconstructOptions& r : {kLinear, kSlerp, kCubic, kNlerp}) {
        const std::vector<KeySetError> sets = every_key_set(m, r);
        for (const double q : {0.3, 0.7}) {
          const Measure bound = segment_quantile(m, 2, q, r, 1.0);
          for (int kind = 0; kind < 3; ++kind) {  // cm only, degrees only, both
            ExactBudgetOptions o;
            o.unit_cm = 1.0;
            o.reconstruct = r;
            o.max_cm = kind != 1 ? bound.max_cm : 0.0;
            o.max_deg = kind != 0 ? bound.max_deg : 0.0;
            const std::string where =
                fmt::format("tame {} seed {} {} q {} kind {}", tame, seed, name_of(r), q, kind);
            const BruteForce bf = brute_force(sets, o);
            auto sel = select_fewest_keys_within(m, o);
            ASSERT_TRUE(sel.has_value()) << where << ": " << sel.error().message;
            ASSERT_EQ(sel->keys.size(), bf.fewest) << where;
            EXPECT_EQ(sel->keys.front(), 0u);
            EXPECT_EQ(sel->keys.back(), n - 1);
            EXPECT_TRUE(std::is_sorted(sel->keys.begin(), sel->keys.end()));
            const Measure e = measure(m, sel->keys, r, 1.0);
            EXPECT_TRUE(within(e, o)) << where << ": " << e.max_cm << " cm, " << e.max_deg << " deg";
            EXPECT_NEAR(e.mean_cm, bf.best_mean_cm, 1e-12 * bf.best_mean_cm) << where;
            EXPECT_EQ(param(*sel, "keys"), static_cast<double>(bf.fewest));
            EXPECT_EQ(param(*sel, "measured_max_cm"), e.max_cm) << where;
            EXPECT_EQ(param(*sel, "position_mean_cm"), e.mean_cm) << where;
            EXPECT_EQ(has_param(*sel, "max_error_cm"), o.max_cm > 0.0);
            EXPECT_EQ(has_param(*sel, "max_angle_deg"), o.max_deg > 0.0);
            if (o.max_deg > 0.0) {
              EXPECT_EQ(param(*sel, "measured_max_deg"), e.max_deg) << where;
            }
            if (bf.fewest > 2 && bf.fewest < n && bf.distinct_at_fewest > 1) ++nontrivial;
          }
        }
      }
    }
  }
  // Most cases are neither all frames nor two keys and leave several key sets of the fewest.
  EXPECT_GE(nontrivial, 40u);
}

// The fewest keys as a plain all-pairs shortest path: every segment (a, b) judged by
// position_error of the motion rebuilt with that one segment, then the fewest segments from 0 to
// n - 1, the least summed mean cm among them. No cut-off, no witness, no early exit.
struct Reference {
  std::size_t keys = 0;
  double mean_cm = 0.0;
};

// seg[a * n + b]: the motion rebuilt with the one segment (a, b), every other frame a key.
std::vector<Measure> every_segment(const Motion& m, const ReconstructOptions& r) {
  const std::size_t n = m.frames;
  std::vector<Measure> seg(n * n);
  for (std::size_t b = 1; b < n; ++b) {
    for (std::size_t a = 0; a < b; ++a) {
      std::vector<std::size_t> keys;
      for (std::size_t f = 0; f < n; ++f)
        if (f <= a || f >= b) keys.push_back(f);
      seg[a * n + b] = measure(m, keys, r, 1.0);
    }
  }
  return seg;
}

Reference all_pairs(std::size_t n, const std::vector<Measure>& seg, const ExactBudgetOptions& o) {
  std::vector<std::size_t> count(n, n + 1);
  std::vector<double> sum(n, std::numeric_limits<double>::infinity());
  count[0] = 1;
  sum[0] = 0.0;
  const auto frames = static_cast<double>(n);
  for (std::size_t b = 1; b < n; ++b) {
    for (std::size_t a = 0; a < b; ++a) {
      const Measure& e = seg[a * n + b];
      if (!within(e, o)) continue;
      const double s = sum[a] + e.mean_cm * frames;  // the segment's summed error, per joint
      if (count[a] + 1 < count[b] || (count[a] + 1 == count[b] && s < sum[b])) {
        count[b] = count[a] + 1;
        sum[b] = s;
      }
    }
  }
  return {count[n - 1], sum[n - 1] / frames};
}

// Longer motions, where the cut-off stops scans and witnesses are reused: the same count and the
// same least error as the all-pairs reference.
TEST(ExactBudget, MatchesAnAllPairsShortestPathOnLongerMotions) {
  for (const bool tame : {true, false}) {
    const Motion m = walk_motion(tame ? 70 : 40, 4, tame ? 5 : 8, tame);
    for (const ReconstructOptions& r : {kLinear, kSlerp, kCubic}) {
      const std::vector<Measure> seg = every_segment(m, r);
      const Measure bound = segment_quantile(m, tame ? 6 : 2, 0.5, r, 1.0);
      for (int kind = 0; kind < 3; ++kind) {
        ExactBudgetOptions o;
        o.unit_cm = 1.0;
        o.reconstruct = r;
        o.max_cm = kind != 1 ? bound.max_cm : 0.0;
        o.max_deg = kind != 0 ? bound.max_deg : 0.0;
        const std::string where = fmt::format("tame {} {} kind {}", tame, name_of(r), kind);
        const Reference ref = all_pairs(m.frames, seg, o);
        auto sel = select_fewest_keys_within(m, o);
        ASSERT_TRUE(sel.has_value()) << where;
        EXPECT_EQ(sel->keys.size(), ref.keys) << where;
        const Measure e = measure(m, sel->keys, r, 1.0);
        EXPECT_TRUE(within(e, o)) << where;
        EXPECT_NEAR(e.mean_cm, ref.mean_cm, 1e-9 * ref.mean_cm) << where;
        EXPECT_GT(ref.keys, 3u) << where;
        EXPECT_LT(ref.keys, m.frames * 9 / 10) << where;
        std::printf("%s: %zu keys, %g segments tested\n", where.c_str(), ref.keys,
                    param(*sel, "tested_segments"));
      }
    }
  }
}

// The root on a circle at constant speed, the joints still: every segment of L frames deviates
// alike, so with a bound between the deviations of 8 and 9 frames the fewest keys are every 8th
// frame. The root cut-off ends each scan a few frames past the longest feasible segment, so far
// fewer segments are screened than the n^2 / 2 a scan to the end would screen.
TEST(ExactBudget, RootCutOffEndsTheScans) {
  const std::size_t n = 201;
  Motion m = test::chain_skeleton(2);
  const std::size_t c = m.skeleton.channel_count();
  m.frames = n;
  m.values.assign(n * c, 0.0);
  for (std::size_t f = 0; f < n; ++f) {
    const double angle = 0.05 * static_cast<double>(f);
    m.values[f * c + 0] = 50.0 * std::cos(angle);
    m.values[f * c + 2] = 50.0 * std::sin(angle);
  }
  const auto deviation = [&](std::size_t len) {
    std::vector<std::size_t> keys{0};
    for (std::size_t f = len; f < n; ++f) keys.push_back(f);
    return measure(m, keys, kLinear, 1.0).max_cm;
  };
  ExactBudgetOptions o;
  o.unit_cm = 1.0;
  o.max_cm = 0.5 * (deviation(8) + deviation(9));
  ASSERT_LT(deviation(8), o.max_cm * 0.99);
  auto sel = select_fewest_keys_within(m, o);
  ASSERT_TRUE(sel.has_value());
  std::vector<std::size_t> every_8th;
  for (std::size_t f = 0; f < n; f += 8) every_8th.push_back(f);
  ASSERT_EQ(every_8th.back(), n - 1);
  EXPECT_EQ(sel->keys, every_8th);
  // Segments the cut-off lets through are screened at one frame, some then tested whole.
  const double screened = param(*sel, "screened_segments");
  std::printf("circle: %g segments screened, %g tested\n", screened, param(*sel, "tested_segments"));
  EXPECT_LT(screened, 10.0 * static_cast<double>(n));
}

TEST(ExactBudget, KnownKeysAtZeroError) {
  // Frames interpolated linearly between known keys: those keys meet any bound, and no fewer
  // keys meet a small one (each key is a corner of the random pose path).
  const std::vector<std::size_t> known = {0, 8, 21, 33, 50, 64};
  const Motion m = test::keyed_motion(known, 3, 9);
  ExactBudgetOptions o;
  o.max_cm = 0.01;
  auto sel = select_fewest_keys_within(m, o);
  ASSERT_TRUE(sel.has_value());
  EXPECT_EQ(sel->keys, known);
  EXPECT_LT(param(*sel, "measured_max_cm"), 1e-9);
  o.max_cm = 0.0;
  o.max_deg = 0.01;
  sel = select_fewest_keys_within(m, o);
  ASSERT_TRUE(sel.has_value());
  EXPECT_EQ(sel->keys, known);
}

TEST(ExactBudget, SameKeysForAnyThreadCount) {
  const Motion m = walk_motion(200, 4, 21, true);
  ExactBudgetOptions o;
  o.unit_cm = 1.0;
  o.max_cm = segment_quantile(m, 5, 0.5, kLinear, 1.0).max_cm;
  o.threads = 1;
  auto one = select_fewest_keys_within(m, o);
  o.threads = 3;
  auto three = select_fewest_keys_within(m, o);
  ASSERT_TRUE(one.has_value());
  ASSERT_TRUE(three.has_value());
  EXPECT_EQ(one->keys, three->keys);
  EXPECT_EQ(one->params, three->params);  // the work counters too
  EXPECT_GT(one->keys.size(), 10u);
}

TEST(ExactBudget, BadOptionsAreInvalidArguments) {
  const Motion m = walk_motion(10, 2, 1, true);
  const auto error_of = [&](const ExactBudgetOptions& o) {
    auto sel = select_fewest_keys_within(m, o);
    EXPECT_FALSE(sel.has_value());
    if (sel) return std::string();
    EXPECT_EQ(sel.error().code, ErrorCode::kInvalidArgument);
    return sel.error().message;
  };
  ExactBudgetOptions o;
  EXPECT_EQ(error_of(o),
            "an error budget needs max_cm > 0, max_deg > 0, a contact promise or a promise per joint");
  o.max_cm = -1.0;
  EXPECT_EQ(error_of(o), "max_cm must be >= 0 cm (0: no bound), got -1");
  o.max_cm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(error_of(o).find("max_cm must be >= 0"), std::string::npos);
  o.max_cm = 1.0;
  o.max_deg = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error_of(o), "max_deg must be >= 0 degrees (0: no bound), got inf");
  o.max_deg = 0.0;
  o.unit_cm = 0.0;
  EXPECT_EQ(error_of(o), "unit_cm must be > 0, got 0");
  o.unit_cm = 1.0;
  Motion one = m;
  one.frames = 1;
  one.values.resize(m.channels());
  auto sel = select_fewest_keys_within(one, o);
  ASSERT_FALSE(sel.has_value());
  EXPECT_EQ(sel.error().code, ErrorCode::kInvalidArgument);
  // Two frames: both are keys whatever the bound.
  Motion two = m;
  two.frames = 2;
  two.values.resize(2 * m.channels());
  sel = select_fewest_keys_within(two, o);
  ASSERT_TRUE(sel.has_value());
  EXPECT_EQ(sel->keys, (std::vector<std::size_t>{0, 1}));
}

// select_max_error: optimal is the exact budget; an angle budget with another method is refused.
TEST(ExactBudget, SelectMaxErrorUsesItForOptimal) {
  const Motion m = walk_motion(60, 3, 4, true);
  FeatureMatrix f;  // not used by greedy and optimal
  f.rows = m.frames;
  f.dims = 1;
  f.values.assign(m.frames, 0.0);
  const SelectorInput input{m, f};
  detail::ErrorBudget budget;
  budget.max_cm = segment_quantile(m, 4, 0.5, kLinear, kCmuUnitCm).max_cm;
  auto exact = detail::select_max_error(input, "optimal", SelectorOptions{}, budget);
  ASSERT_TRUE(exact.has_value());
  ExactBudgetOptions o;
  o.max_cm = budget.max_cm;
  EXPECT_EQ(exact->keys, select_fewest_keys_within(m, o)->keys);
  EXPECT_EQ(exact->method, "optimal");
  EXPECT_EQ(param(*exact, "max_error_cm"), budget.max_cm);
  auto greedy = detail::select_max_error(input, "greedy", SelectorOptions{}, budget);
  ASSERT_TRUE(greedy.has_value());
  EXPECT_LE(exact->keys.size(), greedy->keys.size());
  budget.max_deg = 5.0;
  EXPECT_FALSE(detail::select_max_error(input, "greedy", SelectorOptions{}, budget).has_value());
  auto both = detail::select_max_error(input, "optimal", SelectorOptions{}, budget);
  ASSERT_TRUE(both.has_value());
  EXPECT_LE(param(*both, "measured_max_deg"), 5.0);
  EXPECT_GE(both->keys.size(), exact->keys.size());
}

// The angle rule is checked with the options alone (check_extract_options, before any motion), with
// the text select_max_error gives.
TEST(ExactBudget, AngleBudgetNeedsOptimalBeforeAnyMotion) {
  ExtractOptions options;
  options.method = "greedy";
  options.budget = KeyBudget::max_error(0.0, 5.0);
  auto refused = check_extract_options(options);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().message, "an angle budget (max_deg) needs method optimal, not greedy");
  EXPECT_EQ(refused.error().message, detail::check_angle_budget_method(5.0, "greedy").error().message);
  options.method = "optimal";
  EXPECT_TRUE(check_extract_options(options).has_value());
  options.method = "greedy";
  options.budget = KeyBudget::max_error(2.0, 0.0);
  EXPECT_TRUE(check_extract_options(options).has_value());
}

// Greedy's budget keeps its bound for every interpolation, as position_error measures the
// reconstruction from its keys. Cubic used to break it (2.07, 2.18 and 2.48 cm at 2 cm here):
// each removal was judged on a slice of the motion, whose end tangents differ from the whole
// motion's.
TEST(ExactBudgetData, GreedyKeepsTheBoundForEveryInterpolation) {
  KEYPOSE_REQUIRE_DATA(dir);
  for (const char* file : {"cmu/02_01.bvh", "cmu/02_03.bvh", "cmu/02_04.bvh"}) {
    auto loaded = load_motion(dir / file);
    ASSERT_TRUE(loaded.has_value()) << file;
    auto ex = extract_keys(loaded->motion);
    ASSERT_TRUE(ex.has_value()) << file;
    for (const ReconstructOptions& r : {kLinear, kSlerp, kCubic}) {
      const SelectorInput input{ex->analysed, ex->features, r, kCmuUnitCm};
      for (const double cm : {1.0, 2.0, 5.0}) {
        detail::ErrorBudget budget;
        budget.max_cm = cm;
        auto greedy = detail::select_max_error(input, "greedy", SelectorOptions{}, budget);
        ASSERT_TRUE(greedy.has_value()) << file;
        auto e = position_error(ex->analysed, reconstruct(ex->analysed, greedy->keys, r).value());
        ASSERT_TRUE(e.has_value());
        EXPECT_LE(e->max_cm, cm) << file << " " << name_of(r) << " " << cm << " cm";
        EXPECT_EQ(param(*greedy, "measured_max_cm"), e->max_cm) << file;
      }
    }
  }
}

// Every shared CMU BVH file: never more keys than greedy's budget selection for the same bound,
// and the bound met as position_error measures it (linear interpolation, the CMU unit).
TEST(ExactBudgetData, NeverMoreKeysThanGreedyOnEveryCmuFile) {
  KEYPOSE_REQUIRE_DATA(dir);
  std::set<std::string> seen;  // the manifest lists some files twice
  for (const auto& row : test::manifest_files(dir, ".bvh")) {
    if (row.file.rfind("cmu/", 0) != 0 || !seen.insert(row.file).second) continue;
    auto loaded = load_motion(dir / row.file);
    ASSERT_TRUE(loaded.has_value()) << row.file;
    auto ex = extract_keys(loaded->motion);
    ASSERT_TRUE(ex.has_value()) << row.file;
    const SelectorInput input{ex->analysed, ex->features};
    detail::ErrorBudget budget;
    budget.max_cm = 2.0;
    auto exact = detail::select_max_error(input, "optimal", SelectorOptions{}, budget);
    auto greedy = detail::select_max_error(input, "greedy", SelectorOptions{}, budget);
    ASSERT_TRUE(exact.has_value()) << row.file;
    ASSERT_TRUE(greedy.has_value()) << row.file;
    EXPECT_LE(exact->keys.size(), greedy->keys.size()) << row.file;
    auto e = position_error(ex->analysed, reconstruct(ex->analysed, exact->keys).value());
    ASSERT_TRUE(e.has_value());
    EXPECT_LE(e->max_cm, 2.0) << row.file;
    EXPECT_EQ(param(*exact, "measured_max_cm"), e->max_cm) << row.file;
    std::printf("%s: %zu frames, exact %zu keys, greedy %zu keys\n", row.file.c_str(), ex->analysed.frames,
                exact->keys.size(), greedy->keys.size());
  }
  EXPECT_GE(seen.size(), 20u);
}

// Greedy's budget: a promise that refuses none of greedy's removals gives the keys of the budget
// without it. Loose ones (every joint within 1000 cm and 180 degrees, contacts within 1000 cm), and
// ones halfway between what the keys without them keep (the hands, the contacts) and the 2 cm of
// every joint: tighter than the position bound, yet they do not bind. Removals used to be ranked
// by the share of a bound they use, and such a hands rule changed the keys here and the whole
// walk's (45 -> 43 with the hands within 1.5 cm, where the 45 keys keep them within 0.94).
TEST(BudgetGreedyData, PromisesThatDoNotBindKeepTheKeys) {
  KEYPOSE_REQUIRE_DATA(dir);
  struct Cut {
    const char* file;
    std::size_t first;
  };
  for (const Cut cut :
       {Cut{"cmu/02_01.bvh", 1}, Cut{"cmu/09_01.bvh", 1}, Cut{"other/dataset-1_walk_normal_001.bvh", 0}}) {
    auto loaded = load_motion(dir / cut.file);
    ASSERT_TRUE(loaded.has_value()) << cut.file;
    auto motion = slice_frames(loaded->motion, cut.first,
                               std::min<std::size_t>(120, loaded->motion.frames - cut.first));
    ASSERT_TRUE(motion.has_value()) << cut.file;
    for (const Interpolation interp : kInterpolations) {
      const std::string what = fmt::format("{} {}", cut.file, interpolation_name(interp));
      auto greedy = [&](const KeyBudget& budget) {
        ExtractOptions o;
        o.method = "greedy";
        o.budget = budget;
        o.reconstruct.interpolation = interp;
        auto ex = extract_keys(*motion, o);
        EXPECT_TRUE(ex.has_value()) << what << ": " << ex.error().message;
        return ex;
      };
      // The hands measured under a bound no joint reaches, so that the rule changes nothing.
      auto none = greedy(KeyBudget::max_error(2.0, 0.0, 0.0, {{"*Hand*", 1000.0, 0.0}}));
      ASSERT_TRUE(none.has_value() && none->foot_slide.has_value()) << what;
      ASSERT_EQ(none->joint_promises.size(), 1U);
      const double hands_cm = none->joint_promises[0].measured_max_cm;
      const double contact_cm = none->foot_slide->max_contact_error_cm;
      ASSERT_GT(hands_cm, 0.0) << what;
      ASSERT_GT(contact_cm, 0.0) << what;
      const double hands_bound = (hands_cm + 2.0) / 2.0;
      const double contact_bound = (contact_cm + 2.0) / 2.0;
      ASSERT_LT(hands_bound, 2.0) << what;
      ASSERT_LT(contact_bound, 2.0) << what;
      auto plain = greedy(KeyBudget::max_error(2.0));
      ASSERT_TRUE(plain.has_value()) << what;
      EXPECT_EQ(plain->selection.keys, none->selection.keys) << what;
      auto loose = greedy(KeyBudget::max_error(2.0, 0.0, 1000.0, {{"*", 1000.0, 180.0}}));
      auto hands = greedy(KeyBudget::max_error(2.0, 0.0, 0.0, {{"*Hand*", hands_bound, 0.0}}));
      auto contacts = greedy(KeyBudget::max_error(2.0, 0.0, contact_bound));
      ASSERT_TRUE(loose.has_value() && hands.has_value() && contacts.has_value()) << what;
      EXPECT_EQ(loose->selection.keys, plain->selection.keys) << what << " loose";
      EXPECT_EQ(hands->selection.keys, plain->selection.keys) << what << " hands within " << hands_bound;
      EXPECT_EQ(contacts->selection.keys, plain->selection.keys)
          << what << " contacts within " << contact_bound;
    }
  }
}

// With promises the source and the reconstruction are posed in full in the workspace's point
// spares: the same extraction as without a workspace, on a cold workspace and on a warm one whose
// spares held other values, and a warm round takes no new buffer.
TEST(BudgetGreedyData, PromisesPosedInAWorkspaceGiveTheSameExtraction) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion(dir / "cmu/02_01.bvh");
  ASSERT_TRUE(loaded.has_value());
  auto walk = slice_frames(loaded->motion, 1, 120);
  ASSERT_TRUE(walk.has_value());
  ExtractOptions o;
  o.method = "greedy";
  o.budget = KeyBudget::max_error(2.0, 0.0, 0.5, {{"*Hand*", 1.0, 0.0}, {"*Leg", 0.0, 5.0}});
  auto plain = extract_keys(*walk, o);
  ASSERT_TRUE(plain.has_value()) << plain.error().message;
  ASSERT_TRUE(plain->foot_slide.has_value());
  ASSERT_EQ(plain->joint_promises.size(), 2U);
  Workspace workspace;
  std::vector<std::size_t> spares;
  for (int round = 0; round < 3; ++round) {
    auto reused = extract_keys(*walk, o, workspace);
    ASSERT_TRUE(reused.has_value()) << reused.error().message;
    EXPECT_EQ(reused->selection.keys, plain->selection.keys) << round;
    EXPECT_EQ(reused->reconstructed.values, plain->reconstructed.values) << round;
    ASSERT_TRUE(reused->foot_slide.has_value());
    EXPECT_EQ(reused->foot_slide->max_contact_error_cm, plain->foot_slide->max_contact_error_cm) << round;
    EXPECT_EQ(reused->foot_slide->reconstruction_cm_per_s, plain->foot_slide->reconstruction_cm_per_s)
        << round;
    ASSERT_EQ(reused->joint_promises.size(), 2U);
    for (std::size_t r = 0; r < 2; ++r) {
      EXPECT_EQ(reused->joint_promises[r].measured_max_cm, plain->joint_promises[r].measured_max_cm) << round;
      EXPECT_EQ(reused->joint_promises[r].measured_max_deg, plain->joint_promises[r].measured_max_deg)
          << round;
    }
    workspace.give_back(std::move(*reused));
    spares.push_back(workspace.spare_bytes());
  }
  EXPECT_EQ(spares[1], spares[0]);
  EXPECT_EQ(spares[2], spares[0]);
}

}  // namespace
}  // namespace keypose
