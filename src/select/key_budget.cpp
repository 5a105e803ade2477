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

}  // namespace keypose
