// Bad ASF and AMC input: every rejection has a code, the file, a 1-based line and column, and a
// message; nothing crashes, also on every prefix of the real files.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "io/io_support.h"
#include "keypose/asf_amc.h"
#include "keypose/io.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kTwoBoneAsf;
using test::replaced;

AsfSkeleton skeleton() {
  auto s = parse_asf(kTwoBoneAsf, "s.asf");
  EXPECT_TRUE(s) << s.error().located_message();
  return s ? *s : AsfSkeleton{};
}

struct Expect {
  ErrorCode code;
  std::uint32_t line;
  std::uint32_t column;
  const char* message_part;
};

void expect_error(const Result<AsfSkeleton>& r, const Expect& e) {
  ASSERT_FALSE(r) << "accepted";
  EXPECT_EQ(error_code_name(r.error().code), std::string(error_code_name(e.code)))
      << r.error().located_message();
  EXPECT_EQ(r.error().file, "s.asf");
  EXPECT_EQ(r.error().line, e.line) << r.error().located_message();
  EXPECT_EQ(r.error().column, e.column) << r.error().located_message();
  EXPECT_NE(r.error().message.find(e.message_part), std::string::npos) << r.error().message;
}

void expect_error(const Result<AmcMotion>& r, const Expect& e) {
  ASSERT_FALSE(r) << "accepted";
  EXPECT_EQ(error_code_name(r.error().code), std::string(error_code_name(e.code)))
      << r.error().located_message();
  EXPECT_EQ(r.error().file, "m.amc");
  EXPECT_EQ(r.error().line, e.line) << r.error().located_message();
  EXPECT_EQ(r.error().column, e.column) << r.error().located_message();
  EXPECT_NE(r.error().message.find(e.message_part), std::string::npos) << r.error().message;
}

Result<AsfSkeleton> asf(const std::string& text, const AsfReadOptions& o = {}) {
  return parse_asf(text, "s.asf", o);
}
Result<AmcMotion> amc(const std::string& text, const AmcReadOptions& o = {}) {
  static const AsfSkeleton s = skeleton();
  return parse_amc(text, "m.amc", s, o);
}

constexpr const char* kGoodFrame = "root 0 0 0 0 0 0\na 1 2 3\nb 4\n";

TEST(AsfErrors, TheFixtureIsValid) {
  EXPECT_TRUE(asf(kTwoBoneAsf));
  auto m = amc(std::string("1\n") + kGoodFrame);
  ASSERT_TRUE(m) << m.error().located_message();
  EXPECT_EQ(m->frames, 1u);
}

TEST(AsfErrors, Empty) {
  expect_error(asf(""), {ErrorCode::kEmpty, 1, 1, "empty"});
  expect_error(asf("  \n# only a comment\r\n\n"), {ErrorCode::kEmpty, 1, 1, "empty"});
}

TEST(AsfErrors, MissingBonedata) {
  expect_error(asf(":units\n  angle deg\n:hierarchy\n begin\n end\n"),
               {ErrorCode::kSyntax, 5, 5, ":bonedata"});
}

TEST(AsfErrors, TextBeforeAnySection) {
  expect_error(asf("hello\n:bonedata\n"), {ErrorCode::kSyntax, 1, 1, "section"});
}

TEST(AsfErrors, BadNumberAndNonFinite) {
  expect_error(asf(replaced(kTwoBoneAsf, "length 2", "length 2x")),
               {ErrorCode::kBadNumber, 14, 12, "malformed number"});
  expect_error(asf(replaced(kTwoBoneAsf, "length 2", "length two")),
               {ErrorCode::kBadNumber, 14, 12, "expected"});
  expect_error(asf(replaced(kTwoBoneAsf, "direction 1 0 0", "direction 1 nan 0")),
               {ErrorCode::kNonFinite, 13, 17, "not finite"});
  expect_error(asf(replaced(kTwoBoneAsf, "direction 1 0 0", "direction 1 inf 0")),
               {ErrorCode::kNonFinite, 13, 17, "not finite"});
  expect_error(asf(replaced(kTwoBoneAsf, "direction 1 0 0", "direction 1 1e999 0")),
               {ErrorCode::kBadNumber, 13, 17, "out of range"});
  expect_error(asf(replaced(kTwoBoneAsf, "    dof rz\n", "    dof rz\n    limits (nan 1)\n")),
               {ErrorCode::kNonFinite, 17, 13, "not finite"});
  expect_error(asf(replaced(kTwoBoneAsf, "direction 1 0 0", "direction 1 0")),
               {ErrorCode::kSyntax, 13, 18, "needs 3 numbers"});
  expect_error(asf(replaced(kTwoBoneAsf, "length 2", "length -2")),
               {ErrorCode::kBadNumber, 14, 12, "negative"});
}

