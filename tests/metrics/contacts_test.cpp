// Foot contacts and the foot slide (keypose/contacts.h): a synthetic stepping figure whose
// contacts are known to the frame, the shared walks and runs, and the refusals.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "brute_force.h"
#include "budget/error_budget.h"
#include "keypose/contacts.h"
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

// Hips (static, 90 cm up) with a spine and head, and two legs: LeftUpLeg (no channels) ->
// LeftFoot (position channels: the ankle relative to the hip) -> LeftToe (5 cm ahead, End Site).
// 1 unit = 1 cm, 100 fps. Each foot stands on the floor (y = 0) except on its swing frames, where
// it lifts 20 cm and moves 40 cm forward.
constexpr std::size_t kFrames = 60;
struct Swing {
  std::size_t first;
  std::size_t last;
};
constexpr Swing kLeftSwing{20, 39};
constexpr Swing kRightSwing{30, 49};

ExtractOptions uniform_keys(std::size_t keys) {
  ExtractOptions o;
  o.keep_tpose = true;
  o.method = "uniform";
  o.budget = KeyBudget::keys(keys);
  return o;
}

ContactOptions thresholds(double height_cm, double speed_cm_per_s) {
  ContactOptions o;
  o.height_cm = height_cm;
  o.speed_cm_per_s = speed_cm_per_s;
  return o;
}

Motion stepping_figure() {
  Motion m;
  m.frame_time = 0.01;
  m.frames = kFrames;
  using C = ChannelType;
  auto joint = [&](std::string name, int parent, Vec3 offset, std::vector<ChannelType> channels) {
    Joint j;
    j.name = std::move(name);
    j.parent = parent;
    j.offset = offset;
    j.first_channel = m.skeleton.channel_count();
    j.channels = std::move(channels);
    m.skeleton.joints.push_back(std::move(j));
  };
  joint("Hips", -1, {0, 90, 0}, {});
  joint("Spine", 0, {0, 30, 0}, {});
  joint("Head", 1, {0, 30, 0}, {});
  m.skeleton.joints.back().end_sites.push_back({0, 10, 0});
  for (const char* side : {"Left", "Right"}) {
    const int up_leg = static_cast<int>(m.skeleton.joints.size());
    joint(std::string(side) + "UpLeg", 0, {side[0] == 'L' ? 10.0 : -10.0, 0, 0}, {});
    joint(std::string(side) + "Foot", up_leg, {0, -90, 0}, {C::kXposition, C::kYposition, C::kZposition});
    joint(std::string(side) + "Toe", up_leg + 1, {0, 0, 5}, {});
    m.skeleton.joints.back().end_sites.push_back({0, 0, 2});
  }
  m.values.assign(m.frames * m.skeleton.channel_count(), 0.0);
  for (std::size_t f = 0; f < m.frames; ++f) {
    for (int s = 0; s < 2; ++s) {
      const Swing swing = s == 0 ? kLeftSwing : kRightSwing;
      double forward = 0.0;
      double lift = 0.0;
      if (f > swing.last) forward = 40.0;
      if (f >= swing.first && f <= swing.last) {
        const double t =
            static_cast<double>(f - swing.first + 1) / static_cast<double>(swing.last - swing.first + 2);
        forward = 40.0 * t;
        lift = 20.0 * std::sin(std::numbers::pi * t);
      }
      const std::size_t c = m.skeleton.joints[s == 0 ? 4 : 7].first_channel;
      m.values[f * m.skeleton.channel_count() + c + 0] = 0.0;
      m.values[f * m.skeleton.channel_count() + c + 1] = -90.0 + lift;
      m.values[f * m.skeleton.channel_count() + c + 2] = forward;
    }
  }
  return m;
}

TEST(Contacts, SteppingFigureHasItsKnownContacts) {
  const Motion m = stepping_figure();
  auto c = detect_contacts(m, 1.0);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->legs, 2U);
  // Named foot and toe joints of both legs; the up legs are not named so.
  EXPECT_EQ(c->joints, (std::vector<std::size_t>{4, 5, 7, 8}));
  EXPECT_EQ(c->up_axis, 1);
  EXPECT_EQ(c->up_sign, 1);
  // The last standing frame before a lift and the first after a landing move fast by central
  // differences (their neighbour is in the air), so each stance ends one frame inside the swing.
  const std::vector<ContactInterval> expected = {
      {4, 0, kLeftSwing.first - 2},  {4, kLeftSwing.last + 2, kFrames - 1},
      {5, 0, kLeftSwing.first - 2},  {5, kLeftSwing.last + 2, kFrames - 1},
      {7, 0, kRightSwing.first - 2}, {7, kRightSwing.last + 2, kFrames - 1},
      {8, 0, kRightSwing.first - 2}, {8, kRightSwing.last + 2, kFrames - 1}};
  EXPECT_EQ(c->intervals, expected);
  EXPECT_EQ(c->contact_frames(), 2 * (19 + 19) + 2 * (29 + 9));
  EXPECT_DOUBLE_EQ(c->floor_cm[0], 0.0);
  EXPECT_DOUBLE_EQ(c->floor_cm[1], 0.0);
}

