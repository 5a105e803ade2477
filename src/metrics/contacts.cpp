// Foot contacts in the source and the foot slide of a reconstruction (keypose/contacts.h).

#include "keypose/contacts.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "contact_promise.h"
#include "core/body_layout.h"
#include "keypose/kinematics.h"
#include "keypose/units.h"
#include "kinematics/fk_kernels.h"
#include "posed_joints.h"

namespace keypose {

namespace {

// The words that name a foot joint (ASCII case ignored).
constexpr std::array<std::string_view, 3> kFootWords = {"foot", "ankle", "toe"};

bool names_foot(std::string_view name) noexcept {
  for (std::string_view word : kFootWords) {
    for (std::size_t i = 0; i + word.size() <= name.size(); ++i) {
      if (detail::ascii_iequal(name.substr(i, word.size()), word)) return true;
    }
  }
  return false;
}

double axis_value(const Vec3& v, int axis) noexcept { return axis == 0 ? v.x : axis == 1 ? v.y : v.z; }

// The distance between a and b perpendicular to the up axis.
double horizontal_distance(const Vec3& a, const Vec3& b, int up_axis) noexcept {
  const double dx = up_axis == 0 ? 0.0 : a.x - b.x;
  const double dy = up_axis == 1 ? 0.0 : a.y - b.y;
  const double dz = up_axis == 2 ? 0.0 : a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

double distance(const Vec3& a, const Vec3& b) noexcept {
  const double dx = a.x - b.x;
  const double dy = a.y - b.y;
  const double dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

std::string looked_for() {
  return "looked for the legs (the branches of the pelvis, the first joint with two or more children down from "
         "the root, that do not hold the joint named *head*) and in them the joints named *foot*, *ankle* or "
         "*toe* (any case), else each leg's deepest leaf joint and its parent";
}

Result<void> check_positive_frame_time(const Motion& motion, std::string_view what) {
  if (!(motion.frame_time > 0.0) || !std::isfinite(motion.frame_time)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{}: the foot speeds need a frame_time > 0, got {}", what, motion.frame_time));
  }
  return {};
}

}  // namespace

Result<detail::ChainPositions> detail::ChainPositions::pose(const Motion& motion,
                                                            std::span<const std::size_t> joints,
                                                            Workspace* workspace) {
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  constexpr std::size_t kLanes = kFkWideLanes;
  const Skeleton& sk = motion.skeleton;
  std::vector<bool> kept(sk.joints.size(), false);
  for (std::size_t j : joints) {
    for (long a = static_cast<long>(j); a >= 0 && !kept[static_cast<std::size_t>(a)];
         a = sk.joints[static_cast<std::size_t>(a)].parent)
      kept[static_cast<std::size_t>(a)] = true;
  }
  ChainPositions out;
  out.slot_.assign(sk.joints.size(), kNone);
  // The chains as a skeleton of their own that reads the motion's rows where they are (each joint
  // keeps its first_channel): no copy of the channels.
  Skeleton chain;
  std::vector<bool> has_child;
  for (std::size_t j = 0; j < sk.joints.size(); ++j) {
    if (!kept[j]) continue;
    Joint joint = sk.joints[j];
    // Parents come before their children (check_motion), so the parent's slot is known.
    joint.parent =
        joint.parent < 0 ? -1 : static_cast<int>(out.slot_[static_cast<std::size_t>(joint.parent)]);
    if (joint.parent >= 0) has_child[static_cast<std::size_t>(joint.parent)] = true;
    joint.end_sites.clear();
    out.slot_[j] = chain.joints.size();
    chain.joints.push_back(std::move(joint));
    has_child.push_back(false);
  }
  // A joint's position depends on its parent's rotation, not its own: the rotation channels that
  // end a chain's last joint (the toes) are not turned.
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    std::vector<ChannelType>& channels = chain.joints[i].channels;
    while (!has_child[i] && !channels.empty() && is_rotation(channels.back())) channels.pop_back();
  }
  const std::size_t points = chain.joints.size();
  out.points_ = points;
  if (workspace != nullptr) out.positions_ = workspace->take_points(motion.frames * points);
  out.positions_.resize(motion.frames * points);
  // Posed kLanes frames at a time by the lanes that give the scalar world_positions' numbers to the
  // bit (forward_kinematics_exact_lanes), the lanes' coordinates then laid out as Vec3 per frame.
  std::vector<double> lanes =
      workspace != nullptr
          ? workspace->take_values(points * 3 * kLanes + fk_lanes_scratch_size(chain, kLanes))
          : std::vector<double>{};
  lanes.resize(points * 3 * kLanes + fk_lanes_scratch_size(chain, kLanes));
  const std::span<double> lane_out(lanes.data(), points * 3 * kLanes);
  const std::span<double> scratch = std::span<double>(lanes).subspan(points * 3 * kLanes);
  const std::size_t width = motion.channels();
  std::array<const double*, kLanes> rows{};
  for (std::size_t f0 = 0; f0 < motion.frames; f0 += kLanes) {
    const std::size_t n = std::min(kLanes, motion.frames - f0);
    for (std::size_t l = 0; l < n; ++l) rows[l] = motion.values.data() + (f0 + l) * width;
    forward_kinematics_exact_lanes(chain, std::span<const double* const>(rows.data(), n), lane_out, scratch);
    for (std::size_t l = 0; l < n; ++l) {
      Vec3* to = out.positions_.data() + (f0 + l) * points;
      for (std::size_t j = 0; j < points; ++j) {
        const double* c = lane_out.data() + j * 3 * kLanes + l;
        to[j] = {c[0], c[kLanes], c[2 * kLanes]};
      }
    }
  }
  if (workspace != nullptr) workspace->give_back(std::move(lanes));
  return out;
}

void detail::ChainPositions::give_back_to(Workspace* workspace) noexcept {
  if (workspace != nullptr) workspace->give_back(std::move(positions_));
}

std::size_t Contacts::contact_frames() const noexcept {
  std::size_t n = 0;
  for (const ContactInterval& c : intervals) n += c.last - c.first + 1;
  return n;
}

Result<void> check_contact_options(const ContactOptions& options) {
  const auto bad = [](std::string_view field, double value, std::string_view range) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("contacts.{} must be a finite number {}, got {}", field, range, value));
  };
  if (!(options.height_cm >= 0.0) || !std::isfinite(options.height_cm)) {
    return bad("height_cm", options.height_cm, ">= 0 (centimetres)");
  }
  if (!(options.speed_cm_per_s >= 0.0) || !std::isfinite(options.speed_cm_per_s)) {
    return bad("speed_cm_per_s", options.speed_cm_per_s, ">= 0 (cm/s)");
  }
  if (!(options.skate_speed_cm_per_s > 0.0) || !std::isfinite(options.skate_speed_cm_per_s)) {
    return bad("skate_speed_cm_per_s", options.skate_speed_cm_per_s, "> 0 (cm/s)");
  }
  return {};
}

