// glTF 2.0 writer (https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html): nodes for the
// joints, one skinned mesh (a box per bone, each rigidly bound to one joint), and the keys as an
// animation that plays what reconstruct() rebuilds. Layout and conventions: docs/formats.md.

#include "keypose/gltf.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/io.h"
#include "keypose/kinematics.h"
#include "keypose/name_text.h"
#include "reconstruct/segment_interpolator.h"

namespace keypose {

namespace {

using Json = nlohmann::ordered_json;

// glTF enumerations.
constexpr int kFloat = 5126;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

// The binary buffer and the bufferViews / accessors that describe it, one view per accessor (no
// interleaving, so no byteStride), every view 4-byte aligned as accessors of floats need.
class Buffer {
 public:
  // Appends a view of `bytes` and an accessor over it; returns the accessor's index.
  int add(const void* data, std::size_t bytes, int component_type, std::size_t count, const char* type,
          int target, Json min = nullptr, Json max = nullptr) {
    while (bin_.size() % 4 != 0) bin_.push_back('\0');
    Json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
    if (target != 0) view["target"] = target;
    bin_.append(static_cast<const char*>(data), bytes);
    views_.push_back(std::move(view));
    Json acc = {{"bufferView", views_.size() - 1},
                {"componentType", component_type},
                {"count", count},
                {"type", type}};
    if (!min.is_null()) acc["min"] = std::move(min);
    if (!max.is_null()) acc["max"] = std::move(max);
    accessors_.push_back(std::move(acc));
    return static_cast<int>(accessors_.size() - 1);
  }

  // Floats, `width` per element; with bounds the accessor states their exact per-component min
  // and max (the validator and POSITION / animation inputs require them).
  int add_floats(const std::vector<float>& v, std::size_t width, const char* type, int target, bool bounds) {
    Json min = nullptr;
    Json max = nullptr;
    if (bounds) {
      min = Json::array();
      max = Json::array();
      for (std::size_t c = 0; c < width; ++c) {
        float lo = std::numeric_limits<float>::infinity();
        float hi = -lo;
        for (std::size_t i = c; i < v.size(); i += width) {
          lo = std::min(lo, v[i]);
          hi = std::max(hi, v[i]);
        }
        min.push_back(static_cast<double>(lo));
        max.push_back(static_cast<double>(hi));
      }
    }
    return add(v.data(), v.size() * sizeof(float), kFloat, v.size() / width, type, target, std::move(min),
               std::move(max));
  }

  std::string& bin() { return bin_; }
  Json& views() { return views_; }
  Json& accessors() { return accessors_; }