TEST(Contacts, ThresholdsMoveTheContacts) {
  const Motion m = stepping_figure();
  // A foot 20 cm up moving at up to ~4 m/s: with no height limit and a huge speed every frame stands.
  auto all = detect_contacts(m, 1.0, thresholds(100.0, 1e6));
  ASSERT_TRUE(all);
  EXPECT_EQ(all->contact_frames(), 4 * kFrames);
  // Speed 0: only the frames whose neighbours sit exactly where they do.
  auto still = detect_contacts(m, 1.0, thresholds(5.0, 0.0));
  ASSERT_TRUE(still);
  EXPECT_EQ(still->intervals.front(), (ContactInterval{4, 0, kLeftSwing.first - 2}));
}

TEST(Contacts, SlideOfAnExactAndOfASlidingReconstruction) {
  const Motion m = stepping_figure();
  auto c = detect_contacts(m, 1.0);
  ASSERT_TRUE(c);
  auto same = foot_slide(m, m, *c);
  ASSERT_TRUE(same) << same.error().message;
  EXPECT_DOUBLE_EQ(same->source_cm_per_s, 0.0);
  EXPECT_DOUBLE_EQ(same->reconstruction_cm_per_s, 0.0);
  EXPECT_DOUBLE_EQ(same->max_contact_error_cm, 0.0);
  EXPECT_EQ(same->contact_frames, c->contact_frames());
  // Two keys (first and last frame): the feet glide 40 cm over the whole clip, 40 cm / 0.59 s.
  const std::vector<std::size_t> ends = {0, kFrames - 1};
  auto glide = reconstruct(m, ends);
  ASSERT_TRUE(glide);
  auto slide = foot_slide(m, *glide, *c);
  ASSERT_TRUE(slide);
  EXPECT_NEAR(slide->reconstruction_cm_per_s, 40.0 / (0.01 * (kFrames - 1)), 1e-9);
  EXPECT_DOUBLE_EQ(slide->source_cm_per_s, 0.0);
  // The largest contact error: frame 0 and the last frame are keys; the worst is at the end of the
  // first stance of the right foot (frame 28 of 59: 40 * 28 / 59 cm off, horizontally) or the
  // start of the last stances; the lift is interpolated away (0 on the keys).
  double worst = 0.0;
  for (const ContactInterval& i : c->intervals) {
    for (std::size_t f = i.first; f <= i.last; ++f) {
      const double rebuilt = 40.0 * static_cast<double>(f) / static_cast<double>(kFrames - 1);
      const double source = f > (i.joint < 6 ? kLeftSwing.last : kRightSwing.last) ? 40.0 : 0.0;
      worst = std::max(worst, std::abs(rebuilt - source));
    }
  }
  EXPECT_NEAR(slide->max_contact_error_cm, worst, 1e-9);
  // 40 cm / 0.59 s = 68 cm/s > 50 cm/s: every step of the glide skates while a foot is low.
  EXPECT_DOUBLE_EQ(slide->reconstruction_skating_ratio, 1.0);
  EXPECT_GT(same->source_skating_ratio, 0.0);  // the landings: low and fast
  EXPECT_LT(same->source_skating_ratio, 0.25);
}

