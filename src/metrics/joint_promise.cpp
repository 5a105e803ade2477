// Promises per joint (keypose/joint_promise.h): the rules, their patterns and their measure.

#include "keypose/joint_promise.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "keypose/kinematics.h"
#include "posed_joints.h"

namespace keypose {

using detail::PosedView;

namespace {

// One pattern element at pattern[p] against the byte c: whether it matches and where the next
// element starts. `*` is handled by the caller.
struct Step {
  bool matches = false;
  std::size_t next = 0;
};

Step match_one(std::string_view pattern, std::size_t p, char c) noexcept {
  const char head = pattern[p];
  if (head == '?') return {true, p + 1};
  if (head == '\\' && p + 1 < pattern.size()) return {pattern[p + 1] == c, p + 2};
  if (head != '[') return {head == c, p + 1};
  // A set: [!...] or [^...] negates; a ']' right after the opening (and negation) is a member.
  std::size_t i = p + 1;
  bool negate = false;
  if (i < pattern.size() && (pattern[i] == '!' || pattern[i] == '^')) {
    negate = true;
    ++i;
  }
  bool member = false;
  bool first = true;
  for (; i < pattern.size() && (first || pattern[i] != ']'); first = false) {
    char lo = pattern[i];
    if (lo == '\\' && i + 1 < pattern.size()) lo = pattern[++i];
    ++i;
    char hi = lo;
    if (i + 1 < pattern.size() && pattern[i] == '-' && pattern[i + 1] != ']') {
      hi = pattern[i + 1];
      if (hi == '\\' && i + 2 < pattern.size()) hi = pattern[++i + 1];
      i += 2;
    }
    const auto u = static_cast<unsigned char>(c);
    if (static_cast<unsigned char>(lo) <= u && u <= static_cast<unsigned char>(hi)) member = true;
  }
  if (i >= pattern.size()) return {head == c, p + 1};  // no closing ']': a literal '[', as fnmatch
  return {member != negate, i + 1};
}

std::string some_joint_names(const Skeleton& skeleton) {
  constexpr std::size_t kShown = 8;
  std::string names;
  for (std::size_t j = 0; j < skeleton.joints.size() && j < kShown; ++j)
    names += (j == 0 ? "" : ", ") + skeleton.joints[j].name;
  if (skeleton.joints.size() > kShown) names += ", ...";
  return fmt::format("{} ({} joints)", names, skeleton.joints.size());
}

double distance(const Vec3& a, const Vec3& b) noexcept {
  const double dx = a.x - b.x;
  const double dy = a.y - b.y;
  const double dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

bool rotates(const Joint& joint) noexcept {
  return std::any_of(joint.channels.begin(), joint.channels.end(),
                     [](ChannelType c) { return is_rotation(c); });
}

}  // namespace

bool joint_name_matches(std::string_view pattern, std::string_view name) noexcept {
  // Left to right; on a mismatch, the last '*' takes one byte more (the classic backtracking of
  // a single star: linear in practice, quadratic at worst).
  std::size_t p = 0;
  std::size_t n = 0;
  std::optional<std::size_t> star_p;
  std::size_t star_n = 0;
  while (n < name.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star_p = ++p;
      star_n = n;
      continue;
    }
    if (p < pattern.size()) {
      const Step s = match_one(pattern, p, name[n]);
      if (s.matches) {
        p = s.next;
        ++n;
        continue;
      }
    }
    if (!star_p) return false;
    p = *star_p;
    n = ++star_n;
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

Result<void> check_joint_promise(const JointPromise& rule, std::string_view field) {
  // The field is the error's data (Error::field), for a front-end to name as its user wrote it.
  const auto refuse = [field](std::string message) {
    return fail_field(ErrorCode::kInvalidArgument, std::string(field), std::move(message));
  };
  if (rule.pattern.empty()) return refuse("the pattern is empty");
  const auto bad = [](double v) { return !(v >= 0.0) || !std::isfinite(v); };
  if (bad(rule.max_error_cm)) {
    return refuse(fmt::format("\"{}\": max_error_cm must be a finite number > 0 (centimetres), got {}",
                              rule.pattern, rule.max_error_cm));
  }
  if (bad(rule.max_angle_deg)) {
    return refuse(fmt::format("\"{}\": max_angle_deg must be a finite number > 0 (degrees), got {}",
                              rule.pattern, rule.max_angle_deg));
  }
  if (rule.max_error_cm == 0.0 && rule.max_angle_deg == 0.0)
    return refuse(fmt::format("\"{}\": needs max_error_cm > 0 or max_angle_deg > 0", rule.pattern));
  return {};
}

Result<JointBounds> resolve_joint_promises(const Skeleton& skeleton, std::span<const JointPromise> rules) {
  if (auto ok = check_skeleton(skeleton, "skeleton"); !ok) return std::unexpected(ok.error());
  const std::size_t joints = skeleton.joints.size();
  JointBounds out;
  out.max_cm.assign(joints, 0.0);
  out.max_deg.assign(joints, 0.0);
  // The tightest bound wins: a smaller one replaces a larger, 0 (none) never replaces one.
  const auto tighten = [](double& bound, double rule) {
    if (rule > 0.0 && (bound == 0.0 || rule < bound)) bound = rule;
  };
  for (std::size_t r = 0; r < rules.size(); ++r) {
    const std::string field = fmt::format("budget.joints[{}]", r);
    if (auto ok = check_joint_promise(rules[r], field); !ok) return std::unexpected(ok.error());
    std::vector<std::size_t> matched;
    for (std::size_t j = 0; j < joints; ++j) {
      if (!joint_name_matches(rules[r].pattern, skeleton.joints[j].name)) continue;
      matched.push_back(j);
      tighten(out.max_cm[j], rules[r].max_error_cm);
      tighten(out.max_deg[j], rules[r].max_angle_deg);
    }
    if (matched.empty()) {
      return fail_field(ErrorCode::kInvalidArgument, field,
                        fmt::format("the pattern \"{}\" matches no joint (glob on joint names, case counts; "
                                    "the joints: {})",
                                    rules[r].pattern, some_joint_names(skeleton)));
    }
    out.matched.push_back(std::move(matched));
  }
  return out;
}

Result<std::vector<JointPromiseKept>> measure_joint_promises(const Motion& source,
                                                             const Motion& reconstructed,
                                                             std::span<const JointPromise> rules,
                                                             double unit_cm) {
  return detail::measure_joint_promises_posed(source, reconstructed, rules, unit_cm, nullptr, nullptr);
}

Result<std::vector<JointPromiseKept>> detail::measure_joint_promises_posed(
    const Motion& source, const Motion& reconstructed, std::span<const JointPromise> rules, double unit_cm,
    const PosedView* src_posed, const PosedView* rec_posed) {
  if (auto ok = check_motion(source, "source"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_motion(reconstructed, "reconstructed"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_same_shape(source, "source", reconstructed, "reconstructed"); !ok)
    return std::unexpected(ok.error());
  if (!(unit_cm > 0.0) || !std::isfinite(unit_cm)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, fmt::format("unit_cm must be > 0, got {}", unit_cm));
  }
  auto bounds = resolve_joint_promises(source.skeleton, rules);
  if (!bounds) return std::unexpected(bounds.error());
  std::vector<JointPromiseKept> out;
  if (rules.empty()) return out;
  // Every joint of both motions, posed here where the caller has not.
  std::vector<Vec3> src_own;
  std::vector<Vec3> rec_own;
  if (src_posed == nullptr) {
    if (auto ok = world_positions(source, src_own); !ok) return std::unexpected(ok.error());
  }
  if (rec_posed == nullptr) {
    if (auto ok = world_positions(reconstructed, rec_own); !ok) return std::unexpected(ok.error());
  }
  const PosedView src = src_posed != nullptr ? *src_posed : detail::every_joint(source, src_own);
  const PosedView rec = rec_posed != nullptr ? *rec_posed : detail::every_joint(reconstructed, rec_own);
  for (std::size_t r = 0; r < rules.size(); ++r) {
    JointPromiseKept kept;
    kept.rule = rules[r];
    kept.joints = bounds->matched[r];
    double worst_share = -1.0;
    for (std::size_t f = 0; f < source.frames; ++f) {
      for (const std::size_t j : kept.joints) {
        double share = 0.0;
        if (kept.rule.max_error_cm > 0.0) {
          const double cm = distance(src.at(f, j), rec.at(f, j)) * unit_cm;
          kept.measured_max_cm = std::max(kept.measured_max_cm, cm);
          share = cm / kept.rule.max_error_cm;
        }
        if (kept.rule.max_angle_deg > 0.0 && rotates(source.skeleton.joints[j])) {
          const double deg =
              angle_between_deg(joint_rotation(source.skeleton.joints[j], source.frame(f)),
                                joint_rotation(source.skeleton.joints[j], reconstructed.frame(f)));
          kept.measured_max_deg = std::max(kept.measured_max_deg, deg);
          share = std::max(share, deg / kept.rule.max_angle_deg);
        }
        if (share > worst_share) {
          worst_share = share;
          kept.worst_joint = j;
          kept.worst_frame = f;
        }
      }
    }
    kept.met = (kept.rule.max_error_cm == 0.0 || kept.measured_max_cm <= kept.rule.max_error_cm) &&
               (kept.rule.max_angle_deg == 0.0 || kept.measured_max_deg <= kept.rule.max_angle_deg);
    out.push_back(std::move(kept));
  }
  return out;
}

}  // namespace keypose