 private:
  std::string bin_;
  Json views_ = Json::array();
  Json accessors_ = Json::array();
};

// Translation of a joint from its parent in a frame: the OFFSET with each position channel
// replacing its component (forward_kinematics' rule, docs/conventions.md).
Vec3 joint_translation(const Joint& joint, std::span<const double> frame) {
  Vec3 t = joint.offset;
  for (std::size_t k = 0; k < joint.channels.size(); ++k) {
    const ChannelType type = joint.channels[k];
    if (is_rotation(type)) continue;
    const double v = frame[joint.first_channel + k];
    (channel_axis(type) == 0 ? t.x : channel_axis(type) == 1 ? t.y : t.z) = v;
  }
  return t;
}

bool has_rotation(const Joint& j) { return std::any_of(j.channels.begin(), j.channels.end(), is_rotation); }
bool has_position(const Joint& j) {
  return std::any_of(j.channels.begin(), j.channels.end(), [](ChannelType t) { return !is_rotation(t); });
}

Vec3 sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 scale(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double length(const Vec3& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

// The visible figure: a box around every bone, in the rest pose (metres), each vertex bound to one
// joint with weight 1.
struct Figure {
  std::vector<float> positions;
  std::vector<float> normals;
  std::vector<std::uint16_t> joints;  // 4 per vertex, index into skin.joints
  std::vector<float> weights;         // 4 per vertex
  std::vector<std::uint32_t> indices;

  // A box from a to b, of half-width w, bound to joint.
  void add_box(const Vec3& a, const Vec3& b, double w, std::size_t joint) {
    const Vec3 d = sub(b, a);
    const double len = length(d);
    const Vec3 dir = scale(d, 1.0 / len);
    // The world axis least aligned with the bone gives a side that is never parallel to it.
    const Vec3 pick = std::abs(dir.x) <= std::abs(dir.y) && std::abs(dir.x) <= std::abs(dir.z) ? Vec3{1, 0, 0}
                      : std::abs(dir.y) <= std::abs(dir.z)                                     ? Vec3{0, 1, 0}
                                                           : Vec3{0, 0, 1};
    const Vec3 c0 = cross(dir, pick);
    const Vec3 u = scale(c0, 1.0 / length(c0));
    const Vec3 v = cross(dir, u);  // (u, v, dir) right-handed, so the unit cube's winding is kept
    const std::array<Vec3, 3> axes = {u, v, dir};
    // Unit box [-1, 1] x [-1, 1] x [0, 1] in (u, v, dir); face i, sign s has normal s e_i and its
    // corners in counter-clockwise order seen from outside.
    for (int i = 0; i < 3; ++i) {
      for (const int s : {1, -1}) {
        const auto base = static_cast<std::uint32_t>(positions.size() / 3);
        const int j = (i + 1) % 3;
        const int k = (i + 2) % 3;
        const std::array<std::array<int, 2>, 4> corners = {{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
        for (const auto& c : corners) {
          std::array<double, 3> local{};
          local[static_cast<std::size_t>(i)] = s;
          local[static_cast<std::size_t>(j)] = c[0];
          local[static_cast<std::size_t>(k)] = c[1];
          const double lu = local[0] * w;
          const double lv = local[1] * w;
          const double ld = (local[2] + 1.0) * 0.5 * len;
          positions.push_back(static_cast<float>(a.x + lu * u.x + lv * v.x + ld * dir.x));
          positions.push_back(static_cast<float>(a.y + lu * u.y + lv * v.y + ld * dir.y));
          positions.push_back(static_cast<float>(a.z + lu * u.z + lv * v.z + ld * dir.z));
          const Vec3 n = scale(axes[static_cast<std::size_t>(i)], s);
          normals.insert(normals.end(),
                         {static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)});
          joints.insert(joints.end(), {static_cast<std::uint16_t>(joint), 0, 0, 0});
          weights.insert(weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
        }
        const std::array<std::uint32_t, 6> quad = s > 0 ? std::array<std::uint32_t, 6>{0, 1, 2, 0, 2, 3}
                                                        : std::array<std::uint32_t, 6>{0, 2, 1, 0, 3, 2};
        for (std::uint32_t q : quad) indices.push_back(base + q);
      }
    }
  }
};

// Bones shorter than this (metres) get no box: a zero-length bone (CMU's hip joints) has no
// direction, and its degenerate triangles would be flagged by the validator.
constexpr double kMinBoneM = 1e-4;

double box_half_width(double len) { return std::clamp(0.1 * len, 0.004, 0.025); }

Figure build_figure(const Skeleton& sk, double metres_per_unit) {
  std::vector<Vec3> rest(sk.joints.size());
  for (std::size_t j = 0; j < sk.joints.size(); ++j) {
    const Joint& joint = sk.joints[j];
    const Vec3 o = scale(joint.offset, metres_per_unit);
    rest[j] = joint.parent < 0 ? o
                               : Vec3{rest[static_cast<std::size_t>(joint.parent)].x + o.x,
                                      rest[static_cast<std::size_t>(joint.parent)].y + o.y,
                                      rest[static_cast<std::size_t>(joint.parent)].z + o.z};
  }
  Figure fig;
  auto bone = [&](const Vec3& a, const Vec3& b, std::size_t joint) {
    const double len = length(sub(b, a));
    if (len >= kMinBoneM) fig.add_box(a, b, box_half_width(len), joint);
  };
  for (std::size_t j = 0; j < sk.joints.size(); ++j) {
    const Joint& joint = sk.joints[j];
    // The bone from the parent to this joint moves with the parent (its rotation turns it).
    if (joint.parent >= 0)
      bone(rest[static_cast<std::size_t>(joint.parent)], rest[j], static_cast<std::size_t>(joint.parent));
    for (const Vec3& e : joint.end_sites) {
      const Vec3 es = scale(e, metres_per_unit);
      bone(rest[j], {rest[j].x + es.x, rest[j].y + es.y, rest[j].z + es.z}, j);
    }
  }
  if (fig.positions.empty()) {  // no bone long enough: a small cube on the first joint
    fig.add_box({rest[0].x, rest[0].y - 0.02, rest[0].z}, {rest[0].x, rest[0].y + 0.02, rest[0].z}, 0.02, 0);
  }
  return fig;
}

// One animation over `frames` (rows of motion) as samplers and channels appended to `animation`.
// cubic: CUBICSPLINE with the tangents of reconstruct's cubic (per frame there, per second here);
// otherwise LINEAR.
Json build_animation(const Motion& motion, std::span<const std::size_t> rows, std::size_t first_frame,
                     double metres_per_unit, bool cubic, const std::string& name, Buffer& buf) {
  const Skeleton& sk = motion.skeleton;
  const std::size_t n = rows.size();
  const double per_second = 1.0 / motion.frame_time;
  std::vector<float> times(n);
  for (std::size_t k = 0; k < n; ++k) {
    times[k] = static_cast<float>(static_cast<double>(rows[k] + first_frame) * motion.frame_time);
  }
  const int input = buf.add_floats(times, 1, "SCALAR", 0, true);
  const char* mode = cubic ? "CUBICSPLINE" : "LINEAR";
  Json samplers = Json::array();
  Json channels = Json::array();
  auto add_channel = [&](const std::vector<float>& out, std::size_t width, const char* type, std::size_t node,
                         const char* path) {
    const int output = buf.add_floats(out, width, type, 0, false);
    samplers.push_back({{"input", input}, {"interpolation", mode}, {"output", output}});
    channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", path}}}});
  };
  for (std::size_t j = 0; j < sk.joints.size(); ++j) {
    const Joint& joint = sk.joints[j];
    if (has_rotation(joint)) {
      std::vector<float> out;
      out.reserve(n * (cubic ? 12 : 4));
      Quat previous{1, 0, 0, 0};
      for (std::size_t k = 0; k < n; ++k) {
        Quat q = joint_rotation(joint, motion.frame(rows[k]));
        // Consecutive keys in one hemisphere: LINEAR then slerps the short way in every player,
        // and CUBICSPLINE blends the components hermite_rotation blends.
        const double sign = k > 0 && dot(q, previous) < 0.0 ? -1.0 : 1.0;
        q = {sign * q.w, sign * q.x, sign * q.y, sign * q.z};
        previous = q;
        auto push = [&out](const Quat& v, double s) {
          out.insert(out.end(), {static_cast<float>(v.x * s), static_cast<float>(v.y * s),
                                 static_cast<float>(v.z * s), static_cast<float>(v.w * s)});
        };
        if (cubic) {
          const Quat m = detail::rotation_tangent(motion, joint, rows[k]);
          push(m, sign * per_second);  // in-tangent
          push(q, 1.0);
          push(m, sign * per_second);  // out-tangent: the same (the curve is C1 at the key)
        } else {
          push(q, 1.0);
        }
      }
      add_channel(out, 4, "VEC4", j, "rotation");
    }
    if (has_position(joint)) {
      std::vector<float> out;
      out.reserve(n * (cubic ? 9 : 3));
      for (std::size_t k = 0; k < n; ++k) {
        const Vec3 t = scale(joint_translation(joint, motion.frame(rows[k])), metres_per_unit);
        Vec3 m{};
        if (cubic) {
          for (std::size_t c = 0; c < joint.channels.size(); ++c) {
            if (is_rotation(joint.channels[c])) continue;
            const double d = detail::channel_tangent(motion, joint.first_channel + c, rows[k]) *
                             metres_per_unit * per_second;
            (channel_axis(joint.channels[c]) == 0   ? m.x
             : channel_axis(joint.channels[c]) == 1 ? m.y
                                                    : m.z) = d;
          }
          out.insert(out.end(), {static_cast<float>(m.x), static_cast<float>(m.y), static_cast<float>(m.z)});
        }
        out.insert(out.end(), {static_cast<float>(t.x), static_cast<float>(t.y), static_cast<float>(t.z)});
        if (cubic)
          out.insert(out.end(), {static_cast<float>(m.x), static_cast<float>(m.y), static_cast<float>(m.z)});
      }
      add_channel(out, 3, "VEC3", j, "translation");
    }
  }
  return {{"name", name}, {"channels", std::move(channels)}, {"samplers", std::move(samplers)}};
}

void append_u32(std::string& s, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) s.push_back(static_cast<char>((v >> (8 * b)) & 0xFF));
}

// GLB: 12-byte header, a JSON chunk padded with spaces and a BIN chunk padded with zeros, each
// to 4 bytes (glTF 2.0, section 4.4).
std::string glb(std::string json, std::string bin) {
  while (json.size() % 4 != 0) json.push_back(' ');
  while (bin.size() % 4 != 0) bin.push_back('\0');
  std::string out;
  const std::size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size());
  out.reserve(total);
  append_u32(out, 0x46546C67);  // "glTF"
  append_u32(out, 2);
  append_u32(out, static_cast<std::uint32_t>(total));
  append_u32(out, static_cast<std::uint32_t>(json.size()));
  append_u32(out, 0x4E4F534A);  // "JSON"
  out += json;
  if (!bin.empty()) {
    append_u32(out, static_cast<std::uint32_t>(bin.size()));
    append_u32(out, 0x004E4942);  // "BIN\0"
    out += bin;
  }
  return out;
}

Result<void> check_inputs(const Motion& motion, std::span<const std::size_t> keys,
                          const ReconstructOptions& reconstruct, const GltfOptions& options) {
  auto invalid = [](std::string message) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, std::move(message));
  };
  if (auto refusal = gltf_form_refusal(reconstruct.interpolation)) return invalid(std::move(*refusal));
  if (!(options.unit_cm > 0.0) || !std::isfinite(options.unit_cm)) {
    return invalid(fmt::format("the unit must be a positive number of centimetres, got {}", options.unit_cm));
  }
  if (auto ok = check_motion(motion, "motion"); !ok) return ok;
  if (motion.frames == 0) return invalid("the motion has no frames");
  if (auto ok = check_frame_time(motion.frame_time, "motion.frame_time"); !ok) return ok;
  if (motion.skeleton.joints.empty()) return invalid("the skeleton has no joints");
  if (motion.skeleton.joints.size() > std::numeric_limits<std::uint16_t>::max()) {
    return invalid(
        fmt::format("the skeleton has {} joints, more than the {} a glTF skin of 16-bit joint "
                    "indices holds",
                    motion.skeleton.joints.size(), std::numeric_limits<std::uint16_t>::max()));
  }
  const std::size_t last = options.first_frame + motion.frames - 1;
  if (keys.empty() || keys.front() != options.first_frame || keys.back() != last) {
    return invalid(fmt::format("the keys must begin at file frame {} and end at {} (the analysed frames)",
                               options.first_frame, last));
  }
  for (std::size_t i = 1; i < keys.size(); ++i) {
    if (keys[i] <= keys[i - 1])
      return invalid(fmt::format("the keys must increase: {} after {}", keys[i], keys[i - 1]));
  }
  // The last guard before bytes are written: a sampler's times (float32 seconds) must be finite
  // and strictly increasing, or the validator refuses the file. Within the frame time range a
  // long take at a high rate can still round two neighbouring frames to one float.
  auto time_of = [&](std::size_t frame) {
    return static_cast<float>(static_cast<double>(frame) * motion.frame_time);
  };
  auto check_times = [&](std::size_t a, std::size_t b) -> Result<void> {
    if (std::isfinite(time_of(b)) && time_of(b) > time_of(a)) return {};
    return fail(ErrorCode::kLimit, "", 0, 0,
                fmt::format("frames {} and {} at {} s per frame have the same time in glTF's 32-bit floats "
                            "({} s): the take is too long for its frame rate in a glTF",
                            a, b, motion.frame_time, time_of(b)));
  };
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (auto ok = check_times(keys[i - 1], keys[i]); !ok) return ok;
  if (options.include_original) {
    for (std::size_t f = keys.front() + 1; f <= keys.back(); ++f)
      if (auto ok = check_times(f - 1, f); !ok) return ok;
  }
  return {};
}

}  // namespace

Result<std::string> gltf_bytes(const Motion& motion, std::span<const std::size_t> file_keys,
                               const ReconstructOptions& reconstruct, const GltfOptions& options,
                               GltfContainer container) {
  if (auto ok = check_inputs(motion, file_keys, reconstruct, options); !ok)
    return std::unexpected(ok.error());
  const Skeleton& sk = motion.skeleton;
  const double metres_per_unit = options.unit_cm / 100.0;
  const std::size_t nj = sk.joints.size();
  Buffer buf;

  // Nodes 0 .. nj-1 are the joints, in skeleton order; node nj carries the skinned mesh (at the
  // scene root: a skinned mesh ignores its own node's transform).
  Json nodes = Json::array();
  std::vector<std::vector<std::size_t>> children(nj);
  for (std::size_t j = 0; j < nj; ++j) {
    if (sk.joints[j].parent >= 0) children[static_cast<std::size_t>(sk.joints[j].parent)].push_back(j);
  }
  std::vector<Vec3> rest(nj);
  Json scene_nodes = Json::array();
  for (std::size_t j = 0; j < nj; ++j) {
    const Joint& joint = sk.joints[j];
    const Vec3 t = scale(joint.offset, metres_per_unit);
    // glTF is UTF-8 JSON; joint names are bytes (name_text, the one rule).
    Json node = {{"name", name_text(joint.name)}};
    if (t.x != 0.0 || t.y != 0.0 || t.z != 0.0) node["translation"] = {t.x, t.y, t.z};
    if (!children[j].empty()) node["children"] = children[j];
    nodes.push_back(std::move(node));
    if (joint.parent < 0) {
      rest[j] = t;
      scene_nodes.push_back(j);
    } else {
      const Vec3& p = rest[static_cast<std::size_t>(joint.parent)];
      rest[j] = {p.x + t.x, p.y + t.y, p.z + t.z};
    }
  }
  nodes.push_back({{"name", "figure"}, {"mesh", 0}, {"skin", 0}});
  const Quat& up = options.up_rotation;
  if (up.w != 1.0 || up.x != 0.0 || up.y != 0.0 || up.z != 0.0) {
    // The root joints under one node that turns the skeleton's up axis to +Y. The skin's bind
    // pose stays the file's: a rest vertex v plays at up x v, turned with its joints.
    nodes.push_back(
        {{"name", "keypose_up"}, {"rotation", {up.x, up.y, up.z, up.w}}, {"children", scene_nodes}});
    scene_nodes = Json::array({nj + 1});
  }
  scene_nodes.push_back(nj);

  // Inverse bind matrices: the rest pose has no rotations, so each is a translation by minus the
  // joint's rest position (column-major 4x4).
  std::vector<float> ibm;
  ibm.reserve(nj * 16);
  for (std::size_t j = 0; j < nj; ++j) {
    const std::array<double, 16> m = {1, 0, 0, 0, 0,          1,          0,          0,
                                      0, 0, 1, 0, -rest[j].x, -rest[j].y, -rest[j].z, 1};
    for (double v : m) ibm.push_back(static_cast<float>(v));
  }
  const int ibm_accessor = buf.add_floats(ibm, 16, "MAT4", 0, false);
  Json joint_list = Json::array();
  for (std::size_t j = 0; j < nj; ++j) joint_list.push_back(j);
  Json skin = {
      {"name", "skeleton"}, {"inverseBindMatrices", ibm_accessor}, {"joints", std::move(joint_list)}};
  const auto roots =
      std::count_if(sk.joints.begin(), sk.joints.end(), [](const Joint& j) { return j.parent < 0; });
  if (roots == 1) skin["skeleton"] = 0;  // joint 0 is the root (check_skeleton: parents come first)

  const Figure fig = build_figure(sk, metres_per_unit);
  const std::size_t vertices = fig.positions.size() / 3;
  Json attributes;
  attributes["POSITION"] = buf.add_floats(fig.positions, 3, "VEC3", kArrayBuffer, true);
  attributes["NORMAL"] = buf.add_floats(fig.normals, 3, "VEC3", kArrayBuffer, false);
  attributes["JOINTS_0"] = buf.add(fig.joints.data(), fig.joints.size() * sizeof(std::uint16_t),
                                   kUnsignedShort, vertices, "VEC4", kArrayBuffer);
  attributes["WEIGHTS_0"] = buf.add_floats(fig.weights, 4, "VEC4", kArrayBuffer, false);
  int indices = 0;
  if (vertices <= std::numeric_limits<std::uint16_t>::max()) {
    std::vector<std::uint16_t> small(fig.indices.begin(), fig.indices.end());
    indices = buf.add(small.data(), small.size() * sizeof(std::uint16_t), kUnsignedShort, small.size(),
                      "SCALAR", kElementArrayBuffer);
  } else {
    indices = buf.add(fig.indices.data(), fig.indices.size() * sizeof(std::uint32_t), kUnsignedInt,
                      fig.indices.size(), "SCALAR", kElementArrayBuffer);
  }
  Json mesh = {{"name", "bones"},
               {"primitives", Json::array({{{"attributes", attributes}, {"indices", indices}}})}};

  std::vector<std::size_t> rows(file_keys.size());
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = file_keys[k] - options.first_frame;
  Json animations = Json::array();
  animations.push_back(build_animation(motion, rows, options.first_frame, metres_per_unit,
                                       reconstruct.interpolation == Interpolation::kCubic,
                                       name_text(options.animation_name), buf));
  if (options.include_original) {
    std::vector<std::size_t> all(motion.frames);
    for (std::size_t f = 0; f < all.size(); ++f) all[f] = f;
    animations.push_back(
        build_animation(motion, all, options.first_frame, metres_per_unit, false, "original", buf));
  }

  Json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", "keypose"}};
  doc["scene"] = 0;
  doc["scenes"] = Json::array({{{"nodes", std::move(scene_nodes)}}});
  doc["nodes"] = std::move(nodes);
  doc["meshes"] = Json::array({std::move(mesh)});
  doc["skins"] = Json::array({std::move(skin)});
  doc["animations"] = std::move(animations);
  doc["accessors"] = std::move(buf.accessors());
  doc["bufferViews"] = std::move(buf.views());
  Json buffer = {{"byteLength", buf.bin().size()}};
  if (container == GltfContainer::kGltf)
    buffer["uri"] = "data:application/octet-stream;base64," + base64_encode(buf.bin());
  doc["buffers"] = Json::array({std::move(buffer)});
  if (container == GltfContainer::kGltf) return doc.dump() + "\n";
  return glb(doc.dump(), std::move(buf.bin()));
}

Result<GltfContainer> gltf_container_for(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".glb") return GltfContainer::kGlb;
  if (ext == ".gltf") return GltfContainer::kGltf;
  return fail(ErrorCode::kInvalidArgument, path.string(), 0, 0,
              "a glTF output must end in .glb (binary) or .gltf (JSON)");
}

