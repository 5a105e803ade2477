#pragma once
// The checks a scene file passes before assimp sees it. assimp 5.2.5 is not hardened against
// hostile input (it trusts counts and offsets, recurses on nesting and node cycles), so every
// offset, length, count and nesting depth it would follow is bounded here first, on the same
// bytes that are then handed to it. Errors are located: file, and the byte offset (binary FBX,
// GLB, JSON) or line (ASCII FBX, Collada).

#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/scene.h"

namespace keypose::detail {

/// Binary FBX: every node record's end offset, property list and array within its parent and the
/// file, nesting and records bounded, compressed arrays' decoded sizes bounded, each of them
/// inflating to its declared size with its Adler-32 checksum, Model names unique. ASCII FBX:
/// brace nesting bounded, Model names unique.
Result<void> check_fbx_bytes(std::span<const char> bytes, std::string_view name,
                             const SceneReadOptions& options);

/// A checked FBX file as assimp is handed it. A binary FBX file's compressed arrays (zlib, encoding
/// 1) are inflated once, here, where the guard checks them: assimp gets the file with each of them
/// stored inflated (encoding 0) and every record's end offset and property-list length moved to
/// match, so that it parses the same values without inflating anything (zlib ran twice on the
/// rotation curves before, and assimp's inflate was 30 % of reading a Blender export:
/// docs/results.md, "Reading speed"). Arrays whose compressed bytes are equal are inflated once
/// (a baked take's curves share one KeyTime array). The ASCII format, a file without compressed
/// arrays, and one whose inflated form would not fit the format's 32-bit fields are handed over as
/// they are (size() 0).
class FbxForAssimp {
 public:
  /// Bytes of the file with its arrays inflated; 0: hand assimp the file's own bytes.
  [[nodiscard]] std::size_t size() const noexcept { return image_size_; }
  /// out.size() bytes of that file from byte `from` (from + out.size() <= size()); not after
  /// release().
  void write(std::span<char> out, std::size_t from = 0) const;
  /// Frees the inflated arrays (once assimp has its copy of the file); size() stays.
  void release() noexcept {
    std::vector<char>().swap(inflated_);
    std::vector<std::size_t>().swap(records_);
    std::vector<std::size_t>().swap(growth_);
    std::vector<Array>().swap(arrays_);
  }

 private:
  friend Result<FbxForAssimp> check_fbx_for_assimp(std::span<const char>, std::string_view,
                                                   const SceneReadOptions&);
  struct Array {
    std::size_t at = 0;        // its type byte in the file
    std::size_t stored = 0;    // compressed bytes
    std::size_t unpacked = 0;  // bytes inflated
    std::size_t inflated = 0;  // where they lie in inflated_
  };
  [[nodiscard]] std::size_t moved(std::size_t offset) const;  // an offset of the file in the image
  std::span<const char> bytes_;
  bool wide_ = false;
  std::vector<std::size_t> records_;  // every record's start, in file order
  std::vector<Array> arrays_;         // every compressed array, in file order
  std::vector<std::size_t> growth_;   // growth_[i]: bytes the arrays before arrays_[i] add
  std::vector<char> inflated_;
  std::size_t image_size_ = 0;
};

/// check_fbx_bytes, keeping what it inflated for assimp. `bytes` must outlive the result.
Result<FbxForAssimp> check_fbx_for_assimp(std::span<const char> bytes, std::string_view name,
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