TEST(Contacts, Refusals) {
  Motion m = stepping_figure();
  for (double bad :
       {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    auto h = detect_contacts(m, 1.0, thresholds(bad, 20.0));
    ASSERT_FALSE(h);
    EXPECT_NE(h.error().message.find("contacts.height_cm"), std::string::npos) << h.error().message;
    auto s = detect_contacts(m, 1.0, thresholds(5.0, bad));
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("contacts.speed_cm_per_s"), std::string::npos);
    ExtractOptions o = uniform_keys(2);
    o.contacts.height_cm = bad;
    auto ex = extract_keys(m, o);
    ASSERT_FALSE(ex);
    EXPECT_EQ(ex.error().code, ErrorCode::kInvalidArgument);
  }
  EXPECT_FALSE(detect_contacts(m, 0.0));
  // A figure without legs: only the spine and head below the hips.
  Motion torso = m;
  torso.skeleton.joints.resize(3);
  torso.skeleton.joints[0].channels = {ChannelType::kXposition, ChannelType::kYposition,
                                       ChannelType::kZposition};
  torso.skeleton.joints[1].channels = {ChannelType::kZrotation};
  torso.skeleton.joints[1].first_channel = 3;
  torso.values.assign(torso.frames * torso.skeleton.channel_count(), 0.0);
  for (std::size_t f = 0; f < torso.frames; ++f) {
    torso.values[f * 4 + 1] = 90.0;
    torso.values[f * 4 + 3] = static_cast<double>(f);  // the spine bends: frames differ
  }
  auto none = detect_contacts(torso, 1.0);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(none.error().message.find("no feet found"), std::string::npos) << none.error().message;
  EXPECT_NE(none.error().message.find("*foot*, *ankle* or *toe*"), std::string::npos);
  // extract_keys still extracts, and says why there are no contacts.
  auto ex = extract_keys(torso, uniform_keys(2));
  ASSERT_TRUE(ex) << ex.error().message;
  EXPECT_FALSE(ex->contacts);
  EXPECT_FALSE(ex->foot_slide);
  EXPECT_NE(ex->contacts_note.find("no feet found"), std::string::npos);
  // Motions that do not match.
  auto c = detect_contacts(m, 1.0);
  ASSERT_TRUE(c);
  Motion shorter = m;
  shorter.frames = 10;
  shorter.values.resize(10 * m.channels());
  EXPECT_EQ(foot_slide(m, shorter, *c).error().code, ErrorCode::kMismatch);
}

TEST(Contacts, LeafChainWhenNoJointIsNamedAFoot) {
  Motion m = stepping_figure();
  for (Joint& j : m.skeleton.joints) {
    if (j.name.find("Foot") != std::string::npos) j.name = j.name.substr(0, j.name.size() - 4) + "Ank";
    if (j.name.find("Toe") != std::string::npos) j.name = j.name.substr(0, j.name.size() - 3) + "Tip";
  }
  auto feet = find_foot_joints(m.skeleton);
  ASSERT_TRUE(feet);
  EXPECT_EQ(*feet, (std::vector<std::size_t>{4, 5, 7, 8}));  // each leg's leaf and its parent
}

// Every shared walk and run: both feet found, both stand at least twice, and the stances (a
// foot's joints merged, gaps under 0.1 s closed) alternate between the feet.
TEST(ContactsData, WalksAndRunsAlternateFeet) {
  KEYPOSE_REQUIRE_DATA(dir);
  std::size_t checked = 0;
  for (const auto& row : test::read_manifest(dir)) {
    if (row.category != "walk" && row.category != "run") continue;
    LoadOptions load;
    if (row.file.ends_with(".amc"))
      load.skeleton = (dir / (row.file.substr(0, row.file.find('_')) + ".asf")).string();
    auto loaded = load_motion((dir / row.file).string(), load);
    ASSERT_TRUE(loaded) << row.file << ": " << loaded.error().message;
    ExtractOptions o = uniform_keys(2);
    o.keep_tpose = false;
    auto ex = extract_keys(std::move(*loaded), o);
    ASSERT_TRUE(ex) << row.file;
    ASSERT_TRUE(ex->contacts) << row.file << ": " << ex->contacts_note;
    const Contacts& c = *ex->contacts;
    ASSERT_EQ(c.legs, 2U) << row.file;
    ASSERT_EQ(c.joints.size(), 4U) << row.file;  // ankle and toe of each leg
    // The leg of a foot joint: the first two foot joints are one leg (skeleton order).
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> legs(2);
    for (const ContactInterval& i : c.intervals) {
      const std::size_t leg = i.joint <= c.joints[1] ? 0 : 1;
      legs[leg].emplace_back(i.first, i.last);
    }
    const auto gap = static_cast<std::size_t>(std::lround(0.1 / ex->analysed.frame_time));
    std::vector<std::tuple<std::size_t, std::size_t, int>> starts;  // first, last, leg
    for (int leg = 0; leg < 2; ++leg) {
      auto& iv = legs[static_cast<std::size_t>(leg)];
      std::sort(iv.begin(), iv.end());
      std::vector<std::pair<std::size_t, std::size_t>> merged;
      for (const auto& [a, b] : iv) {
        if (!merged.empty() && a <= merged.back().second + gap + 1) {
          merged.back().second = std::max(merged.back().second, b);
        } else {
          merged.emplace_back(a, b);
        }
      }
      EXPECT_GE(merged.size(), 2U) << row.file << " leg " << leg;
      for (const auto& m : merged) starts.emplace_back(m.first, m.second, leg);
    }
    std::sort(starts.begin(), starts.end());
    std::size_t changes = 0;
    for (std::size_t i = 1; i < starts.size(); ++i)
      changes += std::get<2>(starts[i]) != std::get<2>(starts[i - 1]) ? 1 : 0;
    // Alternating: at least 3 of 4 successive stances change feet (a walker who stops, or a
    // stride whose toe-off breaks a stance in two, repeats one foot once).
    EXPECT_GE(4 * changes, 3 * (starts.size() - 1)) << row.file;
    EXPECT_GE(changes, 3U) << row.file;
    ++checked;
  }
  EXPECT_EQ(checked, 13U);
}