Result<std::vector<std::size_t>> find_foot_joints(const Skeleton& skeleton) {
  if (auto ok = check_skeleton(skeleton, "skeleton"); !ok) return std::unexpected(ok.error());
  if (skeleton.joints.empty()) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("no feet found: the skeleton has no joints ({})", looked_for()));
  }
  const detail::Layout layout = detail::layout_of(skeleton);
  const std::size_t joints = skeleton.joints.size();
  std::vector<bool> has_child(joints, false);
  std::vector<std::size_t> depth(joints, 0);
  for (std::size_t j = 0; j < joints; ++j) {
    const int p = skeleton.joints[j].parent;
    if (p >= 0) {
      has_child[static_cast<std::size_t>(p)] = true;
      depth[j] = depth[static_cast<std::size_t>(p)] + 1;
    }
  }
  std::vector<std::size_t> feet;
  for (std::size_t leg = 0; leg < layout.legs; ++leg) {
    std::vector<std::size_t> named;
    std::optional<std::size_t> deepest_leaf;
    for (std::size_t j = 0; j < joints; ++j) {
      if (layout.leg_of[j] != static_cast<int>(leg)) continue;
      if (names_foot(skeleton.joints[j].name)) named.push_back(j);
      if (!has_child[j] && (!deepest_leaf || depth[j] > depth[*deepest_leaf])) deepest_leaf = j;
    }
    if (named.empty() && deepest_leaf) {
      const int p = skeleton.joints[*deepest_leaf].parent;
      if (p >= 0 && layout.leg_of[static_cast<std::size_t>(p)] == static_cast<int>(leg)) {
        named.push_back(static_cast<std::size_t>(p));
      }
      named.push_back(*deepest_leaf);
    }
    feet.insert(feet.end(), named.begin(), named.end());
  }
  if (feet.empty()) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("no feet found: {} legs below the pelvis {} ({})", layout.legs,
                            skeleton.joints[layout.pelvis].name, looked_for()));
  }
  std::sort(feet.begin(), feet.end());
  return feet;
}

