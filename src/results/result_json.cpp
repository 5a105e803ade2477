// The result JSON of the output contract (keypose/result_json.h).

#include "keypose/result_json.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "keypose/motion.h"
#include "keypose/name_text.h"

namespace keypose {

namespace {

using Json = nlohmann::ordered_json;

// Names (files, joints) are bytes; JSON holds UTF-8 text: every name goes through name_text.
std::vector<std::string> names_text(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  out.reserve(names.size());
  for (const std::string& n : names) out.push_back(name_text(n));
  return out;
}

Json synthetic_json(const std::vector<SyntheticFrame>& frames) {
  Json a = Json::array();
  for (const SyntheticFrame& s : frames)
    a.push_back({{"frame", s.frame}, {"kind", synthetic_frame_kind_name(s.kind)}});
  return a;
}

// The params that count something (keys, seeds, iterations, segments, ...). A selection holds
// every param as a double (select.h); these are written as JSON integers ("keys": 20, not 20.0),
// so that a reader that types its fields (nlohmann's get<std::size_t>, Python's int) gets one.
bool is_count_param(std::string_view name) noexcept {
  static constexpr std::array<std::string_view, 20> kCounts = {"keys",
                                                               "requested_keys",
                                                               "clusters",
                                                               "seed",
                                                               "swarm_size",
                                                               "iterations",
                                                               "pca_dims",
                                                               "curves",
                                                               "candidates",
                                                               "below_threshold",
                                                               "filled",
                                                               "posed_frames",
                                                               "longest_segment",
                                                               "max_segment",
                                                               "tested_segments",
                                                               "screened_segments",
                                                               "kmeans_iterations",
                                                               "order_inversions",
                                                               "order_pairs",
                                                               "pinned"};
  return std::find(kCounts.begin(), kCounts.end(), name) != kCounts.end();
}

// params in their order: a count with a whole value up to 2^53 (exact in a double) as an
// integer, everything else as the double it is.
Json params_json(const KeySelection& selection) {
  constexpr double kExactLimit = 9007199254740992.0;  // 2^53: every whole double up to it is exact
  Json params = Json::object();
  for (const auto& [name, value] : selection.params) {
    if (is_count_param(name) && value >= 0 && value <= kExactLimit && std::floor(value) == value) {
      params[name] = static_cast<std::uint64_t>(value);
    } else {
      params[name] = value;
    }
  }
  return params;
}

bool rotates(const Joint& joint) {
  return std::any_of(joint.channels.begin(), joint.channels.end(),
                     [](ChannelType c) { return is_rotation(c); });
}

Json foot_slide_json(const FootSlide& s) {
  return {{"source_cm_per_s", s.source_cm_per_s},
          {"reconstruction_cm_per_s", s.reconstruction_cm_per_s},
          {"max_contact_error_cm", s.max_contact_error_cm},
          {"source_skating_ratio", s.source_skating_ratio},
          {"reconstruction_skating_ratio", s.reconstruction_skating_ratio},
          {"contact_frames", s.contact_frames}};
}

Json error_json(const Extraction& ex) {
  Json err;
  err["paper_E"] = ex.paper_E;
  err["feature_E"] = ex.feature_E;
  err["interpolation"] = interpolation_name(ex.reconstruct.interpolation);
  err["unwrap"] = ex.reconstruct.unwrap_angles;
  if (!ex.position) return err;
  const PositionError& p = *ex.position;
  err["position_mean_cm"] = p.mean_cm;
  err["position_rms_cm"] = p.rms_cm;
  err["position_max_cm"] = p.max_cm;
  err["position_p95_cm"] = p.p95_cm;
  err["unit_cm"] = ex.unit.cm_per_unit;  // units: which centimetres these are
  err["unit_source"] = unit_source_name(ex.unit.source);
  err["worst_frame"] = ex.file_frame(p.worst.frame);
  err["worst_joint"] = name_text(p.worst.joint_name);
  err["worst"] = {
      {"frame", ex.file_frame(p.worst.frame)}, {"joint", name_text(p.worst.joint_name)}, {"cm", p.max_cm}};
  err["foot_slide"] = ex.foot_slide ? foot_slide_json(*ex.foot_slide) : Json(nullptr);
  if (!ex.angles_measured) return err;
  err["angle_mean_deg"] = p.angle_mean_deg;
  err["angle_max_deg"] = p.angle_max_deg;
  // Per joint, skeleton order; joints without rotation channels have no angle and are left out.
  Json joints = Json::array();
  const Skeleton& sk = ex.analysed.skeleton;
  for (std::size_t j = 0; j < sk.joints.size() && j < p.joint_mean_deg.size(); ++j) {
    if (!rotates(sk.joints[j])) continue;
    joints.push_back({{"joint", name_text(sk.joints[j].name)},
                      {"mean_deg", p.joint_mean_deg[j]},
                      {"max_deg", p.joint_max_deg[j]}});
  }
  if (!joints.empty()) err["joint_angles"] = std::move(joints);
  return err;
}

std::string dump(const Json& j, int indent) { return j.dump(indent); }

// The foot contacts as file frames; [] when no feet were found (contacts_note says why).
Json contacts_json(const Extraction& ex) {
  Json list = Json::array();
  if (!ex.contacts) return list;
  for (const ContactInterval& c : ex.contacts->intervals) {
    list.push_back({{"joint", name_text(ex.analysed.skeleton.joints[c.joint].name)},
                    {"first", ex.file_frame(c.first)},
                    {"last", ex.file_frame(c.last)}});
  }
  return list;
}

Json contact_rule_json(const Extraction& ex) {
  if (!ex.contacts) return {{"found", false}, {"note", name_text(ex.contacts_note)}};  // may name joints
  const Contacts& c = *ex.contacts;
  Json feet = Json::array();
  for (std::size_t j : c.joints) feet.push_back(name_text(ex.analysed.skeleton.joints[j].name));
  return {{"found", true},
          {"feet", std::move(feet)},
          {"legs", c.legs},
          {"up", fmt::format("{}{}", c.up_sign < 0 ? '-' : '+', "XYZ"[c.up_axis])},
          {"height_cm", c.options.height_cm},
          {"speed_cm_per_s", c.options.speed_cm_per_s},
          {"skate_speed_cm_per_s", c.options.skate_speed_cm_per_s},
          {"contact_frames", c.contact_frames()}};
}

// The promises of an error budget and whether the reconstruction keeps each (max measured per
// rule); null when none was given.
Json promises_json(const Extraction& ex) {
  if (ex.contact_promise_cm == 0.0 && ex.joint_promises.empty()) return nullptr;
  Json j;
  if (ex.contact_promise_cm > 0.0 && ex.foot_slide) {
    const double measured = ex.foot_slide->max_contact_error_cm;
    j["contact"] = {{"max_cm", ex.contact_promise_cm},
                    {"measured_max_cm", measured},
                    {"met", measured <= ex.contact_promise_cm}};
  } else {
    j["contact"] = nullptr;
  }
  Json rules = Json::array();
  const Skeleton& sk = ex.analysed.skeleton;
  for (const JointPromiseKept& k : ex.joint_promises) {
    Json joints = Json::array();
    for (std::size_t jt : k.joints) joints.push_back(name_text(sk.joints[jt].name));
    const auto bound = [](double v) { return v > 0.0 ? Json(v) : Json(nullptr); };
    rules.push_back(
        {{"pattern", name_text(k.rule.pattern)},
         {"max_error_cm", bound(k.rule.max_error_cm)},
         {"max_angle_deg", bound(k.rule.max_angle_deg)},
         {"joints", std::move(joints)},
         {"measured_max_cm", k.rule.max_error_cm > 0.0 ? Json(k.measured_max_cm) : Json(nullptr)},
         {"measured_max_deg", k.rule.max_angle_deg > 0.0 ? Json(k.measured_max_deg) : Json(nullptr)},
         {"worst",
          {{"frame", ex.file_frame(k.worst_frame)}, {"joint", name_text(sk.joints[k.worst_joint].name)}}},
         {"met", k.met}});
  }
  j["joints"] = std::move(rules);
  return j;
}

}  // namespace

std::string extraction_json(const Extraction& ex, const ResultJsonOptions& options) {
  Json j;
  j["file"] = name_text(ex.source_file);
  j["format"] = source_format_name(ex.analysed.format);
  j["frames_in_file"] = ex.frames_in_file;
  j["frames"] = ex.analysed.frames;
  j["skipped_frames"] = ex.skipped_frames;
  j["first_frame"] = ex.first_frame;
  j["leading_synthetic_frames"] = synthetic_json(ex.leading_synthetic);
  j["frame_time"] = ex.analysed.frame_time;
  j["channels"] = ex.analysed.channels();
  j["feature_dims"] = ex.features.dims;
  j["feature_preset"] = ex.features.preset;
  j["excluded_joints"] = names_text(ex.features.excluded_joints);
  j["method"] = ex.selection.method;
  j["params"] = params_json(ex.selection);
  j["keys"] = ex.file_keys();
  j["key_count"] = ex.selection.keys.size();
  j["compression_ratio_pct"] = ex.compression_ratio_pct();
  j["last_key_added"] = ex.selection.last_key_added;
  j["error"] = error_json(ex);
  if (options.gltf_record) j["gltf"] = Json::parse(*options.gltf_record);
  j["contacts"] = contacts_json(ex);
  j["contact_rule"] = contact_rule_json(ex);
  j["promises"] = promises_json(ex);
  Json t;
  t["features"] = ex.timing.features_ms;
  t["select"] = ex.timing.select_ms;
  t["reconstruct"] = ex.timing.reconstruct_ms;
  t["metrics"] = ex.timing.metrics_ms;
  t["position"] = ex.timing.position_ms;
  t["contacts"] = ex.timing.contacts_ms;
  t["total"] = ex.timing.total_ms;
  j["timing_ms"] = t;
  if (options.batch_time_ms) j["batch_time_ms"] = *options.batch_time_ms;
  if (options.run_record) j["run"] = Json::parse(*options.run_record);
  return dump(j, options.indent);
}

std::string comparison_json(const Comparison& c, const ResultJsonOptions& options) {
  Json j;
  j["file"] = name_text(c.source_file);
  j["keys"] = c.keys;
  j["keys_from"] = c.keys_given ? std::string("given") : fmt::format("cosine at alpha {}", c.alpha);
  j["interpolation"] = interpolation_name(c.reconstruct.interpolation);
  j["unwrap"] = c.reconstruct.unwrap_angles;
  j["unit_cm"] = c.unit.cm_per_unit;
  j["unit_source"] = unit_source_name(c.unit.source);  // units
  j["frames"] = c.frames;
  j["frames_in_file"] = c.frames_in_file;
  Json rows = Json::array();
  for (const CompareRow& row : c.rows) {
    const PositionError& p = row.position;
    Json r;
    r["method"] = row.method;
    r["key_count"] = row.selection.keys.size();
    r["compression_ratio_pct"] = row.compression_ratio_pct;
    r["paper_E"] = row.paper_E;
    r["feature_E"] = row.feature_E;
    r["position_mean_cm"] = p.mean_cm;
    r["position_rms_cm"] = p.rms_cm;
    r["position_max_cm"] = p.max_cm;
    r["position_p95_cm"] = p.p95_cm;
    r["worst"] = {
        {"frame", row.worst_file_frame}, {"joint", name_text(p.worst.joint_name)}, {"cm", p.worst.cm}};
    r["angle_mean_deg"] = p.angle_mean_deg;
    r["angle_max_deg"] = p.angle_max_deg;
    r["foot_slide"] = row.foot_slide ? foot_slide_json(*row.foot_slide) : Json(nullptr);
    r["select_ms"] = row.select_ms;
    r["time_ms"] = row.time_ms;
    r["params"] = params_json(row.selection);
    r["keys"] = row.file_keys;
    rows.push_back(std::move(r));
  }
  j["methods"] = std::move(rows);
  return dump(j, options.indent);
}

std::string extract_options_json(const ExtractOptions& o) {
  Json j;
  j["method"] = o.method;
  Json budget;
  switch (o.budget.kind) {
    case KeyBudget::Kind::kNone: budget["kind"] = "none"; break;
    case KeyBudget::Kind::kCount: budget = {{"kind", "keys"}, {"keys", o.budget.count}}; break;
    case KeyBudget::Kind::kRatio: budget = {{"kind", "ratio"}, {"ratio_pct", o.budget.ratio_pct}}; break;
    case KeyBudget::Kind::kMaxError:
      budget = {{"kind", "max_error"}, {"max_cm", o.budget.max_cm}};
      if (o.budget.max_contact_cm > 0) budget["max_contact_cm"] = o.budget.max_contact_cm;
      if (!o.budget.joints.empty()) {  // absent before the promises per joint existed
        Json rules = Json::array();
        for (const JointPromise& r : o.budget.joints)
          rules.push_back({{"pattern", name_text(r.pattern)},
                           {"max_error_cm", r.max_error_cm},
                           {"max_angle_deg", r.max_angle_deg}});
        budget["joints"] = std::move(rules);
      }
      break;
  }
  j["budget"] = budget;
  const SelectorOptions& s = o.selector;
  auto swarm = [](const SwarmControls& c) {
    return Json{{"swarm_size", c.swarm_size ? Json(*c.swarm_size) : Json(nullptr)},
                {"iterations", c.iterations ? Json(*c.iterations) : Json(nullptr)}};
  };
  j["selector"] = {
      {"alpha", s.cosine.alpha},
      {"seed", s.seed},
      {"objective", s.optimal.objective == OptimalControls::Objective::kPosition ? "position" : "e"},
      {"max_segment", s.optimal.max_segment},
      {"saliency_threshold", s.saliency.threshold},
      {"afsa", swarm(s.afsa)},
      {"qpso", swarm(s.qpso)}};
  j["features"] = {{"exclude_joints", names_text(o.features.exclude_joints)},
                   {"drop_root_translation", o.features.drop_root_translation}};
  j["keep_tpose"] = o.keep_tpose;
  j["reconstruct"] = {{"interpolation", interpolation_name(o.reconstruct.interpolation)},
                      {"unwrap", o.reconstruct.unwrap_angles}};
  j["unit_cm"] = o.unit.user_cm_per_unit ? Json(*o.unit.user_cm_per_unit) : Json(nullptr);
  j["angles"] = o.measure.angles;
  j["contacts"] = {{"height_cm", o.contacts.height_cm},
                   {"speed_cm_per_s", o.contacts.speed_cm_per_s},
                   {"skate_speed_cm_per_s", o.contacts.skate_speed_cm_per_s}};
  if (!o.pinned_frames.empty()) j["pinned_frames"] = o.pinned_frames;  // absent before pins existed
  return j.dump();
}

std::string synthetic_frames_json(const std::vector<SyntheticFrame>& frames) {
  return synthetic_json(frames).dump();
}

}  // namespace keypose