TEST(AsfErrors, UnknownDof) {
  expect_error(asf(replaced(kTwoBoneAsf, "dof rx ry rz", "dof rx rq rz")),
               {ErrorCode::kUnknownChannel, 9, 12, "unknown dof"});
  expect_error(asf(replaced(kTwoBoneAsf, "dof rx ry rz", "dof rx tx")),
               {ErrorCode::kUnknownChannel, 9, 12, "not supported"});
  expect_error(asf(replaced(kTwoBoneAsf, "dof rx ry rz", "dof rx ry rx")),
               {ErrorCode::kSyntax, 9, 15, "twice"});
}

TEST(AsfErrors, UnknownRootChannelAndAxisOrder) {
  const std::string root = std::string(":root\n  order TX TY TW\n") + kTwoBoneAsf;
  expect_error(asf(root), {ErrorCode::kUnknownChannel, 2, 15, "TW"});
  expect_error(asf(replaced(kTwoBoneAsf, "axis 0 0 0 XYZ", "axis 0 0 0 XXZ")),
               {ErrorCode::kSyntax, 8, 16, "axis order"});
  expect_error(asf(replaced(kTwoBoneAsf, "axis 0 0 0 XYZ", "axis 0 0 0")),
               {ErrorCode::kSyntax, 8, 15, "axis needs"});
}

TEST(AsfErrors, UnbalancedBeginEnd) {
  // begin without end, before the next section
  expect_error(asf(replaced(kTwoBoneAsf, "    dof rz\n  end\n", "    dof rz\n")),
               {ErrorCode::kUnbalanced, 11, 3, "no end"});
  // begin without end at the end of the file
  expect_error(asf(":bonedata\n begin\n  name a\n"), {ErrorCode::kUnbalanced, 2, 2, "no end"});
  // end without begin
  expect_error(asf(replaced(kTwoBoneAsf, "  begin\n    name b", "  end\n  begin\n    name b")),
               {ErrorCode::kUnbalanced, 11, 3, "end without begin"});
  // begin inside a bone
  expect_error(asf(replaced(kTwoBoneAsf, "  end\n  begin\n    name b", "  begin\n    name b")),
               {ErrorCode::kUnbalanced, 10, 3, "begin inside"});
  // hierarchy begin without end
  expect_error(asf(replaced(kTwoBoneAsf, "    a b\n  end\n", "    a b\n")),
               {ErrorCode::kUnbalanced, 19, 3, "no end"});
}

TEST(AsfErrors, LimitsThatDoNotMatchTheDof) {
  expect_error(
      asf(replaced(kTwoBoneAsf, "    dof rz\n", "    dof rz\n    limits (-1 1)\n           (-2 2)\n")),
      {ErrorCode::kSyntax, 18, 12, "more limits"});
  expect_error(asf(replaced(kTwoBoneAsf, "    dof rx ry rz\n", "    dof rx ry rz\n    limits (-1 1)\n")),
               {ErrorCode::kSyntax, 11, 3, "3 dof but 1 limits"});
  expect_error(asf(replaced(kTwoBoneAsf, "    dof rz\n", "    limits (-1 1)\n    dof rz\n")),
               {ErrorCode::kSyntax, 16, 5, "limits without a dof"});
  expect_error(asf(replaced(kTwoBoneAsf, "    dof rz\n", "    dof rz\n    limits (-1 1\n")),
               {ErrorCode::kSyntax, 17, 17, "(lower upper)"});
}

TEST(AsfErrors, BoneFieldsMissingOrTwice) {
  expect_error(asf(replaced(kTwoBoneAsf, "    name b\n", "")), {ErrorCode::kSyntax, 11, 3, "without a name"});
  expect_error(asf(replaced(kTwoBoneAsf, "    length 2\n", "")), {ErrorCode::kSyntax, 16, 3, "no length"});
  expect_error(asf(replaced(kTwoBoneAsf, "    direction 1 0 0\n", "")),
               {ErrorCode::kSyntax, 16, 3, "no direction"});
  expect_error(asf(replaced(kTwoBoneAsf, "    name b\n", "    name a\n")),
               {ErrorCode::kSyntax, 12, 10, "defined twice"});
  expect_error(asf(replaced(kTwoBoneAsf, "    name b\n", "    name root\n")),
               {ErrorCode::kSyntax, 12, 10, "named root"});
}

