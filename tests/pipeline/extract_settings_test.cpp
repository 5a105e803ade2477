// extract_options_from (keypose/extract_settings.h): the one place of the option-combination rules.
// The rules of the selectors are checked row by row of the selector table, so that a row's
// capabilities and the refusals cannot drift apart; the CLI and Python give the same refusals
// (python/tests/test_option_rules.py).

#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <string>
#include <string_view>

#include "keypose/compare.h"
#include "keypose/extract_settings.h"
#include "keypose/selectors.h"

namespace keypose {
namespace {

// The message of a refusal with its field (Error::described), or "" when the settings are taken.
std::string refusal(const ExtractSettings& s) {
  auto o = extract_options_from(s);
  if (o) return "";
  EXPECT_EQ(o.error().code, ErrorCode::kInvalidArgument);
  return o.error().described();
}

// Settings that give one control of the table a value.
ExtractSettings with_control(std::string_view method, std::string_view control) {
  ExtractSettings s;
  s.method = std::string(method);
  if (control == "objective") s.objective = "position";
  if (control == "max_segment") {
    s.objective = "position";
    s.max_segment = 5;
  }
  if (control == "saliency_threshold") s.saliency_threshold = 0.5;
  if (control == "swarm_size") s.swarm_size = 3;
  if (control == "iterations") s.iterations = 3;
  return s;
}

TEST(ExtractSettings, EveryControlGoesWithTheSelectorsThatReadIt) {
  std::set<std::string_view> controls;
  for (const SelectorInfo& row : selectors())
    controls.insert(row.can.controls.begin(), row.can.controls.end());
  ASSERT_EQ(controls, (std::set<std::string_view>{"objective", "max_segment", "saliency_threshold",
                                                  "swarm_size", "iterations"}))
      << "a new control needs a value in with_control";
  for (const SelectorInfo& row : selectors()) {
    for (std::string_view control : controls) {
      const std::string message = refusal(with_control(row.name, control));
      // max_segment is given with its objective, which is refused first by a selector without it.
      const std::string_view named =
          control == "max_segment" && !reads_control(row, "objective") ? "objective" : control;
      if (reads_control(row, named)) {
        EXPECT_EQ(message, "") << row.name << " " << control;
      } else {
        EXPECT_NE(message.find(std::string(named) + " applies to method "), std::string::npos) << message;
        EXPECT_NE(message.find("only, not method " + std::string(row.name)), std::string::npos) << message;
      }
    }
  }
  EXPECT_EQ(refusal(with_control("saliency", "swarm_size")),
            "swarm_size applies to method afsa or qpso only, not method saliency");
}

TEST(ExtractSettings, PinsAndTheAngleBudgetFollowTheTable) {
  for (const SelectorInfo& row : selectors()) {
    ExtractSettings pinned;
    pinned.method = std::string(row.name);
    pinned.pinned_frames = {3};
    EXPECT_EQ(refusal(pinned).empty(), row.can.pins) << row.name;
    if (!row.can.pins) {
      EXPECT_EQ(refusal(pinned), pins_refusal(row.name));
    }
    ExtractSettings angle;
    angle.method = std::string(row.name);
    angle.max_angle_deg = 10.0;
    EXPECT_EQ(refusal(angle).empty(), row.can.angle_budget) << row.name;
  }
  ExtractSettings angle;
  angle.method = "greedy";
  angle.max_angle_deg = 10.0;
  EXPECT_EQ(refusal(angle), "an angle budget (max_angle_deg) needs method optimal, not greedy");
  EXPECT_EQ(pins_refusal("kmeans"),
            "method kmeans cannot keep pinned frames (a rule of its own picks every key); pinned frames "
            "(pinned_frames) work with method cosine, greedy or optimal");
}

TEST(ExtractSettings, ValuesAndBudgetsAreRefusedNamingTheirFields) {
  const auto refused = [](auto set) {
    ExtractSettings s;
    set(s);
    return refusal(s);
  };
  EXPECT_EQ(refused([](ExtractSettings& s) { s.keys = 1; }), "keys: must be >= 2, got 1");
  EXPECT_EQ(refused([](ExtractSettings& s) { s.keys = -4; }), "keys: must be >= 2, got -4");
  EXPECT_EQ(refused([](ExtractSettings& s) { s.threads = 0; }), "threads: must be >= 1, got 0");
  EXPECT_EQ(refused([](ExtractSettings& s) { s.max_error_cm = 0.0; }),
            "max_error_cm: must be positive and finite, got 0");
  EXPECT_EQ(refused([](ExtractSettings& s) { s.unit_cm = -2.0; }),
            "unit_cm: must be positive and finite, got -2");
  EXPECT_EQ(refused([](ExtractSettings& s) { s.alpha = 1.0; }), "alpha must be in (-1, 1), got 1");
  EXPECT_EQ(refused([](ExtractSettings& s) { s.interp = "spline"; }),
            "interp must be linear, slerp, cubic or nlerp, got \"spline\"");
  EXPECT_EQ(refused([](ExtractSettings& s) { s.objective = "speed"; }),
            "objective must be e or position, got \"speed\"");
  EXPECT_EQ(refused([](ExtractSettings& s) {
              s.keys = 5;
              s.ratio = 10.0;
            }),
            "keys and ratio are two budgets: give one");
  EXPECT_EQ(
      refused([](ExtractSettings& s) {
        s.ratio = 10.0;
        s.joint_error = {{"*Hand*", 1.0}};
      }),
      "max_error_cm, max_angle_deg, max_contact_error_cm, joint_error and joint_angle are a budget of their "
      "own: give them without keys/ratio");
  EXPECT_EQ(refused([](ExtractSettings& s) { s.ratio = 150.0; }),
            "ratio must be in (0, 100] percent, got 150");
  EXPECT_EQ(refused([](ExtractSettings& s) {
              s.method = "optimal";
              s.max_segment = 4;
            }),
            "max_segment applies to objective position only");
  EXPECT_EQ(refused([](ExtractSettings& s) {
              s.method = "magic";
            }).rfind("unknown method \"magic\" (known: cosine", 0),
            0U);
}

TEST(ExtractSettings, GivenFieldsBecomeTheirOptions) {
  ExtractSettings s;
  s.method = "qpso";
  s.keys = 12;
  s.swarm_size = 7;
  s.iterations = 9;
  s.seed = 5;
  s.interp = "slerp";
  s.unit_cm = 2.0;
  s.threads = 3;
  auto o = extract_options_from(s);
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->budget.kind, KeyBudget::Kind::kCount);
  EXPECT_EQ(o->budget.count, 12U);
  EXPECT_EQ(o->selector.qpso.swarm_size, 7U);
  EXPECT_EQ(o->selector.qpso.iterations, 9U);
  EXPECT_FALSE(o->selector.afsa.swarm_size);  // the chosen swarm's group only
  EXPECT_EQ(o->selector.seed, 5U);
  EXPECT_EQ(o->reconstruct.interpolation, Interpolation::kSlerp);
  EXPECT_EQ(o->unit.user_cm_per_unit, 2.0);
  EXPECT_EQ(o->threads, 3U);

