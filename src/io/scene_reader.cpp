// FBX, glTF 2.0 and Collada skeletal animation through assimp, onto keypose's Motion.
//
// The steps (docs/formats.md, "FBX, glTF and Collada"):
//  1. The bytes are bounded and checked (scene_guard.h) before assimp parses them (binary FBX:
//     handed to assimp with the compressed arrays the check inflated stored inflated).
//  2. The skeleton: the nodes the chosen animation moves (and the bones of skinned meshes), with
//     the nodes between them; assimp's FBX helper nodes (`$AssimpFbx$`: pivots, pre- and
//     post-rotations) folded into the joint below them; nodes above the skeleton that do not move
//     (the armature, its axis turn and scale) folded into the root; meshes ignored.
//  3. Each joint re-expressed in axes that are the world's at the rest pose (the nodes' own
//     transforms), as BVH joints are: OFFSETs in the parent's rest axes, rotations identity at
//     rest. World positions do not change; a Blender export of a BVH gets the BVH's channels back.
//  4. The animation sampled on one frame grid: positions interpolated linearly and rotations by
//     slerp between keys (assimp's own interpolation), held before the first and after the last.
//  5. Rotations as Zrotation Yrotation Xrotation channels, unwrapped (each frame takes, of the two
//     Euler solutions and their 360-degree turns, the one nearest the previous frame's angles);
//     position channels on the joints whose translation moves.

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include <assimp/config.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>

#include "keypose/io.h"
#include "keypose/kinematics.h"
#include "keypose/scene.h"
#include "scene_guard.h"

namespace keypose {

const char* scene_format_name(SceneFormat format) noexcept {
  switch (format) {
    case SceneFormat::kFbx: return "fbx";
    case SceneFormat::kGltf: return "gltf";
    case SceneFormat::kGlb: return "glb";
    case SceneFormat::kCollada: return "dae";
    case SceneFormat::kDirectX: return "x";
  }
  return "fbx";
}

std::optional<SceneFormat> scene_format_of(const std::filesystem::path& path) noexcept {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".fbx") return SceneFormat::kFbx;
  if (ext == ".gltf") return SceneFormat::kGltf;
  if (ext == ".glb") return SceneFormat::kGlb;
  if (ext == ".dae") return SceneFormat::kCollada;
  if (ext == ".x") return SceneFormat::kDirectX;
  return std::nullopt;
}

bool translation_moves(std::span<const Vec3> per_frame) noexcept {
  if (per_frame.size() < 2) return false;
  const Vec3& first = per_frame.front();
  const double tol = 1e-5 * (1.0 + std::sqrt(first.x * first.x + first.y * first.y + first.z * first.z));
  return std::any_of(per_frame.begin() + 1, per_frame.end(), [&](const Vec3& v) {
    return std::abs(v.x - first.x) > tol || std::abs(v.y - first.y) > tol || std::abs(v.z - first.z) > tol;
  });
}

