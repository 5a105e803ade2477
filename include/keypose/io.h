#pragma once
// File helpers shared by every reader and writer: whole-file reads with located errors, and
// atomic writes (temporary file in the same folder + rename) that never replace an input.

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "keypose/error.h"

namespace keypose {

/// Reads a whole file into memory. kIo on failure; kLimit when larger than max_bytes.
Result<std::string> read_file(const std::filesystem::path& path,
                              std::size_t max_bytes = std::size_t{4} << 30);

/// Writes content to path atomically: a temporary file beside it is written, flushed and renamed
/// over path, so a crash never leaves half a file. kIo on failure (the temporary is removed).
Result<void> write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// kInvalidArgument if output names the same file as any of inputs (also through links or
/// different spellings), so that no command ever replaces the file it reads.
Result<void> refuse_overwriting_inputs(const std::filesystem::path& output,
                                       std::span<const std::filesystem::path> inputs);

}  // namespace keypose