Result<void> write_gltf(const Motion& motion, std::span<const std::size_t> file_keys,
                        const ReconstructOptions& reconstruct, const GltfOptions& options,
                        const std::filesystem::path& path) {
  auto container = gltf_container_for(path);
  if (!container) return std::unexpected(container.error());
  auto bytes = gltf_bytes(motion, file_keys, reconstruct, options, *container);
  if (!bytes) {
    Error e = bytes.error();
    if (e.file.empty()) e.file = path.string();
    return std::unexpected(std::move(e));
  }
  return write_file_atomic(path, *bytes);
}

GltfForm gltf_form(Interpolation interpolation) noexcept {
  switch (interpolation) {
    case Interpolation::kSlerp: return {.sampler = "LINEAR", .why_none = ""};
    case Interpolation::kCubic: return {.sampler = "CUBICSPLINE", .why_none = ""};
    case Interpolation::kLinear:
      return {.sampler = "", .why_none = "Euler angles lerped per channel: no glTF sampler plays that"};
    case Interpolation::kNlerp:
      return {.sampler = "",
              .why_none =
                  "quaternion components blended and normalised: glTF's LINEAR samplers play "
                  "rotations by slerp, glTF 2.0 Appendix C"};
  }
  return {.sampler = "", .why_none = "an interpolation keypose does not know"};
}

std::optional<std::string> gltf_form_refusal(Interpolation interpolation, std::string_view setting) {
  const GltfForm form = gltf_form(interpolation);
  if (!form.sampler.empty()) return std::nullopt;
  std::string choices;
  for (Interpolation other : kInterpolations) {
    const std::string_view sampler = gltf_form(other).sampler;
    if (sampler.empty()) continue;
    if (!choices.empty()) choices += " or ";
    choices += fmt::format("{}{} ({} samplers)", setting, interpolation_name(other), sampler);
  }
  return fmt::format(
      "glTF has no form for {} interpolation ({}): choose {}, so that the error reported is the error of "
      "what plays",
      interpolation_name(interpolation), form.why_none, choices);
}

}  // namespace keypose
