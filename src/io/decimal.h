#pragma once
// The common case of a motion file's numbers, parsed without std::from_chars: an optional '-',
// at most 15 digits with an optional '.', no exponent ("-12.345678", "0.000000", "7").
//
// Such a number is m / 10^f with m < 10^15 < 2^53 and f <= 15, both exact doubles, and IEEE
// division rounds their quotient correctly: the double nearest the decimal, the same bits as
// from_chars gives (Clinger's fast path). Anything else (more digits, an exponent, "inf", a
// '+') is not taken and the caller falls back to from_chars, which also reports its errors.

#include <array>
#include <cstddef>
#include <cstdint>

namespace keypose::io {

/// Parses the fast-path number at [p, end); on success stores it in value and returns the end of
/// the digits, else returns nullptr (value untouched). Never reads beyond end.
inline const char* parse_short_decimal(const char* p, const char* end, double& value) noexcept {
  static constexpr std::array<double, 16> kPow10 = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                                    1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
  constexpr std::ptrdiff_t kMaxDigits = 15;
  const auto digit = [](char c) noexcept { return static_cast<unsigned>(c - '0'); };  // < 10: a digit
  const char* q = p;
  const bool negative = q != end && *q == '-';
  if (negative) ++q;
  // Two tight loops (the digits before and after the '.') with no per-byte bookkeeping: the
  // counts come from the pointers afterwards. A run of more than 15 digits wraps the mantissa
  // around, harmlessly: it is refused below.
  std::uint64_t mantissa = 0;
  const char* whole_start = q;
  for (; q != end && digit(*q) < 10; ++q) mantissa = mantissa * 10 + digit(*q);
  const std::ptrdiff_t whole_digits = q - whole_start;
  std::ptrdiff_t fraction_digits = 0;
  if (q != end && *q == '.') {
    const char* fraction_start = ++q;
    for (; q != end && digit(*q) < 10; ++q) mantissa = mantissa * 10 + digit(*q);
    fraction_digits = q - fraction_start;
  }
  const std::ptrdiff_t digits = whole_digits + fraction_digits;
  if (digits == 0 || digits > kMaxDigits) return nullptr;  // "", "-", ".", "-.", too long
  if (q != end && (*q == 'e' || *q == 'E')) return nullptr;
  const double magnitude = static_cast<double>(mantissa) / kPow10[static_cast<std::size_t>(fraction_digits)];
  value = negative ? -magnitude : magnitude;
  return q;
}

}  // namespace keypose::io
