#include "keypose/error.h"

#include <fmt/format.h>

namespace keypose {

const char* error_code_name(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::kIo: return "io";
    case ErrorCode::kEmpty: return "empty";
    case ErrorCode::kSyntax: return "syntax";
    case ErrorCode::kUnbalanced: return "unbalanced";
    case ErrorCode::kChannelCount: return "channel_count";
    case ErrorCode::kUnknownChannel: return "unknown_channel";
    case ErrorCode::kBadNumber: return "bad_number";
    case ErrorCode::kNonFinite: return "non_finite";
    case ErrorCode::kFrameCount: return "frame_count";
    case ErrorCode::kLimit: return "limit";
    case ErrorCode::kInvalidArgument: return "invalid_argument";
    case ErrorCode::kMismatch: return "mismatch";
  }
  return "unknown";
}

std::string Error::located_message() const {
  if (line == 0) return file.empty() ? message : fmt::format("{}: {}", file, message);
  return fmt::format("{}:{}:{}: {}", file, line, column, message);
}

}  // namespace keypose
