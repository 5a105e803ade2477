#pragma once
// BVH (Biovision Hierarchy) reader and writer. What is accepted and rejected is written in
// docs/formats.md; every rejection is an Error with a code and a 1-based line and column.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// Limits that keep hostile input from exhausting memory or time.
struct BvhReadOptions {
  std::size_t max_depth = 1024;                       ///< joints nested deeper are kLimit (real: < 64)
  std::size_t max_file_bytes = std::size_t{4} << 30;  ///< larger files are kLimit (4 GiB)
  std::size_t max_name_bytes = 1024;                  ///< longer ROOT/JOINT names are kLimit (real: < 64)
  /// Whole frames after the Frames: count (Boxing_Toes.bvh has one) are ignored with a warning
  /// when true, and are a kFrameCount error when false. A partial surplus is always an error.
  bool allow_surplus_frames = true;
};

/// Parses BVH text. file_name is only used in error messages.
Result<Motion> parse_bvh(std::string_view text, std::string_view file_name,
                         const BvhReadOptions& options = {});

/// Reads and parses a BVH file.
Result<Motion> read_bvh(const std::filesystem::path& path, const BvhReadOptions& options = {});

/// BvhWriteOptions::decimals at which values are written exactly (shortest round-trip text).
inline constexpr int kBvhExactDecimals = 17;

/// How values are written.
struct BvhWriteOptions {
  /// Digits after the decimal point for every channel value and offset, 0..16 (clamped), so
  /// a value reads back within 0.5 * 10^-decimals. kBvhExactDecimals (17) writes the shortest
  /// text that reads back to the identical double (e.g. "0.0083333", "1e-05").
  int decimals = 6;
};

/// BVH text of a motion: tab-indented, LF line endings, one frame per line. Frame time is
/// written with the shortest text that reads back to the same double. kInvalidArgument when the
/// motion fails check_motion.
Result<std::string> format_bvh(const Motion& motion, const BvhWriteOptions& options = {});

/// Writes format_bvh(motion) to path atomically (temporary file + rename). Errors as format_bvh
/// (nothing is written), then kIo.
Result<void> write_bvh(const Motion& motion, const std::filesystem::path& path,
                       const BvhWriteOptions& options = {});

}  // namespace keypose