TEST(AsfErrors, HierarchyReferencingAnUnknownBone) {
  expect_error(asf(replaced(kTwoBoneAsf, "    a b\n", "    a b c\n")),
               {ErrorCode::kSyntax, 21, 9, "unknown bone \"c\""});
  expect_error(asf(replaced(kTwoBoneAsf, "    root a\n", "    ro0t a\n")),
               {ErrorCode::kSyntax, 20, 5, "unknown bone"});
}

TEST(AsfErrors, CyclesAndSecondParentsInTheHierarchy) {
  // a and b point at each other and nothing reaches them from the root
  expect_error(asf(replaced(kTwoBoneAsf, "    root a\n    a b\n", "    a b\n    b a\n")),
               {ErrorCode::kSyntax, 21, 7, "cycle in :hierarchy: a -> b -> a"});
  expect_error(asf(replaced(kTwoBoneAsf, "    a b\n", "    b b\n")),
               {ErrorCode::kSyntax, 21, 7, "its own parent"});
  expect_error(asf(replaced(kTwoBoneAsf, "    a b\n", "    a b\n    root b\n")),
               {ErrorCode::kSyntax, 22, 10, "already has a parent"});
  expect_error(asf(replaced(kTwoBoneAsf, "    a b\n", "    a root\n")),
               {ErrorCode::kSyntax, 21, 7, "root cannot be a child"});
  expect_error(asf(replaced(kTwoBoneAsf, "    a b\n", "")), {ErrorCode::kSyntax, 11, 1, "not in :hierarchy"});
  expect_error(asf(replaced(kTwoBoneAsf, ":hierarchy\n  begin\n    root a\n    a b\n  end\n", "")),
               {ErrorCode::kSyntax, 17, 6, "no :hierarchy"});
}

TEST(AsfErrors, HugeCounts) {
  // More bones than the limit; the default limit holds against a file of 5000 bones.
  std::string many = ":bonedata\n";
  for (int i = 0; i < 5000; ++i)
    many += fmt::format("begin\nname b{}\ndirection 0 1 0\nlength 1\naxis 0 0 0 XYZ\nend\n", i);
  AsfReadOptions small;
  small.max_bones = 1;
  expect_error(asf(kTwoBoneAsf, small), {ErrorCode::kLimit, 11, 3, "limit of 1"});
  expect_error(asf(many), {ErrorCode::kLimit, 2 + 4096 * 6, 1, "limit of 4096"});
}

// ---- AMC ----

TEST(AmcErrors, Empty) {
  expect_error(amc(""), {ErrorCode::kEmpty, 1, 1, "empty"});
  expect_error(amc("# comment only\n\n"), {ErrorCode::kEmpty, 1, 1, "empty"});
  expect_error(amc(":FULLY-SPECIFIED\n:DEGREES\n"), {ErrorCode::kFrameCount, 2, 9, "no frames"});
}

TEST(AmcErrors, UnknownBone) {
  expect_error(amc("1\nroot 0 0 0 0 0 0\nlfemur 1 2 3\n"),
               {ErrorCode::kMismatch, 3, 1, "not in the skeleton"});
}

TEST(AmcErrors, WrongValueCount) {
  expect_error(amc("1\nroot 0 0 0 0 0 0\na 1 2\nb 4\n"),
               {ErrorCode::kChannelCount, 3, 1, "3 dof in the skeleton but 2 values"});
  expect_error(amc("1\nroot 0 0 0 0 0 0\na 1 2 3\nb 4 5\n"),
               {ErrorCode::kChannelCount, 4, 5, "1 dof in the skeleton but 2"});
  expect_error(amc("1\nroot 0 0 0 0 0\n"), {ErrorCode::kChannelCount, 2, 1, "6 dof"});
}

