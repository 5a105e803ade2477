#pragma once
// Errors as values: every expected failure (bad input, I/O) is an Error returned through
// Result<T>; no exception crosses the public API.

#include <cstdint>
#include <expected>
#include <string>

namespace keypose {

/// What kind of failure. Stable names (see error_code_name) are part of the JSON/CLI contract.
enum class ErrorCode : std::uint8_t {
  kIo,               ///< file cannot be opened, read or written
  kEmpty,            ///< input is empty (or only white space)
  kSyntax,           ///< unexpected word or structure
  kUnbalanced,       ///< braces do not match
  kChannelCount,     ///< CHANNELS count differs from the channel names that follow
  kUnknownChannel,   ///< a channel name that is not one of the six BVH channels
  kBadNumber,        ///< a word where a number belongs, or a malformed number
  kNonFinite,        ///< NaN or infinity in the data
  kFrameCount,       ///< fewer or more values than Frames x channels
  kLimit,            ///< the input exceeds a documented limit (size, depth, count)
  kInvalidArgument,  ///< a caller-supplied option is out of range
  kMismatch,         ///< two inputs that must agree do not (skeleton vs motion, ...)
};

/// Stable lowercase name of a code, e.g. "bad_number".
const char* error_code_name(ErrorCode code) noexcept;

/// A located error. line and column are 1-based; 0 means "not tied to a position".
struct Error {
  ErrorCode code = ErrorCode::kSyntax;
  std::string file;
  std::uint32_t line = 0;
  std::uint32_t column = 0;
  std::string message;
  /// The option field the error is about, as the options of the call name it ("keys",
  /// "budget.joints[2]"); empty: none. It is data, not text, so that a front-end names it its own
  /// way (the CLI's flag, Python's keyword) by replacing this member: the message then says the
  /// rest ("must be >= 2, got 1"), and described() puts the two together.
  std::string field = {};

  /// "FIELD: message", or the message alone without a field.
  [[nodiscard]] std::string described() const;
  /// "FILE:LINE:COL: described()" (or "FILE: described()" without a position), on one line:
  /// control bytes of the file name or the message (a newline, a terminal escape) are written as
  /// \xNN.
  [[nodiscard]] std::string located_message() const;
};

template <typename T>
using Result = std::expected<T, Error>;

/// Builds an unexpected Error in one expression: `return fail(ErrorCode::kIo, path, 0, 0, "...")`.
inline std::unexpected<Error> fail(ErrorCode code, std::string file, std::uint32_t line, std::uint32_t column,
                                   std::string message) {
  return std::unexpected<Error>(Error{code, std::move(file), line, column, std::move(message)});
}

/// The same for an error about one option field (Error::field): `fail_field(ErrorCode::kInvalidArgument,
/// "keys", "must be >= 2, got 1")`, not tied to a file or a position.
inline std::unexpected<Error> fail_field(ErrorCode code, std::string field, std::string message) {
  return std::unexpected<Error>(Error{code, "", 0, 0, std::move(message), std::move(field)});
}

}  // namespace keypose
