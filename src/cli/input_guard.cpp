// refuse_overwriting_inputs and parse_shard (input_guard.h).

#include "input_guard.h"

#include <fmt/format.h>

#include <charconv>

#include "keypose/io.h"

namespace keypose::cli {

namespace fs = std::filesystem;

Result<void> refuse_overwriting_inputs(const fs::path& output, std::span<const fs::path> inputs) {
  // One identity for every comparison of files (io.h, same_file): the parent's real path + the
  // name, and device + inode where both exist (hard links).
  for (const auto& input : inputs) {
    if (same_file(output, input)) {
      return fail(ErrorCode::kInvalidArgument, output.string(), 0, 0,
                  fmt::format("refusing to overwrite the input file {}", input.string()));
    }
  }
  return {};
}

Result<Shard> parse_shard(std::string_view text) {
  const auto bad = [&] {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("--shard must be I/N with 0 <= I < N, got \"{}\"", text));
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) return bad();
  Shard s;
  const char* first = text.data();
  const char* mid = text.data() + slash;
  const char* last = text.data() + text.size();
  auto [p1, e1] = std::from_chars(first, mid, s.index);
  auto [p2, e2] = std::from_chars(mid + 1, last, s.count);
  if (e1 != std::errc{} || p1 != mid || e2 != std::errc{} || p2 != last || s.count == 0 ||
      s.index >= s.count) {
    return bad();
  }
  return s;
}

}  // namespace keypose::cli
