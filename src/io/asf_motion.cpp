// ASF/AMC -> Motion. The Acclaim definition of a pose (CMU's ASF/AMC documentation, and the
// amc2bvh converter that produced the cgspeed BVH files) is, per bone b with parent p:
//   L_b = C_b * M_b * C_b^-1     C_b from the bone's `axis`, M_b from its dof values of the frame
//   W_b = W_p * L_b              world rotation (W of the root: C_r * M_r * C_r^-1)
//   end_b = end_p + W_b * (length_b * direction_b)     (end of the root: its translation)
// A BVH joint per bone placed at the bone's start (the parent's end) with
//   OFFSET = length_p * direction_p,  local rotation = L_b
// gives exactly these positions under world = parent_world * T(offset) * R (kinematics.h), so the
// Motion stores L_b as Z-Y-X Euler angles (R = Rz * Ry * Rx, the cgspeed channel order).
//
// The 3x3 rotation maths is written out here (it is small) so that reading files does not
// depend on the kinematics stage.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "keypose/asf_amc.h"

namespace keypose {

namespace {

using M3 = std::array<std::array<double, 3>, 3>;

constexpr double kDeg = std::numbers::pi / 180.0;

M3 identity() { return M3{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}; }

M3 mul(const M3& a, const M3& b) {
  M3 r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k)
        s += a[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] *
             b[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)];
      r[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = s;
    }
  }
  return r;
}

M3 transposed(const M3& a) {
  M3 r{};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) r[i][j] = a[j][i];
  }
  return r;
}