Result<Contacts> detect_contacts(const Motion& motion, double unit_cm, const ContactOptions& options) {
  return detail::detect_contacts_posed(motion, unit_cm, options, nullptr, nullptr);
}

Result<Contacts> detail::detect_contacts_posed(const Motion& motion, double unit_cm,
                                               const ContactOptions& options, const PosedView* posed,
                                               ChainPositions* keep, Workspace* workspace) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_contact_options(options); !ok) return std::unexpected(ok.error());
  if (!(unit_cm > 0.0) || !std::isfinite(unit_cm)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, fmt::format("unit_cm must be > 0, got {}", unit_cm));
  }
  if (auto ok = check_positive_frame_time(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (motion.frames < 2) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("contacts need at least 2 frames, got {}", motion.frames));
  }
  auto feet = find_foot_joints(motion.skeleton);
  if (!feet) return std::unexpected(feet.error());
  auto height = figure_height(motion);
  if (!height) return std::unexpected(height.error());
  Contacts out;
  out.joints = std::move(*feet);
  out.legs = detail::layout_of(motion.skeleton).legs;
  out.up_axis = height->up_axis;
  out.up_sign = height->up_sign;
  out.up_note = height->units > 0 ? height->note : fmt::format("+Y ({})", height->note);
  out.frames = motion.frames;
  out.options = options;
  out.unit_cm = unit_cm;
  out.any_contact.assign(motion.frames, false);

  ChainPositions own;
  if (posed == nullptr) {
    auto chains = ChainPositions::pose(motion, out.joints, workspace);
    if (!chains) return std::unexpected(chains.error());
    own = std::move(*chains);
  }
  const PosedView positions = posed != nullptr ? *posed : own.view();
  const std::size_t n = motion.frames;
  const double fps = 1.0 / motion.frame_time;
  const auto up_sign = out.up_sign;
  const int up_axis = out.up_axis;
  const double height_cm = options.height_cm;
  const double speed_cm_per_s = options.speed_cm_per_s;
  std::vector<double> up(n);  // the joint's height on each frame, cm
  std::vector<char> stands(n);
  for (std::size_t j : out.joints) {
    // The joint's points one stride apart; locals, so that the loops keep them in registers.
    const Vec3* track = positions.positions.data() + positions.slot_of(j);
    const std::size_t stride = positions.points;
    const auto at = [&](std::size_t f) -> const Vec3& { return track[f * stride]; };
    double floor = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < n; ++f) {
      up[f] = up_sign * axis_value(at(f), up_axis) * unit_cm;
      if (up[f] < floor) floor = up[f];  // std::min(floor, up[f]), in a register
    }
    out.floor_cm.push_back(floor);
    for (std::size_t f = 0; f < n; ++f) {
      // Central differences inside, one-sided at the ends.
      const std::size_t a = f == 0 ? 0 : f - 1;
      const std::size_t b = f + 1 == n ? f : f + 1;
      const double speed = distance(at(b), at(a)) * unit_cm * fps / static_cast<double>(b - a);
      stands[f] = static_cast<char>(up[f] - floor <= height_cm && speed <= speed_cm_per_s);
    }
    for (std::size_t f = 0; f < n;) {
      if (stands[f] == 0) {
        ++f;
        continue;
      }
      std::size_t last = f;
      while (last + 1 < n && stands[last + 1] != 0) ++last;
      out.intervals.push_back({j, f, last});
      for (std::size_t g = f; g <= last; ++g) out.any_contact[g] = true;
      f = last + 1;
    }
  }
  if (posed == nullptr && keep != nullptr) {
    *keep = std::move(own);
  } else {
    own.give_back_to(workspace);
  }
  return out;
}

Result<FootSlide> foot_slide(const Motion& source, const Motion& reconstructed, const Contacts& contacts) {
  return detail::foot_slide_posed(source, reconstructed, contacts, nullptr, nullptr);
}

