#pragma once
// Command-line guards and parsers that are not library API: refusing an output that names an
// input, and `--shard I/N`.

#include <filesystem>
#include <span>
#include <string_view>

#include "keypose/batch.h"
#include "keypose/error.h"

namespace keypose::cli {

/// kInvalidArgument if output names the same file as any of inputs (keypose::same_file, io.h:
/// through links, in any spelling, or a hard link), so that no command ever replaces the file it
/// reads.
Result<void> refuse_overwriting_inputs(const std::filesystem::path& output,
                                       std::span<const std::filesystem::path> inputs);

/// Parses `--shard I/N` (decimal, 0 <= I < N, N >= 1). kInvalidArgument otherwise.
Result<Shard> parse_shard(std::string_view text);

}  // namespace keypose::cli