// Right-handed rotation of deg degrees about axis 0 (x), 1 (y) or 2 (z).
M3 axis_rot(int axis, double deg) {
  const double c = std::cos(deg * kDeg);
  const double s = std::sin(deg * kDeg);
  switch (axis) {
    case 0: return M3{{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    case 1: return M3{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    default: return M3{{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
  }
}

// Rotations about fixed axes, the first listed applied first: R = R_n * ... * R_1.
M3 compose(const int* axes, const double* deg, std::size_t n) {
  M3 r = identity();
  for (std::size_t i = 0; i < n; ++i) r = mul(axis_rot(axes[i], deg[i]), r);
  return r;
}

// Z-Y-X Euler angles (degrees) of R = Rz(z) * Ry(y) * Rx(x): returns {z, y, x}, y in [-90, 90].
std::array<double, 3> euler_zyx(const M3& r) {
  const double cy = std::hypot(r[0][0], r[1][0]);
  const double y = std::atan2(-r[2][0], cy);
  double z = 0;
  double x = 0;
  if (cy > 1e-12) {
    z = std::atan2(r[1][0], r[0][0]);
    x = std::atan2(r[2][1], r[2][2]);
  } else {
    // Gimbal lock: only z - x (or z + x) is defined; put it all in z.
    z = std::atan2(-r[0][1], r[1][1]);
  }
  return {z / kDeg, y / kDeg, x / kDeg};
}

double nearest_turn(double a, double reference) { return a + 360.0 * std::round((reference - a) / 360.0); }

// Of the two Z-Y-X solutions of one rotation, (z, y, x) and (z + 180, 180 - y, x + 180), each
// moved by whole turns, the one nearest to the previous frame's angles, so that channel curves
// do not jump by 360 degrees (or flip) where a joint turns through +-180.
std::array<double, 3> continuous(const std::array<double, 3>& a, const std::array<double, 3>& prev) {
  std::array<double, 3> best{};
  double best_d = 0;
  for (int k = 0; k < 2; ++k) {
    std::array<double, 3> c = k == 0 ? a : std::array<double, 3>{a[0] + 180.0, 180.0 - a[1], a[2] + 180.0};
    double d = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      c[i] = nearest_turn(c[i], prev[i]);
      d += (c[i] - prev[i]) * (c[i] - prev[i]);
    }
    if (k == 0 || d < best_d) {
      best = c;
      best_d = d;
    }
  }
  return best;
}

// How one joint's rotation channels are made from its AMC values.
struct RotationPlan {
  std::vector<int> axes;         // axis of each rotation value, in AMC order
  std::vector<std::size_t> src;  // column of each value in the AMC row
  M3 c = identity();             // the `axis` (or root orientation) rotation
  bool direct = false;           // C = I and axes ascending: channels are the values themselves
};

bool ascending(const std::vector<int>& axes) {
  for (std::size_t i = 1; i < axes.size(); ++i) {
    if (axes[i] <= axes[i - 1]) return false;
  }
  return true;
}

RotationPlan make_plan(std::vector<int> axes, std::vector<std::size_t> src,
                       const std::array<double, 3>& axis_deg, const AxisOrder& order) {
  RotationPlan p;
  p.axes = std::move(axes);
  p.src = std::move(src);
  p.c = compose(order.data(), axis_deg.data(), 3);
  p.direct = axis_deg[0] == 0.0 && axis_deg[1] == 0.0 && axis_deg[2] == 0.0 && ascending(p.axes);
  return p;
}

std::vector<ChannelType> zyx_rotation() {
  return {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
}

}  // namespace

Result<Motion> amc_to_motion(const AsfSkeleton& skel, const AmcMotion& amc, double fps) {
  if (auto ok = check_frame_rate(fps, "the frame rate"); !ok) return std::unexpected(ok.error());
  if (amc.width != skel.amc_width() || amc.values.size() != amc.frames * amc.width) {
    return fail(ErrorCode::kMismatch, "", 0, 0, "AMC motion was not read against this skeleton");
  }
  Motion m;
  m.format = SourceFormat::kAsfAmc;
  // Clamped: 1 / fps of a rate at the end of the range may round just outside it.
  m.frame_time = std::clamp(1.0 / fps, kMinFrameTime, kMaxFrameTime);
  m.frames = amc.frames;

  // Skeleton: "root" then one joint per bone, in the (parent-before-child) bone order.
  Joint root;
  root.name = "root";
  root.offset = skel.root_position;
  root.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
  for (ChannelType c : zyx_rotation()) root.channels.push_back(c);
  m.skeleton.joints.push_back(std::move(root));
  std::vector<bool> has_child(skel.bones.size(), false);
  for (const AsfBone& b : skel.bones) {
    if (b.parent >= 0) has_child[static_cast<std::size_t>(b.parent)] = true;
  }
  for (std::size_t i = 0; i < skel.bones.size(); ++i) {
    const AsfBone& b = skel.bones[i];
    Joint j;
    j.name = b.name;
    j.parent = b.parent + 1;  // bone k is joint k + 1; -1 (the root) becomes joint 0
    if (b.parent >= 0) {
      const AsfBone& p = skel.bones[static_cast<std::size_t>(b.parent)];
      j.offset = Vec3{p.direction.x * p.length, p.direction.y * p.length, p.direction.z * p.length};
    }
    j.channels = zyx_rotation();
    if (!has_child[i]) {
      j.end_sites.push_back(
          Vec3{b.direction.x * b.length, b.direction.y * b.length, b.direction.z * b.length});
    }
    m.skeleton.joints.push_back(std::move(j));
  }
  std::size_t col = 0;
  for (Joint& j : m.skeleton.joints) {
    j.first_channel = col;
    col += j.channels.size();
  }
  const std::size_t width = col;

  // Where each joint's values are in an AMC row.
  std::vector<RotationPlan> plans;
  std::array<std::size_t, 3> root_translation_src{};
  std::array<bool, 3> root_has_translation{};
  {
    std::vector<int> axes;
    std::vector<std::size_t> src;
    for (std::size_t k = 0; k < skel.root_order.size(); ++k) {
      const int d = skel.root_order[k];
      if (d < 3) {
        root_translation_src[static_cast<std::size_t>(d)] = k;
        root_has_translation[static_cast<std::size_t>(d)] = true;
      } else {
        axes.push_back(d - 3);
        src.push_back(k);
      }
    }
    plans.push_back(
        make_plan(std::move(axes), std::move(src), skel.root_orientation_deg, skel.root_axis_order));
  }
  std::size_t amc_col = skel.root_order.size();
  for (const AsfBone& b : skel.bones) {
    std::vector<std::size_t> src;
    for (std::size_t k = 0; k < b.dofs.size(); ++k) src.push_back(amc_col + k);
    amc_col += b.dofs.size();
    plans.push_back(make_plan(b.dofs, std::move(src), b.axis_deg, b.axis_order));
  }

  const double to_deg = amc.angles_in_degrees ? 1.0 : 180.0 / std::numbers::pi;
  const std::array<double, 3> root_rest = {skel.root_position.x, skel.root_position.y, skel.root_position.z};
  m.values.assign(m.frames * width, 0.0);
  for (std::size_t f = 0; f < m.frames; ++f) {
    const double* in = amc.values.data() + f * amc.width;
    double* out = m.values.data() + f * width;
    for (std::size_t a = 0; a < 3; ++a)
      out[a] = root_has_translation[a] ? in[root_translation_src[a]] : root_rest[a];
    for (std::size_t j = 0; j < plans.size(); ++j) {
      const RotationPlan& p = plans[j];
      double* rot = out + m.skeleton.joints[j].first_channel + (j == 0 ? 3 : 0);  // Z, Y, X
      std::array<double, 3> deg{};
      for (std::size_t k = 0; k < p.axes.size(); ++k) deg[k] = in[p.src[k]] * to_deg;
      if (p.direct) {
        for (std::size_t k = 0; k < p.axes.size(); ++k) rot[2 - p.axes[k]] = deg[k];
        continue;
      }
      const M3 local = mul(mul(p.c, compose(p.axes.data(), deg.data(), p.axes.size())), transposed(p.c));
      std::array<double, 3> zyx = euler_zyx(local);
      if (f > 0) {
        const double* before = rot - width;
        zyx = continuous(zyx, {before[0], before[1], before[2]});
      }
      for (std::size_t k = 0; k < 3; ++k) rot[k] = zyx[k];
    }
  }
  for (const Error& w : skel.warnings) m.warnings.push_back(w);
  for (const Error& w : amc.warnings) m.warnings.push_back(w);
  return m;
}

Result<Motion> read_asf_amc(const std::filesystem::path& asf_path, const std::filesystem::path& amc_path,
                            double fps) {
  auto skel = read_asf(asf_path);
  if (!skel) return std::unexpected(skel.error());
  auto amc = read_amc(amc_path, *skel);
  if (!amc) return std::unexpected(amc.error());
  auto m = amc_to_motion(*skel, *amc, fps);
  if (!m) {
    Error e = m.error();
    e.file = amc_path.string();
    return std::unexpected(std::move(e));
  }
  return m;
}

std::vector<std::filesystem::path> asf_candidates_for(const std::filesystem::path& amc_path) {
  std::vector<std::filesystem::path> out;
  const std::string stem = amc_path.stem().string();
  const std::filesystem::path dir = amc_path.parent_path();
  const auto underscore = stem.find('_');
  if (underscore != std::string::npos && underscore > 0)
    out.push_back(dir / (stem.substr(0, underscore) + ".asf"));
  out.push_back(dir / (stem + ".asf"));
  return out;
}

}  // namespace keypose