namespace {

// x' = m x + t; m may carry scale.
struct Affine {
  Mat3 m;
  Vec3 t;
};

Vec3 add(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 scaled(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }

Affine operator*(const Affine& a, const Affine& b) { return {a.m * b.m, add(a.m * b.t, a.t)}; }

Affine from_ai(const aiMatrix4x4& a) {
  Affine r;
  r.m.m = {a.a1, a.a2, a.a3, a.b1, a.b2, a.b3, a.c1, a.c2, a.c3};
  r.t = {a.a4, a.b4, a.c4};
  return r;
}

Affine trs(const Vec3& t, const Quat& q, const Vec3& s) {
  Affine r;
  r.m = to_matrix(q);
  for (int row = 0; row < 3; ++row) {
    r.m(row, 0) *= s.x;
    r.m(row, 1) *= s.y;
    r.m(row, 2) *= s.z;
  }
  r.t = t;
  return r;
}

struct Decomposed {
  Vec3 t;
  Quat r;
  Vec3 s;
  bool mirrored = false;
};

// m = R * diag(s): the scales are the columns' lengths. A mirror (det < 0) is reported, not kept.
Decomposed decompose(const Affine& a) {
  Decomposed d;
  d.t = a.t;
  Mat3 r = a.m;
  std::array<double, 3> s{};
  for (int c = 0; c < 3; ++c) {
    s[static_cast<std::size_t>(c)] = std::sqrt(r(0, c) * r(0, c) + r(1, c) * r(1, c) + r(2, c) * r(2, c));
    const double inv = s[static_cast<std::size_t>(c)] > 0 ? 1.0 / s[static_cast<std::size_t>(c)] : 0.0;
    for (int row = 0; row < 3; ++row) r(row, c) *= inv;
  }
  const double det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) -
                     r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                     r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
  if (det < 0) {
    d.mirrored = true;
    s[0] = -s[0];
    for (int row = 0; row < 3; ++row) r(row, 0) = -r(row, 0);
  }
  // Orthonormalise (float keys leave the columns slightly off) through the quaternion.
  d.r = normalize(to_quat(r));
  d.s = {s[0], s[1], s[2]};
  return d;
}

Quat to_keypose(const aiQuaternion& q) { return normalize(Quat{q.w, q.x, q.y, q.z}); }
Vec3 to_keypose(const aiVector3D& v) { return {v.x, v.y, v.z}; }

// The index i of the last key with time <= t (0 before the first), advancing a cursor: the
// frames are sampled in time order, so the whole take costs one pass over the keys.
template <class Key>
std::size_t seek(const Key* keys, std::size_t n, double t, std::size_t& cursor) {
  while (cursor + 1 < n && keys[cursor + 1].mTime <= t) ++cursor;
  return cursor;
}

template <class Key>
double fraction(const Key* keys, std::size_t n, std::size_t i, double t) {
  if (i + 1 >= n || t <= keys[i].mTime) return 0.0;
  const double span = keys[i + 1].mTime - keys[i].mTime;
  return span > 0 ? std::min(1.0, (t - keys[i].mTime) / span) : 0.0;
}

Vec3 lerp_key(const aiVectorKey* keys, std::size_t n, double t, std::size_t& cursor) {
  const std::size_t i = seek(keys, n, t, cursor);
  const Vec3 a = to_keypose(keys[i].mValue);
  const double f = fraction(keys, n, i, t);
  if (f == 0.0) return a;
  const Vec3 b = to_keypose(keys[i + 1].mValue);
  return {a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f, a.z + (b.z - a.z) * f};
}

// The last two rotation keys made unit, in the slots of their index's parity: a frame between
// keys i and i + 1 finds key i in its slot when the frame before lay between i - 1 and i.
struct UnitKeys {
  std::array<std::size_t, 2> index{SIZE_MAX, SIZE_MAX};
  std::array<Quat, 2> value{};
  Quat operator()(const aiQuatKey* keys, std::size_t i) {
    const std::size_t slot = i & 1U;
    if (index[slot] != i) {
      index[slot] = i;
      value[slot] = to_keypose(keys[i].mValue);
    }
    return value[slot];
  }
};

Quat slerp_key(const aiQuatKey* keys, std::size_t n, double t, std::size_t& cursor, UnitKeys& unit) {
  const std::size_t i = seek(keys, n, t, cursor);
  const Quat a = unit(keys, i);
  const double f = fraction(keys, n, i, t);
  if (f == 0.0) return a;
  return slerp(a, unit(keys, i + 1), f);
}

// One node of the hierarchy, flattened parent before child.
struct Node {
  const aiNode* node = nullptr;
  long parent = -1;
  std::string name;
  const aiNodeAnim* channel = nullptr;
  bool helper = false;  // assimp's FBX pivot / pre-rotation node
  bool in_skeleton = false;
  bool candidate = false;
  bool bone = false;  // a bone of a skinned mesh
  // The channel's position (scaling) keys all hold one value: every time gives that value, and
  // it is read without seeking or interpolating (a baked export keys every bone's translation
  // and scale at every frame, most of them constant).
  bool position_constant = false;
  bool scaling_constant = false;
  std::size_t depth = 0;
};

struct ChannelState {
  std::size_t position = 0, rotation = 0, scaling = 0;
  UnitKeys rotation_keys;
};

// The node's transform at time t: its animation channel where it has one (a channel replaces the
// node's own transform, as in assimp), else its transform in the file.
// The channel's own translation, rotation and scale at time t (n.channel set); without
// `with_translation` the translation is left zero (a joint whose translation is its OFFSET);
// without `with_scale` the scale is left (1, 1, 1) (keys known to scale nothing).
Decomposed channel_at(const Node& n, double t, ChannelState& state, bool with_translation = true,
                      bool with_scale = true) {
  const aiNodeAnim* c = n.channel;
  Decomposed rest;
  if (c->mNumPositionKeys == 0 || c->mNumRotationKeys == 0 || c->mNumScalingKeys == 0)
    rest = decompose(from_ai(n.node->mTransformation));
  const Vec3 p = !with_translation     ? Vec3{}
                 : n.position_constant ? to_keypose(c->mPositionKeys[0].mValue)
                 : c->mNumPositionKeys ? lerp_key(c->mPositionKeys, c->mNumPositionKeys, t, state.position)
                                       : rest.t;
  const Quat r = c->mNumRotationKeys ? slerp_key(c->mRotationKeys, c->mNumRotationKeys, t, state.rotation,
                                                 state.rotation_keys)
                                     : rest.r;
  const Vec3 s = !with_scale          ? Vec3{1, 1, 1}
                 : n.scaling_constant ? to_keypose(c->mScalingKeys[0].mValue)
                 : c->mNumScalingKeys ? lerp_key(c->mScalingKeys, c->mNumScalingKeys, t, state.scaling)
                                      : rest.s;
  return Decomposed{p, r, s, false};
}

Affine node_at(const Node& n, double t, ChannelState& state) {
  if (!n.channel) return from_ai(n.node->mTransformation);
  const Decomposed d = channel_at(n, t, state);
  return trs(d.t, d.r, d.s);
}

template <class Key>
bool keys_constant(const Key* keys, std::size_t n) {
  for (std::size_t i = 1; i < n; ++i)
    if (!(keys[i].mValue == keys[0].mValue)) return false;
  return true;
}

bool channel_constant(const aiNodeAnim* c) {
  return !c || (keys_constant(c->mPositionKeys, c->mNumPositionKeys) &&
                keys_constant(c->mRotationKeys, c->mNumRotationKeys) &&
                keys_constant(c->mScalingKeys, c->mNumScalingKeys));
}

template <class Key>
bool keys_sane(const Key* keys, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(keys[i].mTime) || (i > 0 && keys[i].mTime < keys[i - 1].mTime)) return false;
  }
  return true;
}

bool finite_keys(const aiNodeAnim* c) {
  for (unsigned i = 0; i < c->mNumPositionKeys; ++i) {
    const auto& v = c->mPositionKeys[i].mValue;
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return false;
  }
  for (unsigned i = 0; i < c->mNumScalingKeys; ++i) {
    const auto& v = c->mScalingKeys[i].mValue;
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return false;
  }
  for (unsigned i = 0; i < c->mNumRotationKeys; ++i) {
    const auto& q = c->mRotationKeys[i].mValue;
    if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) ||
        (q.w == 0 && q.x == 0 && q.y == 0 && q.z == 0))
      return false;
  }
  return true;
}

template <class T>
std::optional<T> meta(const aiMetadata* m, const char* key) {
  T v{};
  if (m && m->Get(key, v)) return v;
  return std::nullopt;
}

// Unwrap an Euler triple against the previous frame's: of the two ZYX solutions, each angle
// moved by whole turns to the previous one's, the nearer.
std::array<double, 3> unwrap(const std::array<double, 3>& e, const std::array<double, 3>& prev) {
  std::array<std::array<double, 3>, 2> options = {
      e, std::array<double, 3>{e[0] + 180.0, 180.0 - e[1], e[2] + 180.0}};
  double best_cost = INFINITY;
  std::array<double, 3> best = e;
  for (auto& c : options) {
    double cost = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      // round(x) is x's signed zero below one half: the common case, without the library call.
      const double turns = (prev[i] - c[i]) / 360.0;
      c[i] += 360.0 * (std::abs(turns) < 0.5 ? std::copysign(0.0, turns) : std::round(turns));
      cost += std::abs(c[i] - prev[i]);
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = c;
    }
  }
  return best;
}

std::string assimp_hint(SceneFormat f) {
  switch (f) {
    case SceneFormat::kFbx: return "fbx";
    case SceneFormat::kGltf: return "gltf";
    case SceneFormat::kGlb: return "glb";
    case SceneFormat::kCollada: return "dae";
    case SceneFormat::kDirectX: return "x";
  }
  return "fbx";
}