// The contact promise against brute force: a random 12-frame motion of a 3-joint chain, joint 3
// "standing" on frames 2..5 and 8..10. For every key set holding the ends the promise (and the
// position bound, when given) is measured directly; the exact budget must give the fewest keys
// that keep it, the greedy one keys that keep it.
struct PromiseCase {
  double max_cm;
  double contact_cm;
};

TEST(ContactPromise, ExactBudgetMatchesBruteForce) {
  constexpr std::size_t n = 12;
  Motion m = test::chain_skeleton(3);
  const std::size_t channels = m.skeleton.channel_count();
  m.frames = n;
  m.values.resize(n * channels);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-40.0, 40.0);
  for (std::size_t f = 0; f < n; ++f) {
    for (std::size_t c = 0; c < channels; ++c) m.values[f * channels + c] = angle(rng) * (c < 3 ? 0.1 : 1.0);
  }
  Contacts contacts;
  contacts.frames = n;
  contacts.joints = {3};
  contacts.floor_cm = {0.0};
  contacts.intervals = {{3, 2, 5}, {3, 8, 10}};
  const double unit = 1.0;
  std::vector<std::size_t> rows(n);
  for (std::size_t f = 0; f < n; ++f) rows[f] = f;
  const auto feature_rows = extract_features(m, rows);
  ASSERT_TRUE(feature_rows) << feature_rows.error().message;
  const FeatureMatrix& features = *feature_rows;
  const auto src = world_positions(m);
  ASSERT_TRUE(src);
  const std::size_t points = fk_point_count(m.skeleton);
  for (Interpolation interp : {Interpolation::kLinear, Interpolation::kSlerp, Interpolation::kCubic}) {
    ReconstructOptions rebuild;
    rebuild.interpolation = interp;
    for (const PromiseCase pc : {PromiseCase{0.0, 3.0}, PromiseCase{0.0, 8.0}, PromiseCase{12.0, 4.0}}) {
      const detail::ContactPromise promise = detail::make_contact_promise(m, contacts, pc.contact_cm, unit);
      const auto keeps = [&](const std::vector<std::size_t>& keys) {
        const auto rebuilt = reconstruct(m, keys, rebuild);
        const auto rec = world_positions(*rebuilt);
        for (std::size_t f = 0; f < n; ++f) {
          for (std::size_t j = 0; j < m.skeleton.joints.size(); ++j) {
            const Vec3& a = (*src)[f * points + j];
            const Vec3& b = (*rec)[f * points + j];
            const double d =
                std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
            const bool standing = j == 3 && ((f >= 2 && f <= 5) || (f >= 8 && f <= 10));
            if (standing && d * unit > pc.contact_cm) return false;
            if (pc.max_cm > 0.0 && d * unit > pc.max_cm) return false;
          }
        }
        return true;
      };
      const std::size_t fewest = test::fewest_keys_by_brute_force(n, keeps);
      const SelectorInput input(m, features, rebuild, unit);
      const detail::ErrorBudget budget{.max_cm = pc.max_cm, .max_deg = 0.0, .contact = &promise};
      auto exact = detail::select_max_error(input, "optimal", {}, budget);
      ASSERT_TRUE(exact) << exact.error().message;
      EXPECT_EQ(exact->keys.size(), fewest)
          << interpolation_name(interp) << " " << pc.max_cm << " " << pc.contact_cm;
      EXPECT_TRUE(keeps(exact->keys));
      auto greedy = detail::select_max_error(input, "greedy", {}, budget);
      ASSERT_TRUE(greedy) << greedy.error().message;
      EXPECT_TRUE(keeps(greedy->keys)) << interpolation_name(interp);
      EXPECT_GE(greedy->keys.size(), fewest);
      // A method searched by bisection keeps it too.
      auto uniform = detail::select_max_error(input, "uniform", {}, budget);
      ASSERT_TRUE(uniform) << uniform.error().message;
      EXPECT_TRUE(keeps(uniform->keys));
    }
  }
}

