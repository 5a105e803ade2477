#pragma once
// File helpers shared by every reader and writer: whole-file reads with located errors, and
// atomic writes (temporary file in the same folder + rename) that never replace an input, a
// link or a device.

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "keypose/error.h"

namespace keypose {

/// Largest standard input keypose reads (the "-" file of load_motion): 1 GiB. A pipe has no size
/// to check up front, so the bound is applied while reading.
inline constexpr std::size_t kStandardInputMaxBytes = std::size_t{1} << 30;

/// Reads a whole regular file (symbolic links followed) into memory. kIo when it cannot be
/// opened or read, and at once, before anything is read, when it is not a regular file (a
/// directory, a FIFO, a device such as /dev/zero); kLimit when larger than max_bytes or when
/// memory runs out.
Result<std::string> read_file(const std::filesystem::path& path,
                              std::size_t max_bytes = std::size_t{4} << 30);

/// Reads an open descriptor (a pipe, standard input) to its end. name is used in messages.
/// kIo on a read error; kLimit once more than max_bytes arrive (reading stops there).
Result<std::string> read_stream(int fd, std::string_view name,
                                std::size_t max_bytes = kStandardInputMaxBytes);

/// read_file and read_stream for a text format (BVH, ASF, AMC): the same, except that reading
/// stops at the first NUL byte, which no such file holds: kSyntax located at its line and column
/// (lines counted at '\n'). /dev/zero on standard input is refused at its first byte, and a
/// file of text padded with zeros costs the memory of its text, not of its size.
Result<std::string> read_text_file(const std::filesystem::path& path,
                                   std::size_t max_bytes = std::size_t{4} << 30);
Result<std::string> read_text_stream(int fd, std::string_view name,
                                     std::size_t max_bytes = kStandardInputMaxBytes);

/// Writes content to path (docs/cli.md, "Conventions"):
/// - a regular file or a new path: atomically, a temporary file beside the target written,
///   flushed and renamed over it, so a crash never leaves half a file; a file replaced keeps its
///   permissions;
/// - a symbolic link (also a dangling one): through it, to the file it leads to; the link stays;
/// - a character device (/dev/null) or a FIFO: written in place, as a shell's '>' does (a FIFO
///   waits for its reader); nothing is renamed over it;
/// - a directory, block device or socket: refused (kIo), nothing written.
/// kIo on failure (the temporary is removed; the old content is intact).
Result<void> write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Standard base64 with padding (RFC 4648, section 4) of bytes: the buffer of a .gltf's data:
/// URI, and the .glb that an HTML report embeds for download.
std::string base64_encode(std::string_view bytes);

}  // namespace keypose