TEST(AmcErrors, BadNumberAndNonFinite) {
  expect_error(amc("1\nroot 0 0 0 0 0 0\na 1 2,5 3\nb 4\n"), {ErrorCode::kBadNumber, 3, 5, "malformed"});
  expect_error(amc("1\nroot 0 0 0 0 0 0\na 1 x 3\nb 4\n"), {ErrorCode::kBadNumber, 3, 5, "expected"});
  expect_error(amc("1\nroot 0 0 0 0 0 0\na 1 nan 3\nb 4\n"), {ErrorCode::kNonFinite, 3, 5, "not finite"});
  expect_error(amc("1\nroot 0 0 0 0 0 0\na 1 -inf 3\nb 4\n"), {ErrorCode::kNonFinite, 3, 5, "not finite"});
  expect_error(amc("1\nroot 0 0 0 0 0 0\na 1 2 3\nb 1e400\n"), {ErrorCode::kBadNumber, 4, 3, "out of range"});
  expect_error(amc("x1\n"), {ErrorCode::kBadNumber, 1, 1, "frame number"});
}

TEST(AmcErrors, FrameNumbersOutOfSequence) {
  const std::string f = kGoodFrame;
  expect_error(amc("1\n" + f + "3\n" + f), {ErrorCode::kFrameCount, 5, 1, "out of sequence: expected 2"});
  expect_error(amc("2\n" + f + "2\n" + f), {ErrorCode::kFrameCount, 5, 1, "expected 3"});
  expect_error(amc("5\n" + f + "4\n" + f), {ErrorCode::kFrameCount, 5, 1, "expected 6"});
}

TEST(AmcErrors, MissingOrRepeatedBoneInAFrame) {
  expect_error(amc("1\nroot 0 0 0 0 0 0\na 1 2 3\n2\n" + std::string(kGoodFrame)),
               {ErrorCode::kFrameCount, 1, 1, "frame 1 has no line for bone \"b\""});
  expect_error(amc(std::string("1\n") + kGoodFrame + "a 1 2 3\n"), {ErrorCode::kSyntax, 5, 1, "twice"});
  expect_error(amc("root 0 0 0 0 0 0\n"), {ErrorCode::kSyntax, 1, 1, "before bone values"});
}

TEST(AmcErrors, HugeCounts) {
  // A frame number beyond 64 bits or beyond the signed 64 bits of a BVH frame count, a huge first
  // frame number within them (fine: nothing is allocated by it), and more frames than the limit.
  expect_error(amc("123456789012345678901234567890\n"), {ErrorCode::kBadNumber, 1, 1, "out of range"});
  expect_error(amc(std::string("18446744073709551000\n") + kGoodFrame),
               {ErrorCode::kBadNumber, 1, 1, "out of range"});
  auto big = amc(std::string("9223372036854775000\n") + kGoodFrame);
  ASSERT_TRUE(big) << big.error().located_message();
  EXPECT_EQ(big->first_frame, 9223372036854775000u);
  AmcReadOptions o;
  o.max_frames = 2;
  const std::string f = kGoodFrame;
  expect_error(amc("1\n" + f + "2\n" + f + "3\n" + f, o), {ErrorCode::kLimit, 9, 1, "limit of 2"});
}

TEST(AsfAmcErrors, FilesThatCannotBeRead) {
  auto s = read_asf("/nonexistent/x.asf");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kIo);
  auto m = read_amc("/nonexistent/x.amc", skeleton());
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kIo);
}

// Every prefix of the real files (cut every 97 bytes, so mid-word and mid-line) gives a result or
// a located error, never a crash.
TEST(AsfAmcErrors, EveryPrefixOfTheRealFilesIsHandled) {
  KEYPOSE_REQUIRE_DATA(dir);
  auto asf_text = read_file(dir / "cmu-asf/35.asf");
  auto amc_text = read_file(dir / "cmu-asf/35_01.amc");
  ASSERT_TRUE(asf_text && amc_text);
  auto full = parse_asf(*asf_text, "35.asf");
  ASSERT_TRUE(full) << full.error().located_message();
  std::size_t rejected = 0;
  for (std::size_t n = 0; n < asf_text->size(); n += 97) {
    auto r = parse_asf(std::string_view(*asf_text).substr(0, n), "35.asf");
    if (!r) {
      ++rejected;
      EXPECT_FALSE(r.error().message.empty());
      EXPECT_GE(r.error().line, 1u);
    }
  }
  EXPECT_GT(rejected, 10u);
  for (std::size_t n = 0; n < 20000; n += 97) {
    auto r = parse_amc(std::string_view(*amc_text).substr(0, n), "35_01.amc", *full);
    if (!r) {
      EXPECT_GE(r.error().line, 1u);
      EXPECT_GE(r.error().column, 1u);
    }
  }
}

}  // namespace
}  // namespace keypose