Result<FootSlide> detail::foot_slide_posed(const Motion& source, const Motion& reconstructed,
                                           const Contacts& contacts, const PosedView* src_posed,
                                           const PosedView* rec_posed, Workspace* workspace) {
  if (auto ok = check_motion(source, "source"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_motion(reconstructed, "reconstructed"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_same_shape(source, "source", reconstructed, "reconstructed"); !ok)
    return std::unexpected(ok.error());
  if (contacts.frames != source.frames) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("the contacts were found on {} frames, the motions have {}", contacts.frames,
                            source.frames));
  }
  if (auto ok = check_positive_frame_time(source, "source"); !ok) return std::unexpected(ok.error());
  if (source.frames < 2 || contacts.floor_cm.size() != contacts.joints.size()) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("contacts: {} frames and {} floors for {} foot joints (detect_contacts gives at least 2 "
                    "frames and one floor per foot joint)",
                    source.frames, contacts.floor_cm.size(), contacts.joints.size()));
  }
  for (const ContactInterval& c : contacts.intervals) {
    if (std::find(contacts.joints.begin(), contacts.joints.end(), c.joint) == contacts.joints.end() ||
        c.first > c.last || c.last >= source.frames) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("contacts: interval of joint {} frames {}..{} lies outside the motion", c.joint,
                              c.first, c.last));
    }
  }
  for (std::size_t j : contacts.joints) {
    if (j >= source.skeleton.joints.size())
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("contacts: foot joint {} is not a joint of the {}-joint skeleton", j,
                              source.skeleton.joints.size()));
  }
  // The motions' own chains where they were not posed already.
  const auto posed = [&](const Motion& motion, const PosedView* given,
                         ChainPositions& own) -> Result<PosedView> {
    if (given != nullptr) return *given;
    auto chains = ChainPositions::pose(motion, contacts.joints, workspace);
    if (!chains) return std::unexpected(chains.error());
    own = std::move(*chains);
    return own.view();
  };
  ChainPositions src_own;
  ChainPositions rec_own;
  auto src = posed(source, src_posed, src_own);
  if (!src) return std::unexpected(src.error());
  auto rec = posed(reconstructed, rec_posed, rec_own);
  if (!rec) return std::unexpected(rec.error());
  const std::size_t n = source.frames;
  const double fps = 1.0 / source.frame_time;
  const double unit = contacts.unit_cm;
  const int up_axis = contacts.up_axis;
  FootSlide out;
  out.contact_frames = contacts.contact_frames();
  double src_sum = 0.0;
  double rec_sum = 0.0;
  for (const ContactInterval& c : contacts.intervals) {
    for (std::size_t f = c.first; f <= c.last; ++f) {
      const std::size_t a = f + 1 == n ? f - 1 : f;  // forward differences, backward on the last frame
      src_sum += horizontal_distance(src->at(a + 1, c.joint), src->at(a, c.joint), up_axis);
      rec_sum += horizontal_distance(rec->at(a + 1, c.joint), rec->at(a, c.joint), up_axis);
      // The contact promise's own measure (contact_promise.h), so the report and the budgets agree.
      const Vec3& s = src->at(f, c.joint);
      const Vec3& r = rec->at(f, c.joint);
      const std::size_t zero = 0;
      out.max_contact_error_cm = std::max(
          out.max_contact_error_cm,
          detail::contact_frame_error_cm(std::span<const std::size_t>(&zero, 1), std::span<const Vec3>(&s, 1),
                                         std::span<const Vec3>(&r, 1), unit));
    }
  }
  if (out.contact_frames > 0) {
    const double scale = unit * fps / static_cast<double>(out.contact_frames);
    out.source_cm_per_s = src_sum * scale;
    out.reconstruction_cm_per_s = rec_sum * scale;
  }
  // The foot skating ratio: steps on which some low foot moves fast.
  const auto skating_ratio = [&](const detail::PosedView& pos) {
    std::size_t skating = 0;
    for (std::size_t f = 0; f + 1 < n; ++f) {
      for (std::size_t i = 0; i < contacts.joints.size(); ++i) {
        const std::size_t j = contacts.joints[i];
        const double floor = contacts.floor_cm[i];
        const Vec3& p = pos.at(f, j);
        const Vec3& q = pos.at(f + 1, j);
        const double hp = contacts.up_sign * axis_value(p, up_axis) * unit - floor;
        const double hq = contacts.up_sign * axis_value(q, up_axis) * unit - floor;
        const double speed = horizontal_distance(q, p, up_axis) * unit * fps;
        if (hp <= contacts.options.height_cm && hq <= contacts.options.height_cm &&
            speed > contacts.options.skate_speed_cm_per_s) {
          ++skating;
          break;
        }
      }
    }
    return static_cast<double>(skating) / static_cast<double>(n - 1);
  };
  out.source_skating_ratio = skating_ratio(*src);
  out.reconstruction_skating_ratio = skating_ratio(*rec);
  src_own.give_back_to(workspace);
  rec_own.give_back_to(workspace);
  return out;
}

}  // namespace keypose