Result<void> guard(std::span<const char> bytes, SceneFormat format, std::string_view name,
                   const SceneReadOptions& options, const std::filesystem::path& base_dir,
                   detail::GltfSamplerModes* modes = nullptr) {
  if (bytes.empty()) return fail(ErrorCode::kEmpty, std::string(name), 0, 0, "empty file");
  switch (format) {
    case SceneFormat::kFbx: return detail::check_fbx_bytes(bytes, name, options);  // import_fbx's
    case SceneFormat::kGlb: return detail::check_glb_bytes(bytes, name, options, modes);
    case SceneFormat::kGltf:
      return detail::check_gltf_json(std::string_view(bytes.data(), bytes.size()), name, options, -1,
                                     base_dir, modes);
    case SceneFormat::kCollada: return detail::check_xml_bytes(bytes, name, options);
    case SceneFormat::kDirectX: return detail::check_x_bytes(bytes, name, options);
  }
  return {};
}

void configure(Assimp::Importer& importer) {
  // Only what a skeleton and its animation need: no materials, textures, cameras or lights.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_MATERIALS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_TEXTURES, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_CAMERAS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_LIGHTS, false);
}

struct Converter {
  const aiScene& scene;
  SceneFormat format;
  std::string_view name;
  const SceneReadOptions& options;
  const detail::GltfSamplerModes& modes;  // glTF: the samplers assimp does not play as written

  [[nodiscard]] std::unexpected<Error> error(ErrorCode code, const std::string& what) const {
    return fail(code, std::string(name), 0, 0, what);
  }

  Result<std::vector<Node>> flatten() const {
    std::vector<Node> nodes;
    std::vector<std::pair<const aiNode*, long>> stack{{scene.mRootNode, -1}};
    while (!stack.empty()) {
      auto [n, parent] = stack.back();
      stack.pop_back();
      if (nodes.size() >= options.max_nodes)
        return error(ErrorCode::kLimit,
                     fmt::format("more than {} nodes (SceneReadOptions::max_nodes)", options.max_nodes));
      Node out;
      out.node = n;
      out.parent = parent;
      out.name = n->mName.C_Str();
      out.helper = out.name.find("$AssimpFbx$") != std::string::npos;
      out.depth = parent < 0 ? 0 : nodes[static_cast<std::size_t>(parent)].depth + 1;
      if (out.depth > options.max_depth)
        return error(ErrorCode::kLimit, fmt::format("nodes nest deeper than {} (SceneReadOptions::max_depth)",
                                                    options.max_depth));
      nodes.push_back(std::move(out));
      const long self = static_cast<long>(nodes.size() - 1);
      for (unsigned i = n->mNumChildren; i-- > 0;) {
        if (n->mChildren[i]) stack.emplace_back(n->mChildren[i], self);
      }
    }
    return nodes;
  }

  std::vector<SceneAnimation> list_animations() const {
    std::vector<SceneAnimation> out;
    for (unsigned a = 0; a < scene.mNumAnimations; ++a) {
      const aiAnimation* an = scene.mAnimations[a];
      SceneAnimation s;
      s.name = an->mName.C_Str();
      s.channels = an->mNumChannels;
      double lo = INFINITY, hi = -INFINITY;
      for (unsigned c = 0; c < an->mNumChannels; ++c) {
        const aiNodeAnim* ch = an->mChannels[c];
        s.max_keys = std::max<std::size_t>(
            {s.max_keys, ch->mNumPositionKeys, ch->mNumRotationKeys, ch->mNumScalingKeys});
        for (const auto& [n, t0, t1] :
             {std::tuple{ch->mNumPositionKeys, ch->mNumPositionKeys ? ch->mPositionKeys[0].mTime : 0.0,
                         ch->mNumPositionKeys ? ch->mPositionKeys[ch->mNumPositionKeys - 1].mTime : 0.0},
              std::tuple{ch->mNumRotationKeys, ch->mNumRotationKeys ? ch->mRotationKeys[0].mTime : 0.0,
                         ch->mNumRotationKeys ? ch->mRotationKeys[ch->mNumRotationKeys - 1].mTime : 0.0}}) {
          if (n == 0) continue;
          lo = std::min(lo, t0);
          hi = std::max(hi, t1);
        }
      }
      const double tps = ticks_per_second(*an);
      s.duration_s = hi >= lo ? (hi - lo) / tps : 0.0;
      out.push_back(std::move(s));
    }
    return out;
  }

  [[nodiscard]] double ticks_per_second(const aiAnimation& an) const {
    if (an.mTicksPerSecond > 0 && std::isfinite(an.mTicksPerSecond)) return an.mTicksPerSecond;
    return 1.0;  // assimp: 0 when the file states none; the times are then seconds
  }

  Result<std::size_t> choose(const std::vector<SceneAnimation>& animations) const {
    const std::string& want = options.animation;
    if (want.empty()) return 0;
    std::size_t index = 0;
    const auto [end, ec] = std::from_chars(want.data(), want.data() + want.size(), index);
    if (ec == std::errc{} && end == want.data() + want.size()) {
      if (index < animations.size()) return index;
    } else {
      for (std::size_t i = 0; i < animations.size(); ++i)
        if (animations[i].name == want) return i;
    }
    std::string names;
    for (std::size_t i = 0; i < animations.size(); ++i)
      names += fmt::format("{}{} '{}'", i ? ", " : "", i, animations[i].name);
    return error(ErrorCode::kInvalidArgument,
                 fmt::format("no animation '{}' (SceneReadOptions::animation); the file has {}: {}", want,
                             animations.size(), names));
  }