  ExtractSettings budget;
  budget.method = "optimal";
  budget.objective = "position";
  budget.max_segment = 40;
  budget.max_contact_error_cm = 1.5;
  budget.joint_angle = {{"*Leg", 4.0}};
  auto b = extract_options_from(budget);
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->budget.kind, KeyBudget::Kind::kMaxError);
  EXPECT_EQ(b->budget.max_cm, 0.0);
  EXPECT_EQ(b->budget.max_contact_cm, 1.5);
  ASSERT_EQ(b->budget.joints.size(), 1U);
  EXPECT_EQ(b->budget.joints[0].max_angle_deg, 4.0);
  EXPECT_EQ(b->selector.optimal.objective, OptimalControls::Objective::kPosition);
  EXPECT_EQ(b->selector.optimal.max_segment, 40U);
  // Nothing given: the defaults of ExtractOptions.
  auto d = extract_options_from({});
  ASSERT_TRUE(d);
  EXPECT_EQ(d->budget.kind, KeyBudget::Kind::kNone);
  EXPECT_EQ(d->selector.cosine.alpha, CosineOptions{}.alpha);
  EXPECT_FALSE(d->unit.user_cm_per_unit);
}

// compare's settings (compare_options_from): the rows' base is extract's cosine options, the
// optimal row's controls are checked as extract checks them for method optimal.
TEST(CompareSettings, RefusedNamingTheirFieldsAndTakenAsOptions) {
  const auto refused = [](auto set) {
    CompareSettings s;
    set(s);
    auto o = compare_options_from(s);
    return o ? std::string() : o.error().described();
  };
  EXPECT_EQ(refused([](CompareSettings& s) { s.keys = 1; }), "keys: must be >= 2, got 1");
  EXPECT_EQ(refused([](CompareSettings& s) { s.alpha = 1.0; }), "alpha must be in (-1, 1), got 1");
  EXPECT_EQ(refused([](CompareSettings& s) { s.threads = 0; }), "threads: must be >= 1, got 0");
  EXPECT_EQ(refused([](CompareSettings& s) { s.unit_cm = 0.0; }),
            "unit_cm: must be positive and finite, got 0");
  EXPECT_EQ(refused([](CompareSettings& s) { s.interp = "cubicish"; }),
            "interp must be linear, slerp, cubic or nlerp, got \"cubicish\"");
  EXPECT_EQ(refused([](CompareSettings& s) { s.methods = {"uniform", "nosuch"}; }),
            "unknown method \"nosuch\" (known: " + selector_names() + ")");
  EXPECT_EQ(refused([](CompareSettings& s) { s.max_segment = 4; }),
            "max_segment applies to objective position only");
  EXPECT_EQ(refused([](CompareSettings& s) { s.objective = "cm"; }),
            "objective must be e or position, got \"cm\"");

  CompareSettings s;
  s.keys = 7;
  s.methods = {"uniform", "optimal"};
  s.alpha = 0.9;
  s.interp = "slerp";
  s.seed = 5;
  s.unit_cm = 2.5;
  s.objective = "position";
  s.max_segment = 12;
  s.threads = 3;
  auto o = compare_options_from(s);
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->keys, std::optional<std::size_t>(7));
  EXPECT_EQ(o->methods, (std::vector<std::string>{"uniform", "optimal"}));
  EXPECT_EQ(o->base.method, "cosine");
  EXPECT_EQ(o->base.selector.cosine.alpha, 0.9);
  EXPECT_EQ(o->base.reconstruct.interpolation, Interpolation::kSlerp);
  EXPECT_EQ(o->base.selector.seed, 5u);
  EXPECT_EQ(o->base.unit.user_cm_per_unit, std::optional<double>(2.5));
  EXPECT_EQ(o->base.selector.optimal.objective, OptimalControls::Objective::kPosition);
  EXPECT_EQ(o->base.selector.optimal.max_segment, 12u);
  EXPECT_EQ(o->base.threads, 3u);
  auto defaults = compare_options_from({});
  ASSERT_TRUE(defaults);
  EXPECT_FALSE(defaults->keys.has_value());
  EXPECT_EQ(defaults->base.selector.optimal.objective, OptimalControls::Objective::kE);
}

