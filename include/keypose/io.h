#pragma once
// File helpers shared by every reader and writer: whole-file reads with located errors, and
// atomic writes (temporary file in the same folder + rename) that never replace an input, a
// link or a device.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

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

/// Every temporary file keypose creates is named kTemporaryPrefix + PID "-" HOST "-" RANDOM ".tmp"
/// (".keypose-4711-1a2b3c4d-0123456789abcdef.tmp"): hidden, in the folder of the file it becomes,
/// with the creating process's id, 8 hex digits of a hash of the host name and 16 random hex
/// digits (getrandom). It is created exclusively (O_CREAT | O_EXCL | O_NOFOLLOW, mode 0600, a new
/// name on a clash), so no file or link already there is ever opened, and only renamed into place
/// when complete. The pid and host let batch prove that a leftover is its own
/// (remove_abandoned_temporaries).
inline constexpr std::string_view kTemporaryPrefix = ".keypose-";

/// The process and host hash in a temporary's file name, when the name is exactly keypose's
/// pattern (kTemporaryPrefix); nullopt for every other name.
struct TemporaryOwner {
  long pid = 0;
  std::uint32_t host = 0;
};
std::optional<TemporaryOwner> temporary_owner(std::string_view file_name);

/// The hash of this machine's host name that temporaries carry.
std::uint32_t temporary_host_tag();

/// Removes, under dir (recursively, links not followed), the regular files whose names are
/// keypose's temporaries (temporary_owner) made on this host by a process that is no longer
/// running (no process has the id, or the one that has it started after the file was last
/// written): what a killed run left. Nothing else is touched: a temporary of a live process (another
/// run writing into the same folder), of another host (a shared folder), or any other name stays.
/// Returns the number removed; kIo when dir cannot be read.
Result<std::size_t> remove_abandoned_temporaries(const std::filesystem::path& dir);

/// The file a write to path lands in, as one comparable path: symbolic links at path followed
/// (also a dangling one, to where it points), then the real path of the parent folder (links,
/// "." and ".." resolved by the system) joined with the name. So "x.json", "./x.json",
/// "$PWD/x.json" and "sub/../x.json" give one path whether or not the file exists. A parent that
/// does not exist (the write fails anyway) is normalised as written, made absolute.
std::filesystem::path output_identity(const std::filesystem::path& path);

/// True when a and b name one file: the same output_identity, or, when both exist, the same
/// device and inode (two hard links).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

/// The outputs of one command, all or nothing (docs/cli.md, "Conventions"). stage() writes each
/// output's content to a temporary beside it (flushed); commit() renames them all into place.
/// When a stage or the commit fails, none of the new files appears and every file that was there
/// keeps its old content: a file about to be replaced is first hard-linked to a temporary name,
/// and an earlier rename is undone from it if a later one fails. Destroying an uncommitted
/// transaction removes its temporaries. Each output follows write_file_atomic's rules (links
/// written through, devices and FIFOs written in place at the commit, before any rename; those
/// cannot be undone).
class OutputTransaction {
 public:
  OutputTransaction() = default;
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  ~OutputTransaction();

  /// Writes content to a temporary for path. kIo when path cannot be written (a directory, a
  /// folder missing, a full disk); kInvalidArgument when an earlier stage names the same file
  /// (same_file). Nothing appears at path until commit().
  Result<void> stage(const std::filesystem::path& path, std::string_view content);

  /// Puts every staged output into place. kIo naming the output that failed, with the system's
  /// reason for the call that failed; the other outputs are then as before the transaction.
  Result<void> commit();

 private:
  struct Staged {
    std::filesystem::path path;       // as given, for messages
    std::filesystem::path target;     // where it lands (links followed)
    std::filesystem::path temporary;  // empty: written in place (a device, a FIFO)
    std::string in_place;             // the content of an in-place output
  };
  std::vector<Staged> staged_;
  void abandon() noexcept;  // removes every temporary still staged; the transaction is over
};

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
/// kIo on failure (the temporary is removed; the old content is intact). One OutputTransaction
/// with one stage.
Result<void> write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Standard base64 with padding (RFC 4648, section 4) of bytes: the buffer of a .gltf's data:
/// URI, and the .glb that an HTML report embeds for download.
std::string base64_encode(std::string_view bytes);

}  // namespace keypose