  Result<SceneMotion> convert() const {
    SceneMotion out;
    out.format = format;
    out.animations = list_animations();
    if (scene.mNumAnimations == 0)
      return error(
          ErrorCode::kEmpty,
          fmt::format("no skeletal animation: the file has {} meshes and no animation", scene.mNumMeshes));
    auto chosen = choose(out.animations);
    if (!chosen) return std::unexpected(chosen.error());
    out.animation = *chosen;
    const aiAnimation& anim = *scene.mAnimations[*chosen];
    const std::string anim_label = fmt::format("animation {} '{}'", *chosen, anim.mName.C_Str());
    if (!scene.mRootNode) return error(ErrorCode::kSyntax, "the scene has no nodes");
    auto flat = flatten();
    if (!flat) return std::unexpected(flat.error());
    std::vector<Node>& nodes = *flat;

    // Channels onto nodes (by name, as assimp binds them: the first node of that name).
    std::unordered_map<std::string, std::size_t> by_name;
    for (std::size_t i = 0; i < nodes.size(); ++i) by_name.emplace(nodes[i].name, i);
    double t_first = INFINITY, t_last = -INFINITY;
    std::vector<double> spacing;
    struct Densest {
      std::size_t count = 0;
      double first = 0, last = 0;
      bool even = false;
    } densest;
    const double tps = ticks_per_second(anim);
    std::size_t animated = 0;
    for (unsigned c = 0; c < anim.mNumChannels; ++c) {
      const aiNodeAnim* ch = anim.mChannels[c];
      if (!ch) continue;
      const auto it = by_name.find(ch->mNodeName.C_Str());
      if (it == by_name.end()) continue;
      if (!keys_sane(ch->mPositionKeys, ch->mNumPositionKeys) ||
          !keys_sane(ch->mRotationKeys, ch->mNumRotationKeys) ||
          !keys_sane(ch->mScalingKeys, ch->mNumScalingKeys))
        return error(ErrorCode::kSyntax, fmt::format("{}: the keys of node '{}' are not in time order",
                                                     anim_label, ch->mNodeName.C_Str()));
      if (!finite_keys(ch))
        return error(ErrorCode::kNonFinite, fmt::format("{}: node '{}' has a non-finite or zero key value",
                                                        anim_label, ch->mNodeName.C_Str()));
      Node& n = nodes[it->second];
      n.channel = ch;
      n.position_constant =
          ch->mNumPositionKeys > 0 && keys_constant(ch->mPositionKeys, ch->mNumPositionKeys);
      n.scaling_constant = ch->mNumScalingKeys > 0 && keys_constant(ch->mScalingKeys, ch->mNumScalingKeys);
      ++animated;
      const auto span_keys = [&](const auto* keys, unsigned count) {
        if (count == 0) return;
        if (count > densest.count && keys[count - 1].mTime > keys[0].mTime) {
          densest = {count, keys[0].mTime, keys[count - 1].mTime, true};
          const double mean = (densest.last - densest.first) / static_cast<double>(count - 1);
          for (unsigned k = 1; k < count && densest.even; ++k)
            densest.even = std::abs(keys[k].mTime - keys[k - 1].mTime - mean) <= 0.01 * mean;
        }
        t_first = std::min(t_first, keys[0].mTime);
        t_last = std::max(t_last, keys[count - 1].mTime);
        for (unsigned k = 1; k < count; ++k)
          if (keys[k].mTime > keys[k - 1].mTime) spacing.push_back((keys[k].mTime - keys[k - 1].mTime) / tps);
      };
      span_keys(ch->mPositionKeys, ch->mNumPositionKeys);
      span_keys(ch->mRotationKeys, ch->mNumRotationKeys);
      span_keys(ch->mScalingKeys, ch->mNumScalingKeys);
      // An animated helper node moves the joint below it.
      std::size_t real = it->second;
      while (nodes[real].helper && nodes[real].node->mNumChildren == 1) {
        const auto child = std::find_if(nodes.begin() + static_cast<std::ptrdiff_t>(real) + 1, nodes.end(),
                                        [&](const Node& x) { return x.parent == static_cast<long>(real); });
        if (child == nodes.end()) break;
        real = static_cast<std::size_t>(child - nodes.begin());
      }
      nodes[real].candidate = true;
    }
    if (animated == 0 || !std::isfinite(t_first))
      return error(ErrorCode::kEmpty,
                   fmt::format("no skeletal animation: {} moves no node of the hierarchy", anim_label));
    // Bones of skinned meshes belong to the skeleton even where the animation leaves them still.
    for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
      const aiMesh* mesh = scene.mMeshes[m];
      if (!mesh) continue;
      for (unsigned b = 0; b < mesh->mNumBones; ++b) {
        if (!mesh->mBones[b]) continue;
        const auto it = by_name.find(mesh->mBones[b]->mName.C_Str());
        if (it != by_name.end()) nodes[it->second].candidate = nodes[it->second].bone = true;
      }
    }

