#pragma once
// Private helpers shared by the ASF and AMC readers: both formats are line oriented, with '#'
// comments, words separated by blanks, and LF, CRLF or CR line endings.

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"

#include "core/text.h"

namespace keypose::asf_detail {

/// One blank-separated word of a line; '(' and ')' are words of their own (ASF `limits`).
struct Word {
  std::string_view text;
  std::uint32_t column = 0;  ///< 1-based byte column
};

using text::iequals;
using text::quote;

/// Walks the text line by line (lines end at LF, CRLF or CR) and splits each line into words,
/// dropping '#' comments. Nothing is copied: words point into the text.
class LineSplitter {
 public:
  explicit LineSplitter(std::string_view text) : text_(text) {}

  /// Advances to the next line; false at the end of the text. Blank lines are returned too
  /// (with no words), so callers see every line number.
  bool next() {
    if (pos_ > text_.size() || (pos_ == text_.size() && started_)) return false;
    started_ = true;
    if (line_ < std::numeric_limits<std::uint32_t>::max()) ++line_;
    const std::size_t start = pos_;
    // A line ends at LF, CRLF or a lone CR (old Mac files): a CR-only file is many lines, not
    // one line that its first '#' comment would swallow whole.
    std::size_t stop = text_.find_first_of("\r\n", start);
    if (stop == std::string_view::npos) stop = text_.size();
    const bool crlf = stop + 1 < text_.size() && text_[stop] == '\r' && text_[stop + 1] == '\n';
    pos_ = stop + (crlf ? 2 : 1);  // beyond the end after the last line
    words_.clear();
    std::size_t i = start;
    while (i < stop) {
      const char c = text_[i];
      if (c == '#') break;
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++i;
        continue;
      }
      const std::size_t w = i;
      if (c == '(' || c == ')') {
        ++i;
      } else {
        while (i < stop) {
          const char d = text_[i];
          if (d == ' ' || d == '\t' || d == '\r' || d == '\f' || d == '\v' || d == '#' || d == '(' ||
              d == ')')
            break;
          ++i;
        }
      }
      words_.push_back(Word{text_.substr(w, i - w), column_of(w - start)});
    }
    end_column_ = column_of(stop - start);
    return true;
  }

  [[nodiscard]] std::uint32_t line() const noexcept { return line_; }
  [[nodiscard]] const std::vector<Word>& words() const noexcept { return words_; }
  /// Column just after the last byte of the line (where a missing word would have been).
  [[nodiscard]] std::uint32_t end_column() const noexcept { return end_column_; }

 private:
  static std::uint32_t column_of(std::size_t offset) noexcept {
    return offset >= std::numeric_limits<std::uint32_t>::max() - 1 ? std::numeric_limits<std::uint32_t>::max()
                                                                   : static_cast<std::uint32_t>(offset + 1);
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  bool started_ = false;
  std::uint32_t line_ = 0;
  std::uint32_t end_column_ = 1;
  std::vector<Word> words_;
};

/// Parses a word as a double, locale-free. Infinity is accepted only when allow_infinite (ASF
/// limits may be "-inf"/"inf"); NaN never. `what` names the value in messages.
inline Result<double> parse_double(const Word& w, std::string_view file, std::uint32_t line,
                                   std::string_view what, bool allow_infinite = false) {
  const char* first = w.text.data();
  const char* last = first + w.text.size();
  // from_chars rejects a leading '+', files may have it; "+-5" and "++5" stay errors, as in BVH.
  if (first != last && *first == '+' && first + 1 != last && first[1] != '-' && first[1] != '+') ++first;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::invalid_argument) {
    return fail(ErrorCode::kBadNumber, std::string(file), line, w.column,
                fmt::format("expected {}, got {}", what, quote(w.text)));
  }
  if (ptr != last) {
    return fail(ErrorCode::kBadNumber, std::string(file), line, w.column,
                fmt::format("malformed number {} for {}", quote(w.text), what));
  }
  if (ec == std::errc::result_out_of_range) {
    return fail(ErrorCode::kBadNumber, std::string(file), line, w.column,
                fmt::format("number out of range {} for {}", quote(w.text), what));
  }
  if (std::isnan(value) || (std::isinf(value) && !allow_infinite)) {
    return fail(ErrorCode::kNonFinite, std::string(file), line, w.column,
                fmt::format("{} is not finite: {}", what, quote(w.text)));
  }
  return value;
}

/// True when the word is a non-negative decimal integer (digits only).
inline bool is_integer_word(std::string_view text) noexcept {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace keypose::asf_detail