// extract_keys' errors name the fields of ExtractOptions; settings_field_of names the field of an
// error (data) as the settings field it came from, budget.joints[i] by the kind of its rule's
// bound; settings_fields_in the option fields a message's text names.
TEST(ExtractSettings, OptionFieldsOfAnErrorAreNamedAsTheSettings) {
  ExtractSettings s;
  s.joint_error = {{"*Hand*", 1.0}, {"Nosuch*", 2.0}};
  s.joint_angle = {{"*Leg", 3.0}};
  auto o = extract_options_from(s);
  ASSERT_TRUE(o) << o.error().described();
  EXPECT_EQ(settings_field_of("budget.joints[0]", *o), "joint_error");
  EXPECT_EQ(settings_field_of("budget.joints[1]", *o), "joint_error");
  EXPECT_EQ(settings_field_of("budget.joints[2]", *o), "joint_angle");
  EXPECT_EQ(settings_field_of("budget.joints[3]", *o), "budget.joints[3]");  // no such rule: as it is
  EXPECT_EQ(settings_field_of("budget.joints[x]", *o), "budget.joints[x]");
  EXPECT_EQ(settings_field_of("keys", *o), "keys");
  EXPECT_EQ(settings_field_of("", *o), "");
  EXPECT_EQ(settings_fields_in("max_cm and max_deg, not unit.user_cm_per_unit"),
            "max_error_cm and max_angle_deg, not unit_cm");
}

// A rule's bad bound refused by check_extract_options comes back with the settings' field.
TEST(ExtractSettings, AJointRuleRefusedNamesItsListAsTheField) {
  ExtractSettings s;
  s.joint_error = {{"Hips", 1.0}};
  s.joint_angle = {{"*Leg", -3.0}};
  auto o = extract_options_from(s);
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().field, "joint_angle");
  EXPECT_EQ(o.error().described(),
            "joint_angle: \"*Leg\": max_angle_deg must be a finite number > 0 (degrees), got -3");
  // A bound of 0 leaves the rule without a kind of its own: named by the list it was given in.
  s.joint_angle = {{"*Leg", 0.0}};
  o = extract_options_from(s);
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().described(), "joint_angle: \"*Leg\": needs max_error_cm > 0 or max_angle_deg > 0");
  s.joint_angle.clear();
  s.joint_error = {{"Hips", 1.0}, {"x", -1.0}};
  o = extract_options_from(s);
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().described(),
            "joint_error: \"x\": max_error_cm must be a finite number > 0 (centimetres), got -1");
}