    // The lowest common ancestor of the candidates, then the paths to it.
    long lca = -1;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (!nodes[i].candidate) continue;
      if (lca < 0) {
        lca = static_cast<long>(i);
        continue;
      }
      long a = static_cast<long>(i), b = lca;
      while (nodes[static_cast<std::size_t>(a)].depth > nodes[static_cast<std::size_t>(b)].depth)
        a = nodes[static_cast<std::size_t>(a)].parent;
      while (nodes[static_cast<std::size_t>(b)].depth > nodes[static_cast<std::size_t>(a)].depth)
        b = nodes[static_cast<std::size_t>(b)].parent;
      while (a != b) {
        a = nodes[static_cast<std::size_t>(a)].parent;
        b = nodes[static_cast<std::size_t>(b)].parent;
      }
      lca = a;
    }
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (!nodes[i].candidate) continue;
      for (long p = static_cast<long>(i); p >= 0 && !nodes[static_cast<std::size_t>(p)].in_skeleton;
           p = nodes[static_cast<std::size_t>(p)].parent) {
        nodes[static_cast<std::size_t>(p)].in_skeleton = true;
        if (p == lca) break;
      }
    }
    // Fold the still nodes at the top (scene root, armature, axis and scale nodes, helpers) into
    // the root while they lead to the skeleton through a single child.
    std::vector<std::vector<std::size_t>> children(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i].parent >= 0 && nodes[i].in_skeleton)
        children[static_cast<std::size_t>(nodes[i].parent)].push_back(i);
    // (A still joint at the top, such as a game rig's unmoving "Root" bone, is folded with them.)
    std::size_t root = static_cast<std::size_t>(lca);
    while (children[root].size() == 1 &&
           (nodes[root].helper || (!nodes[root].bone && channel_constant(nodes[root].channel)))) {
      nodes[root].in_skeleton = false;
      root = children[root][0];
    }

    // Joints: the skeleton's nodes but helpers, parent before child.
    std::vector<long> joint_of(nodes.size(), -1);
    std::vector<std::size_t> joint_node;
    std::vector<long> joint_parent;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (!nodes[i].in_skeleton || nodes[i].helper) continue;
      long jp = -1;
      if (i != root) {
        long p = nodes[i].parent;
        while (p >= 0 && nodes[static_cast<std::size_t>(p)].helper &&
               joint_of[static_cast<std::size_t>(p)] < 0)
          p = nodes[static_cast<std::size_t>(p)].parent;
        if (p < 0 || joint_of[static_cast<std::size_t>(p)] < 0) continue;  // not below the root
        jp = joint_of[static_cast<std::size_t>(p)];
      }
      joint_of[i] = static_cast<long>(joint_node.size());
      joint_node.push_back(i);
      joint_parent.push_back(jp);
    }
    const std::size_t joints = joint_node.size();
    // The chain of nodes each joint's transform is the product of: from below its parent joint
    // (for the root: from the scene root) down to itself.
    std::vector<std::vector<std::size_t>> chain(joints);
    for (std::size_t j = 0; j < joints; ++j) {
      std::vector<std::size_t>& c = chain[j];
      const long stop =
          joint_parent[j] < 0 ? -1 : static_cast<long>(joint_node[static_cast<std::size_t>(joint_parent[j])]);
      for (long p = static_cast<long>(joint_node[j]); p != stop && p >= 0;
           p = nodes[static_cast<std::size_t>(p)].parent)
        c.push_back(static_cast<std::size_t>(p));
      std::reverse(c.begin(), c.end());
    }

    // The frame grid.
    const double span_s = (t_last - t_first) / tps;
    double fps = 0;
    if (options.fps) {
      if (!(*options.fps > 0 && std::isfinite(*options.fps)))
        return fail(ErrorCode::kInvalidArgument, std::string(name), 0, 0, "frame rate must be positive");
      fps = *options.fps;
    } else if (format == SceneFormat::kFbx && anim.mTicksPerSecond > 0) {
      fps = anim.mTicksPerSecond;  // assimp's FBX ticks are the file's frames
      out.fps_from_file = true;
    } else if (densest.count > 1 && densest.last > densest.first) {
      // The channel with the most keys: evenly spaced (a baked take) gives its mean spacing; else
      // the smallest spacing of any channel, so that no key falls between two frames.
      const double mean = (densest.last - densest.first) / tps / static_cast<double>(densest.count - 1);
      const double smallest = *std::min_element(spacing.begin(), spacing.end());
      fps = 1.0 / (densest.even ? mean : smallest);
    } else {
      fps = 30.0;  // a single pose: one frame, and a frame time to go with it
    }
    const double frames_real = std::round(span_s * fps) + 1;
    if (!(frames_real >= 1) || frames_real > static_cast<double>(options.max_frames))
      return error(ErrorCode::kLimit, fmt::format("{}: {:.6g} s at {:.6g} fps is {:.6g} frames, more than {} "
                                                  "(SceneReadOptions::max_frames)",
                                                  anim_label, span_s, fps, frames_real, options.max_frames));
    const auto frames = static_cast<std::size_t>(frames_real);

    // Rest transforms, the rest axes of each joint, and the scale above the skeleton.
    std::vector<Affine> rest_world(joints);
    std::vector<Quat> rest_axes(joints);
    double unit_scale = 1.0;
    for (std::size_t j = 0; j < joints; ++j) {
      Affine local;
      for (std::size_t n : chain[j]) local = local * from_ai(nodes[n].node->mTransformation);
      rest_world[j] =
          joint_parent[j] < 0 ? local : rest_world[static_cast<std::size_t>(joint_parent[j])] * local;
      const Decomposed d = decompose(rest_world[j]);
      rest_axes[j] = d.r;
      if (joint_parent[j] < 0) {
        // The root's rest transform with the still nodes above it: its scale is the skeleton's
        // unit (an armature's scale, a root bone's own).
        const Decomposed a = decompose(rest_world[j]);
        if (a.mirrored)
          return error(ErrorCode::kSyntax,
                       "the skeleton root and the nodes above it mirror it (negative scale): not supported");
        const double s = a.s.x;
        if (!(s > 0) || std::abs(a.s.y - s) > 1e-4 * s || std::abs(a.s.z - s) > 1e-4 * s)
          return error(
              ErrorCode::kSyntax,
              fmt::format(
                  "the skeleton root and the nodes above it scale it unevenly ({:.6g}, {:.6g}, {:.6g}): not supported",
                  a.s.x, a.s.y, a.s.z));
        unit_scale = s;
      }
    }

    // Channels: ZYX rotations on every joint; positions where the translation moves.
    const std::size_t values_per_frame_max = joints * 6;
    if (joints == 0 || static_cast<double>(frames) * static_cast<double>(values_per_frame_max) >
                           static_cast<double>(options.max_values) * 2)
      return error(
          ErrorCode::kLimit,
          fmt::format("{} joints x {} frames is more than SceneReadOptions::max_values", joints, frames));
    // Sampled joint by joint (a joint's nodes and its unwrapping depend on no other joint). First
    // each joint's translation at every frame, which says whether it moves (translation_moves) and
    // so where each joint's channels lie; then every frame's channels straight into its row.
    std::vector<ChannelState> state(nodes.size());
    const auto parent_axes_of = [&](std::size_t j) {
      return joint_parent[j] < 0 ? Quat{} : rest_axes[static_cast<std::size_t>(joint_parent[j])];
    };
    // The joint's transform at time t: a joint that is one animated node (the usual case) is its
    // channel; a chain of helper or folded nodes is composed, then decomposed. For a joint of one
    // node, only the parts asked for are read (the others are left zero).
    enum class Part : std::uint8_t { kTranslation, kWhole, kRotationAndScale };
    const auto joint_at = [&](std::size_t j, double t, Part part, bool with_scale = true) {
      Decomposed d;
      const Node& only = nodes[chain[j][0]];
      if (chain[j].size() == 1 && only.channel) {
        if (part == Part::kTranslation) {
          const aiNodeAnim* c = only.channel;
          d.t = only.position_constant ? to_keypose(c->mPositionKeys[0].mValue)
                : c->mNumPositionKeys
                    ? lerp_key(c->mPositionKeys, c->mNumPositionKeys, t, state[chain[j][0]].position)
                    : decompose(from_ai(only.node->mTransformation)).t;
        } else {
          d = channel_at(only, t, state[chain[j][0]], part == Part::kWhole, with_scale);
          d.mirrored = d.s.x * d.s.y * d.s.z < 0;
        }
      } else {
        Affine local;
        for (std::size_t n : chain[j]) local = local * node_at(nodes[n], t, state[n]);
        d = decompose(local);
      }
      return d;
    };
    const auto translation_of = [&](std::size_t j, const Decomposed& d) {
      return joint_parent[j] < 0 ? scaled(d.t, 1.0 / unit_scale) : rotate(parent_axes_of(j), d.t);
    };
    const auto time_of = [&](std::size_t f) { return t_first + static_cast<double>(f) * tps / fps; };
    // A node between a joint and its parent may lead to several joints: its keys are sought from
    // the first frame for each joint, and again for the second pass.
    const auto restart = [&](std::size_t j) {
      for (std::size_t n : chain[j]) state[n] = ChannelState{};
    };
    std::vector<Vec3> joint_translation(frames);
    std::vector<Vec3> key_translation;
    std::vector<Vec3> offsets(joints);
    std::vector<bool> moves(joints, false);
    for (std::size_t j = 0; j < joints; ++j) {
      const Node& only = nodes[chain[j][0]];
      if (chain[j].size() == 1 && only.channel && only.position_constant) {
        // One translation at every frame: the joint's OFFSET, and it does not move.
        offsets[j] = translation_of(j, joint_at(j, time_of(0), Part::kTranslation));
        continue;
      }
      restart(j);
      if (chain[j].size() == 1 && only.channel && only.channel->mNumPositionKeys > 0) {
        // Every frame's translation is a key's, held, or a blend of two neighbouring keys (and
        // translation_of is linear): when translation_moves finds no key away from the first
        // frame's translation, no frame lies farther (up to rounding), and the frames need not
        // be sampled to say that the joint does not move. Otherwise they are.
        const aiNodeAnim* c = only.channel;
        key_translation.assign(1, translation_of(j, joint_at(j, time_of(0), Part::kTranslation)));
        for (unsigned k = 0; k < c->mNumPositionKeys; ++k)
          key_translation.push_back(
              translation_of(j, Decomposed{to_keypose(c->mPositionKeys[k].mValue), {}, {}, false}));
        if (!translation_moves(key_translation)) {
          offsets[j] = key_translation[0];
          continue;
        }
        restart(j);
      }
      for (std::size_t f = 0; f < frames; ++f)
        joint_translation[f] = translation_of(j, joint_at(j, time_of(f), Part::kTranslation));
      offsets[j] = joint_translation[0];
      moves[j] = translation_moves(joint_translation);
    }
    std::vector<std::size_t> first_channel(joints);
    std::size_t width = 0;
    for (std::size_t j = 0; j < joints; ++j) {
      first_channel[j] = width;
      width += moves[j] ? 6 : 3;
    }
    if (static_cast<double>(frames) * static_cast<double>(width) > static_cast<double>(options.max_values))
      return error(ErrorCode::kLimit, fmt::format("{} frames x {} channels is more than {} values "
                                                  "(SceneReadOptions::max_values)",
                                                  frames, width, options.max_values));
    Motion& motion = out.motion;
    motion.values.resize(frames * width);
    std::vector<std::size_t> first_scaled(joints, frames);  // the first frame the joint is scaled at
    for (std::size_t j = 0; j < joints; ++j) {
      restart(j);
      const Quat parent_axes = parent_axes_of(j);
      const Quat rest_inverse = conjugate(rest_axes[j]);
      const double expected = joint_parent[j] < 0 ? unit_scale : 1.0;
      // A joint's scale differs from its rest scale: by more than 1e-4 of it, or mirrored.
      const auto scaled_off = [&](const Vec3& sc, bool mirrored) {
        return mirrored || std::abs(sc.x - expected) > 1e-4 * expected ||
               std::abs(sc.y - expected) > 1e-4 * expected || std::abs(sc.z - expected) > 1e-4 * expected;
      };
      // Scale keys none of which is scaled_off scale no frame, whatever blends them (the bounds
      // are a box, and positive scales stay positive): such a joint's frames are not checked,
      // nor its scale sampled.
      const Node& only = nodes[chain[j][0]];
      bool scale_plain = chain[j].size() == 1 && only.channel && only.channel->mNumScalingKeys > 0;
      for (unsigned k = 0; scale_plain && k < only.channel->mNumScalingKeys; ++k) {
        const Vec3 sk = to_keypose(only.channel->mScalingKeys[k].mValue);
        scale_plain = sk.x > 0 && sk.y > 0 && sk.z > 0 && !scaled_off(sk, false);
      }
      std::array<double, 3> previous{};
      for (std::size_t f = 0; f < frames; ++f) {
        const Decomposed d =
            joint_at(j, time_of(f), moves[j] ? Part::kWhole : Part::kRotationAndScale, !scale_plain);
        if (!scale_plain && first_scaled[j] == frames && scaled_off(d.s, d.mirrored)) first_scaled[j] = f;
        double* row = motion.values.data() + f * width + first_channel[j];
        if (moves[j]) {
          const Vec3 tr = translation_of(j, d);
          row[0] = tr.x;
          row[1] = tr.y;
          row[2] = tr.z;
          row += 3;
        }
        auto e = quat_to_euler(EulerOrder::kZYX, parent_axes * d.r * rest_inverse);
        if (f > 0) e = unwrap(e, previous);
        previous = e;
        std::copy(e.begin(), e.end(), row);
      }
    }
    // The warnings in the order of the frames the joints are first scaled at.
    std::vector<std::size_t> scaled_joint;
    for (std::size_t j = 0; j < joints; ++j)
      if (first_scaled[j] < frames) scaled_joint.push_back(j);
    std::stable_sort(scaled_joint.begin(), scaled_joint.end(),
                     [&](std::size_t a, std::size_t b) { return first_scaled[a] < first_scaled[b]; });
    for (std::size_t j : scaled_joint)
      motion.warnings.push_back(
          Error{ErrorCode::kSyntax, std::string(name), 0, 0,
                fmt::format("joint '{}' is scaled (or mirrored) in {}: keypose keeps rotations "
                            "and translations only, its scale is ignored",
                            nodes[joint_node[j]].name, anim_label)});

    // assimp 5.2.5 keeps no sampler mode: a CUBICSPLINE sampler's tangents are dropped (its key
    // values read), a STEP sampler's keys are blended. Said, not read silently as another curve
    // (docs/formats.md, "Known limits": measured by SceneGltf.CubicSplineIsReadAtItsKeysAndSaidSo).
    const auto count_in = [&](const std::vector<std::size_t>& per_animation) {
      return *chosen < per_animation.size() ? per_animation[*chosen] : std::size_t{0};
    };
    if (const std::size_t cubic = count_in(modes.cubic); cubic > 0)
      motion.warnings.push_back(Error{
          ErrorCode::kSyntax, std::string(name), 0, 0,
          fmt::format("{}: {} CUBICSPLINE sampler{} read without {} tangents (assimp 5.2.5 drops them): the "
                      "key poses at the key times are the file's, the frames between keys are slerped and "
                      "lerped, not the file's cubic curve",
                      anim_label, cubic, cubic == 1 ? "" : "s", cubic == 1 ? "its" : "their")});
    if (const std::size_t step = count_in(modes.step); step > 0)
      motion.warnings.push_back(Error{
          ErrorCode::kSyntax, std::string(name), 0, 0,
          fmt::format("{}: {} STEP sampler{} read as LINEAR (assimp 5.2.5 keeps no sampler mode): the key "
                      "poses at the key times are the file's, the frames between keys are blended, not held",
                      anim_label, step, step == 1 ? "" : "s")});
    if (out.animations.size() > 1 && options.animation.empty())
      motion.warnings.push_back(
          Error{ErrorCode::kSyntax, std::string(name), 0, 0,
                fmt::format("the file has {} animations; read {}, the first (the animation "
                            "option picks another by name or index)",
                            out.animations.size(), anim_label)});
    Skeleton& sk = motion.skeleton;
    std::unordered_map<std::string, int> seen_names;
    for (std::size_t j = 0; j < joints; ++j) {
      Joint joint;
      joint.name = nodes[joint_node[j]].name;
      if (joint.name.empty()) joint.name = fmt::format("joint{}", j);
      if (int& count = seen_names[joint.name]; count++ > 0) {
        motion.warnings.push_back(
            Error{ErrorCode::kSyntax, std::string(name), 0, 0,
                  fmt::format("two joints are named '{}'; the second is read as '{}#{}'", joint.name,
                              joint.name, count)});
        joint.name += fmt::format("#{}", count);
      }
      joint.parent = static_cast<int>(joint_parent[j]);
      joint.offset = offsets[j];
      if (moves[j])
        joint.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
      joint.channels.insert(joint.channels.end(),
                            {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation});
      joint.first_channel = sk.channel_count();
      // End Sites: leaf nodes under the joint that the animation does not move (Blender's _end
      // bones, Mixamo's *_End), at their rest offsets in the joint's rest axes.
      const aiNode* an = nodes[joint_node[j]].node;
      for (unsigned c = 0; c < an->mNumChildren; ++c) {
        const aiNode* child = an->mChildren[c];
        if (!child || child->mNumChildren != 0 || child->mNumMeshes != 0) continue;
        const auto it = by_name.find(child->mName.C_Str());
        if (it == by_name.end() || nodes[it->second].in_skeleton || nodes[it->second].channel) continue;
        joint.end_sites.push_back(rotate(rest_axes[j], from_ai(child->mTransformation).t));
      }
      sk.joints.push_back(std::move(joint));
    }
    motion.frames = frames;
    motion.frame_time = 1.0 / fps;
    // Degenerate transforms (a zero scale, float overflow) give no rotation to read.
    const auto finite = [](const Vec3& v) {
      return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    bool all_finite =
        std::all_of(motion.values.begin(), motion.values.end(), [](double v) { return std::isfinite(v); });
    for (const Joint& joint : sk.joints) {
      all_finite = all_finite && finite(joint.offset);
      for (const Vec3& e : joint.end_sites) all_finite = all_finite && finite(e);
    }
    if (!all_finite)
      return error(
          ErrorCode::kNonFinite,
          fmt::format("{}: the transforms give non-finite values (a zero scale or numbers out of range)",
                      anim_label));
    switch (format) {
      case SceneFormat::kFbx: motion.format = SourceFormat::kFbx; break;
      case SceneFormat::kGltf:
      case SceneFormat::kGlb: motion.format = SourceFormat::kGltf; break;
      case SceneFormat::kCollada: motion.format = SourceFormat::kCollada; break;
      case SceneFormat::kDirectX: motion.format = SourceFormat::kDirectX; break;
    }

    // Units and axes as the file declares them.
    const aiMetadata* md = scene.mMetaData;
    double file_cm = 100.0;
    std::string unit_from = "glTF: metres";
    if (format == SceneFormat::kFbx) {
      const auto factor = meta<double>(md, "UnitScaleFactor");
      const auto factor_f = meta<float>(md, "UnitScaleFactor");
      file_cm = factor ? *factor : factor_f ? static_cast<double>(*factor_f) : 1.0;
      if (!(file_cm > 0) || !std::isfinite(file_cm)) file_cm = 1.0;
      unit_from = fmt::format("FBX UnitScaleFactor {:g} cm", file_cm);
    } else if (format == SceneFormat::kCollada) {
      unit_from = "Collada: metres after assimp's <unit> scale";
    } else if (format == SceneFormat::kDirectX) {
      file_cm = 0.0;  // none: the unit rule decides
      unit_from = "DirectX .x: the format states no unit";
    }
    out.declared_cm_per_unit = file_cm * unit_scale;
    out.declared_unit_note = unit_scale == 1.0
                                 ? unit_from
                                 : fmt::format("{} x scale {:g} of the skeleton root and the nodes above it",
                                               unit_from, unit_scale);
    out.declared_up = "+Y";
    if (format == SceneFormat::kFbx) {
      const auto axis = meta<int32_t>(md, "UpAxis");
      const auto sign = meta<int32_t>(md, "UpAxisSign");
      if (axis && *axis >= 0 && *axis <= 2)
        out.declared_up = fmt::format("{}{}", sign && *sign < 0 ? '-' : '+', "XYZ"[*axis]);
    }
    return out;
  }
};

