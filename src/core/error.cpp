#include "keypose/error.h"

#include <fmt/format.h>

#include "text.h"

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

std::string Error::described() const {
  return field.empty() ? message : fmt::format("{}: {}", field, message);
}

std::string Error::located_message() const {
  // Escaped as a whole: a file or joint name with a newline or a terminal escape sequence in it
  // must not split the one-line message or reach the terminal.
  const std::string text = described();
  if (line == 0) return text::escape_controls(file.empty() ? text : fmt::format("{}: {}", file, text));
  return text::escape_controls(fmt::format("{}:{}:{}: {}", file, line, column, text));
}

}  // namespace keypose