// The promise on a shared run for every interpolation, greedy and exact: the report's largest
// contact error (the same measure) stays within it, and the exact budget needs no more keys.
TEST(ContactPromiseData, KeptOnARunForEveryInterpolation) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion((dir / "cmu/09_02.bvh").string());
  ASSERT_TRUE(loaded);
  for (const char* interp : {"linear", "slerp", "cubic"}) {
    std::size_t greedy_keys = 0;
    for (const char* method : {"greedy", "optimal"}) {
      ExtractOptions o;
      o.method = method;
      o.budget = KeyBudget::max_error(0.0, 0.0, 1.0);
      o.reconstruct.interpolation = *parse_interpolation(interp);
      auto ex = extract_keys(*loaded, o);
      ASSERT_TRUE(ex) << ex.error().message;
      ASSERT_TRUE(ex->foot_slide);
      EXPECT_LE(ex->foot_slide->max_contact_error_cm, 1.0) << method << " " << interp;
      if (std::string(method) == "greedy") greedy_keys = ex->selection.keys.size();
      if (std::string(method) == "optimal") {
        EXPECT_LE(ex->selection.keys.size(), greedy_keys) << interp;
      }
    }
  }
}

// extract_keys poses each motion once and shares the poses between the contacts, the slide and the
// promises per joint (src/metrics/posed_joints.h): its numbers are those of the public functions
// called on its motions, to the bit, with and without the promises.
TEST(ContactsData, AnExtractionsContactsAndSlideEqualThePublicFunctions) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto loaded = load_motion((dir / "cmu/02_01.bvh").string());
  ASSERT_TRUE(loaded);
  const std::vector<JointPromise> feet = {{"*Foot", 3.0, 0.0}, {"*Toe*", 0.0, 20.0}};
  struct Case {
    const char* method;
    KeyBudget budget;
  };
  KeyBudget contact_and_rules = KeyBudget::max_error(0.0, 0.0, 1.0);
  contact_and_rules.joints = feet;
  KeyBudget rules_alone = KeyBudget::max_error(4.0);
  rules_alone.joints = feet;
  for (const Case& c :
       {Case{"cosine", KeyBudget::keys(20)}, Case{"greedy", KeyBudget::max_error(0.0, 0.0, 1.0)},
        Case{"greedy", contact_and_rules}, Case{"greedy", rules_alone}}) {
    ExtractOptions o;
    o.method = c.method;
    o.budget = c.budget;
    auto ex = extract_keys(*loaded, o);
    ASSERT_TRUE(ex) << ex.error().message;
    ASSERT_TRUE(ex->contacts);
    ASSERT_TRUE(ex->foot_slide);
    const auto contacts = detect_contacts(ex->analysed, ex->unit.cm_per_unit, o.contacts);
    ASSERT_TRUE(contacts);
    EXPECT_EQ(ex->contacts->intervals, contacts->intervals) << c.method;
    EXPECT_EQ(ex->contacts->floor_cm, contacts->floor_cm) << c.method;
    const auto slide = foot_slide(ex->analysed, ex->reconstructed, *contacts);
    ASSERT_TRUE(slide);
    EXPECT_EQ(ex->foot_slide->source_cm_per_s, slide->source_cm_per_s) << c.method;
    EXPECT_EQ(ex->foot_slide->reconstruction_cm_per_s, slide->reconstruction_cm_per_s) << c.method;
    EXPECT_EQ(ex->foot_slide->max_contact_error_cm, slide->max_contact_error_cm) << c.method;
    EXPECT_EQ(ex->foot_slide->source_skating_ratio, slide->source_skating_ratio) << c.method;
    EXPECT_EQ(ex->foot_slide->reconstruction_skating_ratio, slide->reconstruction_skating_ratio) << c.method;
    if (c.budget.joints.empty()) continue;
    const auto kept =
        measure_joint_promises(ex->analysed, ex->reconstructed, c.budget.joints, ex->unit.cm_per_unit);
    ASSERT_TRUE(kept);
    ASSERT_EQ(ex->joint_promises.size(), kept->size());
    for (std::size_t r = 0; r < kept->size(); ++r) {
      EXPECT_EQ(ex->joint_promises[r].measured_max_cm, (*kept)[r].measured_max_cm) << r;
      EXPECT_EQ(ex->joint_promises[r].measured_max_deg, (*kept)[r].measured_max_deg) << r;
      EXPECT_EQ(ex->joint_promises[r].worst_frame, (*kept)[r].worst_frame) << r;
      EXPECT_TRUE((*kept)[r].met) << r;
    }
  }
}

}  // namespace
}  // namespace keypose