Result<SceneMotion> convert_scene(const aiScene* scene, const Assimp::Importer& importer, SceneFormat format,
                                  std::string_view name, const SceneReadOptions& options,
                                  const detail::GltfSamplerModes& modes = {}) {
  if (!scene) {
    const char* why = importer.GetErrorString();
    return fail(ErrorCode::kSyntax, std::string(name), 0, 0,
                fmt::format("assimp cannot read it as {}: {}", scene_format_name(format),
                            why && *why ? why : "no reason given"));
  }
  return Converter{*scene, format, name, options, modes}.convert();
}

Result<SceneMotion> import_guarded(const auto& run, std::string_view name) {
  try {
    return run();
  } catch (const std::bad_alloc&) {
    return fail(ErrorCode::kLimit, std::string(name), 0, 0, "out of memory reading the scene");
  } catch (const std::exception& e) {
    return fail(ErrorCode::kSyntax, std::string(name), 0, 0, fmt::format("assimp: {}", e.what()));
  }
}

// The FBX file assimp's importer reads: the checked file as FbxForAssimp writes it (its
// compressed arrays inflated) or, where that is the file itself, the file's bytes, as one file
// served from memory. assimp 5.2.5 reads it whole into a buffer of its own in one call, which
// FbxForAssimp::write fills without a copy of the image in between.
constexpr const char* kFbxImageName = "keypose-checked.fbx";

