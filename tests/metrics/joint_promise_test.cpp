// Promises per joint (keypose/joint_promise.h, KeyBudget::joints): the glob patterns and the
// tightest rule, the exact budget against brute force and a plain dynamic program, the promise
// kept on shared CMU files for every interpolation (measured here, independently), the refusals.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "brute_force.h"
#include "budget/error_budget.h"
#include "keypose/features.h"
#include "keypose/joint_promise.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "metrics/contact_promise.h"
#include "test_support.h"

namespace keypose {
namespace {

constexpr Interpolation kInterpolations[] = {Interpolation::kLinear, Interpolation::kSlerp,
                                             Interpolation::kCubic, Interpolation::kNlerp};

double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

TEST(JointPromiseRules, GlobPatternsAsFnmatch) {
  struct Case {
    const char* pattern;
    const char* name;
    bool matches;
  };
  for (const Case& c : {Case{"*Hand*", "LeftHandIndex1", true},
                        Case{"*Hand*", "Hand", true},
                        Case{"*Hand*", "lefthand", false},  // case counts
                        Case{"Left*", "LeftFoot", true},
                        Case{"Left*", "RightFoot", false},
                        Case{"?eftFoot", "LeftFoot", true},
                        Case{"?eftFoot", "eftFoot", false},
                        Case{"[LR]*Foot", "RightFoot", true},
                        Case{"[LR]*Foot", "XFoot", false},
                        Case{"[!L]*", "LeftFoot", false},
                        Case{"[^L]*", "RightFoot", true},
                        Case{"j[0-2]", "j1", true},
                        Case{"j[0-2]", "j3", false},
                        Case{"*", "", true},
                        Case{"a*b*c", "axxbyyc", true},
                        Case{"a*b*c", "axxbyy", false},
                        Case{"\\*", "*", true},
                        Case{"\\*", "x", false},
                        Case{"[", "[", true},  // an unclosed set is a literal '['
                        Case{"[]]", "]", true},
                        Case{"Hips", "Hips", true},
                        Case{"Hips", "Hips2", false}}) {
    EXPECT_EQ(joint_name_matches(c.pattern, c.name), c.matches) << c.pattern << " " << c.name;
  }
}

TEST(JointPromiseRules, TightestMatchingRuleWins) {
  const Motion m = test::chain_skeleton(3);  // root, j0, j1, j2
  const std::vector<JointPromise> rules = {
      {"*", 3.0, 0.0}, {"j*", 2.0, 10.0}, {"j1", 1.0, 0.0}, {"j[12]", 4.0, 5.0}};
  auto b = resolve_joint_promises(m.skeleton, rules);
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->max_cm, (std::vector<double>{3.0, 2.0, 1.0, 2.0}));
  EXPECT_EQ(b->max_deg, (std::vector<double>{0.0, 10.0, 5.0, 5.0}));
  EXPECT_EQ(b->matched[0], (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_EQ(b->matched[2], (std::vector<std::size_t>{2}));
  EXPECT_EQ(b->matched[3], (std::vector<std::size_t>{2, 3}));
}

TEST(JointPromiseRules, RefusedRules) {
  const Motion m = test::chain_skeleton(2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const JointPromise& bad :
       {JointPromise{"", 1.0, 0.0}, JointPromise{"j0", -1.0, 0.0}, JointPromise{"j0", nan, 0.0},
        JointPromise{"j0", inf, 0.0}, JointPromise{"j0", 0.0, -2.0}, JointPromise{"j0", 0.0, nan},
        JointPromise{"j0", 0.0, 0.0}}) {
    const std::vector<JointPromise> rules = {{"root", 1.0, 0.0}, bad};
    auto r = resolve_joint_promises(m.skeleton, rules);
    ASSERT_FALSE(r) << bad.pattern << " " << bad.max_error_cm << " " << bad.max_angle_deg;
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(r.error().field, "budget.joints[1]") << r.error().message;
  }
  const std::vector<JointPromise> nothing = {{"*Hand*", 1.0, 0.0}};
  auto r = resolve_joint_promises(m.skeleton, nothing);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("\"*Hand*\" matches no joint"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("root, j0, j1"), std::string::npos) << r.error().message;
  // measure_joint_promises: motions that differ, a bad unit.
  Motion a = test::keyed_motion({0, 4}, 2, 3);
  Motion shorter = test::keyed_motion({0, 3}, 2, 3);
  const std::vector<JointPromise> fine = {{"j*", 1.0, 2.0}};
  EXPECT_EQ(measure_joint_promises(a, shorter, fine, 1.0).error().code, ErrorCode::kMismatch);
  EXPECT_EQ(measure_joint_promises(a, a, fine, 0.0).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(measure_joint_promises(a, a, fine, nan).error().code, ErrorCode::kInvalidArgument);
  auto same = measure_joint_promises(a, a, fine, 1.0);
  ASSERT_TRUE(same) << same.error().message;
  ASSERT_EQ(same->size(), 1U);
  EXPECT_EQ((*same)[0].joints, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ((*same)[0].measured_max_cm, 0.0);
  EXPECT_EQ((*same)[0].measured_max_deg, 0.0);
  EXPECT_TRUE((*same)[0].met);
  // extract_keys checks the rules before it looks at the motion, and refuses them with a count.
  ExtractOptions o;
  o.budget = KeyBudget::max_error(0.0, 0.0, 0.0, {{"j0", -1.0, 0.0}});
  EXPECT_FALSE(check_extract_options(o));
  o.budget = KeyBudget::keys(4);
  o.budget.joints = {{"j0", 1.0, 0.0}};
  EXPECT_FALSE(check_extract_options(o));
}

// Position and angle errors of every joint on every frame, measured here from the public forward
// kinematics and rotations: [frame][joint].
struct Errors {
  std::vector<std::vector<double>> cm;
  std::vector<std::vector<double>> deg;
};

Errors measure(const Motion& source, const Motion& rebuilt, double unit_cm) {
  const auto a = world_positions(source);
  const auto b = world_positions(rebuilt);
  const std::size_t points = fk_point_count(source.skeleton);
  const std::size_t joints = source.skeleton.joints.size();
  Errors e;
  for (std::size_t f = 0; f < source.frames; ++f) {
    e.cm.emplace_back(joints);
    e.deg.emplace_back(joints);
    for (std::size_t j = 0; j < joints; ++j) {
      e.cm[f][j] = distance((*a)[f * points + j], (*b)[f * points + j]) * unit_cm;
      e.deg[f][j] = angle_between_deg(*joint_rotation(source, j, f), *joint_rotation(rebuilt, j, f));
    }
  }
  return e;
}

// What a test promises: per joint a cm and a degree bound (infinity: none), and the feet that
// must stay within contact_cm on their standing frames.
struct Bounds {
  std::vector<double> cm;
  std::vector<double> deg;
  double contact_cm = 0.0;
  std::vector<std::vector<std::size_t>> standing;  // per frame
};

bool keeps(const Errors& e, const Bounds& b, std::size_t first, std::size_t last) {
  for (std::size_t f = first; f <= last; ++f) {
    for (std::size_t j = 0; j < b.cm.size(); ++j) {
      if (e.cm[f][j] > b.cm[j] || e.deg[f][j] > b.deg[j]) return false;
    }
    if (b.contact_cm > 0.0 && !b.standing.empty()) {
      for (std::size_t j : b.standing[f]) {
        if (e.cm[f][j] > b.contact_cm) return false;
      }
    }
  }
  return true;
}

// The fewest keys by a plain dynamic program over segments: (a, b) is kept when the frames
// between are, with every frame but a+1 .. b-1 a key (the segment is rebuilt from a and b alone).
std::size_t fewest_keys_by_dp(const Motion& m, const Bounds& b, const ReconstructOptions& rebuild,
                              double unit) {
  const std::size_t n = m.frames;
  std::vector<std::size_t> best(n, std::numeric_limits<std::size_t>::max());
  best[0] = 1;
  for (std::size_t e = 1; e < n; ++e) {
    for (std::size_t a = 0; a < e; ++a) {
      if (best[a] == std::numeric_limits<std::size_t>::max() || best[a] + 1 >= best[e]) continue;
      bool ok = e == a + 1;
      if (!ok) {
        std::vector<std::size_t> keys;
        for (std::size_t k = 0; k < n; ++k) {
          if (k <= a || k >= e) keys.push_back(k);
        }
        const auto rebuilt = reconstruct(m, keys, rebuild);
        ok = keeps(measure(m, *rebuilt, unit), b, a + 1, e - 1);
      }
      if (ok) best[e] = best[a] + 1;
    }
  }
  return best[n - 1];
}

// A chain of 3 with random poses, 10 frames: the exact budget gives the brute-force fewest keys
// under rules per joint (alone, with max_cm and with the contact promise); greedy and a searched
// method keep every promise.
TEST(JointPromiseBudget, ExactMatchesBruteForce) {
  constexpr std::size_t n = 10;
  Motion m = test::chain_skeleton(3);
  const std::size_t channels = m.skeleton.channel_count();
  m.frames = n;
  m.values.resize(n * channels);
  std::mt19937_64 rng(11);
  // A random walk: frames close to their neighbours, so that keys can be left out.
  std::uniform_real_distribution<double> step(-8.0, 8.0);
  for (std::size_t f = 0; f < n; ++f) {
    for (std::size_t c = 0; c < channels; ++c) {
      const double prev = f == 0 ? 0.0 : m.values[(f - 1) * channels + c];
      m.values[f * channels + c] = prev + step(rng) * (c < 3 ? 0.1 : 1.0);
    }
  }
  std::vector<std::size_t> rows(n);
  for (std::size_t f = 0; f < n; ++f) rows[f] = f;
  const auto features = extract_features(m, rows);
  ASSERT_TRUE(features);
  Contacts contacts;
  contacts.frames = n;
  contacts.joints = {3};
  contacts.floor_cm = {0.0};
  contacts.intervals = {{3, 2, 4}, {3, 6, 8}};
  const double unit = 1.0;
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::vector<JointPromise> rules;
    double max_cm;
    double contact_cm;
  };
  const std::vector<Case> cases = {
      {{{"j2", 4.0, 0.0}}, 0.0, 0.0},
      {{{"j*", 0.0, 14.0}, {"j1", 0.0, 7.0}}, 0.0, 0.0},
      {{{"j[01]", 2.0, 0.0}, {"j2", 0.0, 12.0}}, 8.0, 1.5},
  };
  std::size_t constrained = 0;
  for (Interpolation interp : kInterpolations) {
    ReconstructOptions rebuild;
    rebuild.interpolation = interp;
    for (const Case& c : cases) {
      auto resolved = resolve_joint_promises(m.skeleton, c.rules);
      ASSERT_TRUE(resolved);
      Bounds b;
      for (std::size_t j = 0; j < m.skeleton.joints.size(); ++j) {
        const double cm = resolved->max_cm[j] > 0.0 ? resolved->max_cm[j] : inf;
        b.cm.push_back(c.max_cm > 0.0 ? std::min(cm, c.max_cm) : cm);
        b.deg.push_back(resolved->max_deg[j] > 0.0 ? resolved->max_deg[j] : inf);
      }
      b.contact_cm = c.contact_cm;
      b.standing.assign(n, {});
      for (const ContactInterval& i : contacts.intervals) {
        for (std::size_t f = i.first; f <= i.last; ++f) b.standing[f].push_back(i.joint);
      }
      const std::size_t fewest =
          test::fewest_keys_by_brute_force(n, [&](const std::vector<std::size_t>& keys) {
            return keeps(measure(m, *reconstruct(m, keys, rebuild), unit), b, 0, n - 1);
          });
      if (fewest > 2 && fewest < n) ++constrained;
      EXPECT_EQ(fewest_keys_by_dp(m, b, rebuild, unit), fewest);
      const detail::ContactPromise promise =
          detail::make_promises(m, c.contact_cm > 0.0 ? &contacts : nullptr, c.contact_cm, &*resolved, unit);
      const SelectorInput input(m, *features, rebuild, unit);
      const detail::ErrorBudget budget{.max_cm = c.max_cm, .max_deg = 0.0, .contact = &promise};
      const std::string what = std::string(interpolation_name(interp)) + " case " + c.rules[0].pattern;
      auto exact = detail::select_max_error(input, "optimal", {}, budget);
      ASSERT_TRUE(exact) << exact.error().message;
      EXPECT_EQ(exact->keys.size(), fewest) << what;
      EXPECT_TRUE(keeps(measure(m, *reconstruct(m, exact->keys, rebuild), unit), b, 0, n - 1)) << what;
      for (const char* method : {"greedy", "uniform"}) {
        auto sel = detail::select_max_error(input, method, {}, budget);
        ASSERT_TRUE(sel) << sel.error().message;
        EXPECT_GE(sel->keys.size(), fewest) << what << " " << method;
        EXPECT_TRUE(keeps(measure(m, *reconstruct(m, sel->keys, rebuild), unit), b, 0, n - 1))
            << what << " " << method;
      }
    }
  }
  EXPECT_GT(constrained, 6U);  // the bounds bind: neither every frame nor two keys
}

// A walk cut to 16 frames: extract_keys with --method optimal under rules per joint and the
// contact promise gives the fewest keys of the plain dynamic program above, for every
// interpolation.
TEST(JointPromiseData, ExactBudgetOnAWalkMatchesThePlainProgram) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion((dir / "cmu/02_01.bvh").string());
  ASSERT_TRUE(loaded);
  auto cut = slice_frames(loaded->motion, 100, 16);
  ASSERT_TRUE(cut);
  for (Interpolation interp : kInterpolations) {
    ExtractOptions o;
    o.method = "optimal";
    o.budget = KeyBudget::max_error(0.0, 0.0, 0.5, {{"*Hand*", 1.5, 0.0}, {"*Arm", 0.0, 3.0}});
    o.reconstruct.interpolation = interp;
    auto ex = extract_keys(*cut, o);
    ASSERT_TRUE(ex) << ex.error().message;
    ASSERT_TRUE(ex->contacts);
    const Motion& m = ex->analysed;
    const double inf = std::numeric_limits<double>::infinity();
    Bounds b;
    for (const Joint& j : m.skeleton.joints) {
      const bool hand = j.name.find("Hand") != std::string::npos;
      const bool arm = j.name.size() >= 3 && j.name.compare(j.name.size() - 3, 3, "Arm") == 0;
      b.cm.push_back(hand ? 1.5 : inf);
      b.deg.push_back(arm ? 3.0 : inf);
    }
    b.contact_cm = 0.5;
    b.standing.assign(m.frames, {});
    for (const ContactInterval& i : ex->contacts->intervals) {
      for (std::size_t f = i.first; f <= i.last; ++f) b.standing[f].push_back(i.joint);
    }
    const std::size_t fewest = fewest_keys_by_dp(m, b, o.reconstruct, ex->unit.cm_per_unit);
    EXPECT_EQ(ex->selection.keys.size(), fewest) << interpolation_name(interp);
    EXPECT_LT(fewest, m.frames);
    EXPECT_GT(fewest, 2U);  // the promises bind
    EXPECT_TRUE(keeps(measure(m, ex->reconstructed, ex->unit.cm_per_unit), b, 0, m.frames - 1));
  }
}

// The promises kept on two shared CMU files, cut to 40 frames, for every interpolation, greedy and
// optimal: every joint named *Hand* within 1 cm and every *Leg* within 4 degrees on every
// frame, measured here; the extraction's own report agrees.
TEST(JointPromiseData, KeptOnCmuFilesForEveryInterpolation) {
  KEYPOSE_REQUIRE_DATA(dir);
  for (const char* file : {"cmu/02_01.bvh", "cmu/09_02.bvh"}) {
    auto loaded = load_motion((dir / file).string());
    ASSERT_TRUE(loaded);
    auto cut = slice_frames(loaded->motion, 1, 40);
    ASSERT_TRUE(cut);
    for (Interpolation interp : kInterpolations) {
      std::size_t greedy_keys = 0;
      for (const char* method : {"greedy", "optimal"}) {
        ExtractOptions o;
        o.method = method;
        o.budget = KeyBudget::max_error(0.0, 0.0, 0.0, {{"*Hand*", 1.0, 0.0}, {"*Leg", 0.0, 4.0}});
        o.reconstruct.interpolation = interp;
        auto ex = extract_keys(*cut, o);
        ASSERT_TRUE(ex) << ex.error().message;
        const std::string what = std::string(file) + " " + method + " " + interpolation_name(interp);
        const Errors e = measure(ex->analysed, ex->reconstructed, ex->unit.cm_per_unit);
        double hand_cm = 0.0;
        double leg_deg = 0.0;
        std::size_t hands = 0;
        for (std::size_t j = 0; j < ex->analysed.skeleton.joints.size(); ++j) {
          const std::string& name = ex->analysed.skeleton.joints[j].name;
          const bool hand = name.find("Hand") != std::string::npos;
          const bool leg = name.size() >= 3 && name.compare(name.size() - 3, 3, "Leg") == 0;
          hands += hand ? 1 : 0;
          for (std::size_t f = 0; f < ex->analysed.frames; ++f) {
            if (hand) hand_cm = std::max(hand_cm, e.cm[f][j]);
            if (leg) leg_deg = std::max(leg_deg, e.deg[f][j]);
          }
        }
        EXPECT_EQ(hands, 4U) << what;  // LeftHand, LeftHandIndex1 and the right ones
        EXPECT_LE(hand_cm, 1.0) << what;
        EXPECT_LE(leg_deg, 4.0) << what;
        ASSERT_EQ(ex->joint_promises.size(), 2U);
        EXPECT_NEAR(ex->joint_promises[0].measured_max_cm, hand_cm, 1e-9) << what;
        EXPECT_NEAR(ex->joint_promises[1].measured_max_deg, leg_deg, 1e-9) << what;
        EXPECT_TRUE(ex->joint_promises[0].met && ex->joint_promises[1].met) << what;
        EXPECT_LT(ex->selection.keys.size(), 40U) << what;
        if (std::string(method) == "greedy") greedy_keys = ex->selection.keys.size();
        if (std::string(method) == "optimal") {
          EXPECT_LE(ex->selection.keys.size(), greedy_keys) << what;
        }
      }
    }
  }
}

}  // namespace
}  // namespace keypose
