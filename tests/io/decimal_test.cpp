// The reader's fast path for short decimals (src/io/decimal.h) gives the same bits as
// std::from_chars: on random decimals of every shape it takes, and on every value of every real
// BVH file (the whole motion section re-read with from_chars).
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cstdint>
#include <random>
#include <string>

#include "io/decimal.h"
#include "keypose/bvh.h"
#include "keypose/io.h"
#include "test_support.h"

namespace keypose {
namespace {

double from_chars_value(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  EXPECT_EQ(r.ec, std::errc{}) << s;
  EXPECT_EQ(r.ptr, s.data() + s.size()) << s;
  return v;
}

TEST(ShortDecimal, SameBitsAsFromCharsOnRandomDecimals) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> digit(0, 9);
  std::uniform_int_distribution<int> length(0, 15);
  std::size_t checked = 0;
  for (int i = 0; i < 300000; ++i) {
    const int int_digits = length(rng);
    const int frac_digits = std::uniform_int_distribution<int>(0, 15 - int_digits)(rng);
    if (int_digits + frac_digits == 0) continue;
    std::string s = (rng() & 1) ? "-" : "";
    for (int d = 0; d < int_digits; ++d) s += static_cast<char>('0' + digit(rng));
    if (frac_digits > 0 || (rng() & 3) == 0) s += '.';
    for (int d = 0; d < frac_digits; ++d) s += static_cast<char>('0' + digit(rng));
    double fast = 0;
    const char* end = io::parse_short_decimal(s.data(), s.data() + s.size(), fast);
    ASSERT_EQ(end, s.data() + s.size()) << s;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(fast), std::bit_cast<std::uint64_t>(from_chars_value(s))) << s;
    ++checked;
  }
  EXPECT_GT(checked, 250000u);
}

TEST(ShortDecimal, LeavesEverythingElseToFromChars) {
  double v = 42.0;
  for (const std::string s : {"", "-", ".", "-.", "+1", "1e5", "1.5E-3", "inf", "nan", "1234567890123456",
                              "0.0000000000000001", "x1"}) {
    EXPECT_EQ(io::parse_short_decimal(s.data(), s.data() + s.size(), v), nullptr) << s;
    EXPECT_EQ(v, 42.0) << s;
  }
  // It stops at the first byte that is not part of the number; the reader checks what follows.
  const std::string two = "1.5.25";
  EXPECT_EQ(io::parse_short_decimal(two.data(), two.data() + two.size(), v), two.data() + 3);
  EXPECT_EQ(v, 1.5);
  const std::string zero = "-0.000000";
  ASSERT_NE(io::parse_short_decimal(zero.data(), zero.data() + zero.size(), v), nullptr);
  EXPECT_TRUE(std::signbit(v));
}

// Every value of every BVH file in the data folder, against from_chars of the same token.
TEST(ShortDecimal, ReaderValuesEqualFromCharsOnEveryFile) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto rows = test::manifest_files(data, ".bvh");
  ASSERT_FALSE(rows.empty());
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto text = read_file(data / row.file);
    ASSERT_TRUE(text.has_value());
    auto motion = parse_bvh(*text, row.file);
    ASSERT_TRUE(motion.has_value()) << motion.error().located_message();
    // The values start on the line after "Frame Time:".
    const std::size_t ft = text->find("Frame Time:");
    ASSERT_NE(ft, std::string::npos);
    const char* p = text->data() + text->find('\n', ft) + 1;
    const char* end = text->data() + text->size();
    std::size_t i = 0;
    std::size_t mismatches = 0;
    while (i < motion->values.size()) {
      while (p != end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
      ASSERT_NE(p, end) << "file ends after " << i << " values";
      double v = 0;
      const auto r = std::from_chars(*p == '+' ? p + 1 : p, end, v);
      ASSERT_EQ(r.ec, std::errc{}) << "value " << i;
      if (std::bit_cast<std::uint64_t>(v) != std::bit_cast<std::uint64_t>(motion->values[i])) ++mismatches;
      p = r.ptr;
      ++i;
    }
    EXPECT_EQ(mismatches, 0u);
  }
}

}  // namespace
}  // namespace keypose