// The sources of the file (its bytes, the inflated arrays) are released once the whole file has
// been read, so that they are not held while assimp parses (assimp reads it once); a read after
// that gets nothing.
class FbxImageStream final : public Assimp::IOStream {
 public:
  FbxImageStream(detail::FbxForAssimp& image, std::span<const char> bytes, std::string* owner)
      : image_(image), bytes_(bytes), owner_(owner), size_(image.size() > 0 ? image.size() : bytes.size()) {}
  size_t Read(void* buffer, size_t size, size_t count) override {
    if (released_ || size == 0 || count == 0 || position_ >= size_) return 0;
    const std::size_t n = std::min(count, (size_ - position_) / size);
    const std::span<char> out(static_cast<char*>(buffer), n * size);
    if (image_.size() > 0)
      image_.write(out, position_);
    else
      std::memcpy(out.data(), bytes_.data() + position_, out.size());
    const bool whole = position_ == 0 && out.size() == size_;
    position_ += out.size();
    if (whole) {
      image_.release();
      if (owner_ != nullptr) std::string().swap(*owner_);
      released_ = true;
    }
    return n;
  }
  size_t Write(const void* /*buffer*/, size_t /*size*/, size_t /*count*/) override { return 0; }
  aiReturn Seek(size_t offset, aiOrigin origin) override {
    const std::size_t base = origin == aiOrigin_SET ? 0 : origin == aiOrigin_CUR ? position_ : size_;
    if (offset > size_ - std::min(base, size_)) return aiReturn_FAILURE;
    position_ = base + offset;
    return aiReturn_SUCCESS;
  }
  [[nodiscard]] size_t Tell() const override { return position_; }
  [[nodiscard]] size_t FileSize() const override { return size_; }
  void Flush() override {}