// The ranges a help text states are the ones the checks apply: a value just inside is taken, one
// just outside refused, for every field that has a range.
TEST(ExtractSettings, EveryRangeOfTheHelpIsTheOneChecked) {
  struct Case {
    std::string_view field;
    std::string_view range;
    void (*inside)(ExtractSettings&);
    void (*outside)(ExtractSettings&);
  };
  const Case cases[] = {
      {"keys", "INT>=2", [](ExtractSettings& s) { s.keys = 2; }, [](ExtractSettings& s) { s.keys = 1; }},
      {"ratio", "PCT in (0, 100]", [](ExtractSettings& s) { s.ratio = 100.0; },
       [](ExtractSettings& s) { s.ratio = 0.0; }},
      {"alpha", "NUM in (-1, 1)", [](ExtractSettings& s) { s.alpha = -0.99; },
       [](ExtractSettings& s) { s.alpha = -1.0; }},
      {"max_error_cm", "NUM>0", [](ExtractSettings& s) { s.max_error_cm = 1e-9; },
       [](ExtractSettings& s) { s.max_error_cm = 0.0; }},
      {"max_angle_deg", "NUM>0",
       [](ExtractSettings& s) {
         s.method = "optimal";
         s.max_angle_deg = 1e-9;
       },
       [](ExtractSettings& s) {
         s.method = "optimal";
         s.max_angle_deg = 0.0;
       }},
      {"max_contact_error_cm", "NUM>0", [](ExtractSettings& s) { s.max_contact_error_cm = 1e-9; },
       [](ExtractSettings& s) { s.max_contact_error_cm = -1.0; }},
      {"unit_cm", "NUM>0", [](ExtractSettings& s) { s.unit_cm = 1e-9; },
       [](ExtractSettings& s) { s.unit_cm = 0.0; }},
      {"saliency_threshold", "NUM>=0",
       [](ExtractSettings& s) {
         s.method = "saliency";
         s.saliency_threshold = 0.0;
       },
       [](ExtractSettings& s) {
         s.method = "saliency";
         s.saliency_threshold = -1e-9;
       }},
      {"contact_height_cm", "NUM>=0", [](ExtractSettings& s) { s.contact_height_cm = 0.0; },
       [](ExtractSettings& s) { s.contact_height_cm = -1e-9; }},
      {"contact_speed_cm_per_s", "NUM>=0", [](ExtractSettings& s) { s.contact_speed_cm_per_s = 0.0; },
       [](ExtractSettings& s) { s.contact_speed_cm_per_s = -1e-9; }},
      {"max_segment", "INT>=1",
       [](ExtractSettings& s) {
         s.method = "optimal";
         s.objective = "position";
         s.max_segment = 1;
       },
       [](ExtractSettings& s) {
         s.method = "optimal";
         s.objective = "position";
         s.max_segment = 0;
       }},
      {"swarm_size", "INT>=1",
       [](ExtractSettings& s) {
         s.method = "afsa";
         s.swarm_size = 1;
       },
       [](ExtractSettings& s) {
         s.method = "afsa";
         s.swarm_size = 0;
       }},
      {"iterations", "INT>=1",
       [](ExtractSettings& s) {
         s.method = "qpso";
         s.iterations = 1;
       },
       [](ExtractSettings& s) {
         s.method = "qpso";
         s.iterations = -1;
       }},
      {"threads", "INT>=1", [](ExtractSettings& s) { s.threads = 1; },
       [](ExtractSettings& s) { s.threads = 0; }},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(settings_range(c.field), c.range) << c.field;
    ExtractSettings in;
    c.inside(in);
    EXPECT_EQ(refusal(in), "") << c.field;
    ExtractSettings out;
    c.outside(out);
    EXPECT_NE(refusal(out).find(std::string(c.field)), std::string::npos) << c.field << ": " << refusal(out);
  }
  EXPECT_EQ(settings_range("method"), "");
  ExtractSettings nan;
  nan.max_error_cm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refusal(nan), "max_error_cm: must be positive and finite, got nan");
}

}  // namespace
}  // namespace keypose
