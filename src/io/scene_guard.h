#pragma once
// The checks a scene file passes before assimp sees it. assimp 5.2.5 is not hardened against
// hostile input (it trusts counts and offsets, recurses on nesting and node cycles), so every
// offset, length, count and nesting depth it would follow is bounded here first, on the same
// bytes that are then handed to it. Errors are located: file, and the byte offset (binary FBX,
// GLB, JSON) or line (ASCII FBX, Collada).

#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/scene.h"

namespace keypose::detail {

/// Binary FBX: every node record's end offset, property list and array within its parent and the
/// file, nesting and records bounded, compressed arrays' decoded sizes bounded. ASCII FBX: brace
/// nesting bounded.
Result<void> check_fbx_bytes(std::span<const char> bytes, std::string_view name,
                             const SceneReadOptions& options);

/// The samplers of each glTF animation (by index) that assimp 5.2.5 does not play as the file
/// says: it reads a CUBICSPLINE sampler's key values and drops its tangents, and keeps no
/// interpolation mode, so the reader slerps and lerps between their keys like LINEAR ones.
struct GltfSamplerModes {
  std::vector<std::size_t> cubic;  ///< CUBICSPLINE samplers per animation
  std::vector<std::size_t> step;   ///< STEP samplers per animation
};

/// glTF JSON (a .gltf, or a GLB's JSON chunk): nesting, the node graph (indices in range, one
/// parent per node, no cycles, depth bounded), buffers, buffer views and accessors within each
/// other. bin_bytes: the GLB's BIN chunk length (-1: none). base_dir: where a .gltf's external
/// buffers are (empty: from memory, external buffers refused). modes (when given): the samplers
/// per animation that are not LINEAR.
Result<void> check_gltf_json(std::string_view json, std::string_view name, const SceneReadOptions& options,
                             long long bin_bytes, const std::filesystem::path& base_dir,
                             GltfSamplerModes* modes = nullptr);

/// GLB container: header, chunk lengths within the file, then check_gltf_json on its JSON chunk.
Result<void> check_glb_bytes(std::span<const char> bytes, std::string_view name,
                             const SceneReadOptions& options, GltfSamplerModes* modes = nullptr);

/// Collada XML: element nesting bounded.
Result<void> check_xml_bytes(std::span<const char> bytes, std::string_view name,
                             const SceneReadOptions& options);

/// DirectX .x: the text format only (binary and compressed files refused), brace nesting bounded.
Result<void> check_x_bytes(std::span<const char> bytes, std::string_view name,
                           const SceneReadOptions& options);

}  // namespace keypose::detail