 private:
  detail::FbxForAssimp& image_;
  std::span<const char> bytes_;
  std::string* owner_;  // the string holding bytes_, or none (the caller's span)
  std::size_t size_;
  std::size_t position_ = 0;
  bool released_ = false;
};

// Opens nothing but that one file (a texture or .fbm folder the importer looks for is not there).
class FbxImageSystem final : public Assimp::IOSystem {
 public:
  FbxImageSystem(detail::FbxForAssimp& image, std::span<const char> bytes, std::string* owner)
      : image_(image), bytes_(bytes), owner_(owner) {}
  bool Exists(const char* path) const override {
    return path != nullptr && std::string_view(path) == kFbxImageName;
  }
  [[nodiscard]] char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char* path, const char* mode) override {
    if (!Exists(path) || mode == nullptr ||
        std::string_view(mode).find_first_of("wa+") != std::string_view::npos)
      return nullptr;
    return new FbxImageStream(image_, bytes_, owner_);
  }
  void Close(Assimp::IOStream* stream) override { delete stream; }

 private:
  detail::FbxForAssimp& image_;
  std::span<const char> bytes_;
  std::string* owner_;
};

// An FBX file's bytes: checked, then read by assimp with its arrays inflated by the check.
// `owner`: the string holding the bytes, released once assimp has read them (or none).
Result<SceneMotion> import_fbx(std::span<const char> bytes, std::string_view name,
                               const SceneReadOptions& options, std::string* owner = nullptr) {
  if (bytes.empty()) return fail(ErrorCode::kEmpty, std::string(name), 0, 0, "empty file");
  auto image = detail::check_fbx_for_assimp(bytes, name, options);
  if (!image) return std::unexpected(image.error());
  return import_guarded(
      [&]() -> Result<SceneMotion> {
        Assimp::Importer importer;
        configure(importer);
        importer.SetIOHandler(new FbxImageSystem(*image, bytes, owner));  // the importer owns and deletes it
        const aiScene* scene = importer.ReadFile(kFbxImageName, 0);
        return convert_scene(scene, importer, SceneFormat::kFbx, name, options);
      },
      name);
}

}  // namespace

Result<SceneMotion> parse_scene(std::span<const char> bytes, SceneFormat format, std::string_view name,
                                const SceneReadOptions& options) {
  if (bytes.size() > options.max_bytes)
    return fail(
        ErrorCode::kLimit, std::string(name), 0, 0,
        fmt::format("{} bytes, more than SceneReadOptions::max_bytes = {}", bytes.size(), options.max_bytes));
  if (format == SceneFormat::kFbx) return import_fbx(bytes, name, options);
  detail::GltfSamplerModes modes;
  if (auto g = guard(bytes, format, name, options, {}, &modes); !g) return std::unexpected(g.error());
  return import_guarded(
      [&]() -> Result<SceneMotion> {
        Assimp::Importer importer;
        configure(importer);
        const std::string hint = assimp_hint(format);
        const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0, hint.c_str());
        return convert_scene(scene, importer, format, name, options, modes);
      },
      name);
}

Result<SceneMotion> read_scene(const std::filesystem::path& path, const SceneReadOptions& options) {
  const auto format = scene_format_of(path);
  if (!format)
    return fail(ErrorCode::kInvalidArgument, path.string(), 0, 0,
                "not a scene file (expected .fbx, .gltf, .glb, .dae or .x)");
  auto bytes = read_file(path, options.max_bytes);
  if (!bytes) return std::unexpected(bytes.error());
  const std::string name = path.string();
  if (*format == SceneFormat::kFbx)
    return import_fbx(std::span<const char>(bytes->data(), bytes->size()), name, options, &*bytes);
  if (*format != SceneFormat::kGltf)
    return parse_scene(std::span<const char>(bytes->data(), bytes->size()), *format, name, options);
  // A .gltf may name its buffers as files beside it: checked there, then read by assimp from the path.
  detail::GltfSamplerModes modes;
  if (auto g = guard(std::span<const char>(bytes->data(), bytes->size()), *format, name, options,
                     path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path(), &modes);
      !g)
    return std::unexpected(g.error());
  return import_guarded(
      [&]() -> Result<SceneMotion> {
        Assimp::Importer importer;
        configure(importer);
        const aiScene* scene = importer.ReadFile(path.string(), 0);
        return convert_scene(scene, importer, *format, name, options, modes);
      },
      name);
}

}  // namespace keypose
