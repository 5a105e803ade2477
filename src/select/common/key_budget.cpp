// The argument checks shared by the selectors (keypose/select.h), so that every selector refuses
// an impossible key budget with the same message.

#include <fmt/format.h>

#include "keypose/select.h"

namespace keypose {

Result<void> check_frame_count(std::size_t frames) {
  if (frames < 2) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("key frame selection needs at least 2 frames, got {}", frames));
  }
  return {};
}

Result<void> check_key_budget(std::size_t frames, std::size_t key_count) {
  if (auto ok = check_frame_count(frames); !ok) return ok;
  if (key_count < 2 || key_count > frames) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("key count must be between 2 and the {} analysed frames, got {}", frames, key_count));
  }
  return {};
}

std::size_t pinned_key_floor(std::size_t rows, std::span<const std::size_t> pinned) noexcept {
  if (rows == 0) return 0;
  std::size_t floor = rows == 1 ? 1 : 2;  // the first and the last row
  for (std::size_t p : pinned) floor += (p != 0 && p != rows - 1) ? 1 : 0;
  return floor;
}

Result<void> check_pinned(std::size_t rows, std::span<const std::size_t> pinned,
                          std::optional<std::size_t> key_count) {
  for (std::size_t i = 0; i < pinned.size(); ++i) {
    if (pinned[i] >= rows) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("pinned row {} is past the {} analysed frames", pinned[i], rows));
    }
    if (i > 0 && pinned[i] <= pinned[i - 1]) {
      return fail(
          ErrorCode::kInvalidArgument, "", 0, 0,
          fmt::format("pinned rows must be sorted and unique: {} after {}", pinned[i], pinned[i - 1]));
    }
  }
  const std::size_t floor = pinned_key_floor(rows, pinned);
  if (key_count && *key_count < floor) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{} keys cannot hold the {} pinned frames and the first and last frame ({} keys "
                            "at least)",
                            *key_count, pinned.size(), floor));
  }
  return {};
}

}  // namespace keypose
