// Bad BVH input (issue 2 point 4): every case gives an ErrorCode and the exact 1-based line and
// column, never a crash, a hang or a silent guess. Plus the CLI form of such an error.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <new>
#include <random>
#include <string>

#include "io/io_support.h"
#include "keypose/bvh.h"
#include "test_support.h"

// Largest single allocation while tracking is on: proves that `Frames: 99999999999` is refused
// before anything is allocated for the claim. Test-only global state.
namespace {
std::atomic<bool> g_track{false};
std::atomic<std::size_t> g_largest{0};

void* tracked_alloc(std::size_t n) {
  if (g_track.load(std::memory_order_relaxed)) {
    std::size_t prev = g_largest.load(std::memory_order_relaxed);
    while (n > prev && !g_largest.compare_exchange_weak(prev, n)) {}
  }
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return tracked_alloc(n); }
void* operator new[](std::size_t n) { return tracked_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace keypose {
namespace {

using test::edit_bvh;
using test::kTwoJointBvh;

struct Expect {
  ErrorCode code;
  std::uint32_t line;
  std::uint32_t column;
};

void expect_error(const std::string& text, Expect e, const BvhReadOptions& options = {}) {
  auto m = parse_bvh(text, "bad.bvh", options);
  ASSERT_FALSE(m) << "parsed although it should not";
  EXPECT_EQ(error_code_name(m.error().code), std::string(error_code_name(e.code)))
      << m.error().located_message();
  EXPECT_EQ(m.error().line, e.line) << m.error().located_message();
  EXPECT_EQ(m.error().column, e.column) << m.error().located_message();
  EXPECT_EQ(m.error().file, "bad.bvh");
  EXPECT_FALSE(m.error().message.empty());
  EXPECT_LT(m.error().message.size(), 300u) << "messages quote at most a short excerpt";
}

TEST(BvhErrors, TheFixtureItselfIsGood) { ASSERT_TRUE(parse_bvh(kTwoJointBvh, "good.bvh")); }

TEST(BvhErrors, EmptyFile) {
  expect_error("", {ErrorCode::kEmpty, 1, 1});
  expect_error(" \r\n\t\n", {ErrorCode::kEmpty, 1, 1});
}

TEST(BvhErrors, MissingHierarchy) {
  expect_error(kTwoJointBvh.substr(10), {ErrorCode::kSyntax, 1, 1});  // starts at "ROOT Hips"
  expect_error("\n\n  MOTION\nFrames: 0\n", {ErrorCode::kSyntax, 3, 3});
}

TEST(BvhErrors, MissingMotion) {
  const std::string hierarchy_only = kTwoJointBvh.substr(0, kTwoJointBvh.find("MOTION"));
  expect_error(hierarchy_only, {ErrorCode::kSyntax, 16, 1});            // end of file
  expect_error(edit_bvh("MOTION\n", ""), {ErrorCode::kSyntax, 16, 1});  // "Frames:" instead of MOTION
  expect_error("HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n", {ErrorCode::kSyntax, 2, 7});
}

TEST(BvhErrors, UnbalancedBracesMissingClose) {
  // The '}' closing Head is gone: the '{' of ROOT Hips (line 2) is never closed.
  expect_error(edit_bvh("\t}\n}\n", "}\n"), {ErrorCode::kUnbalanced, 2, 1});
  // The End Site's '}' is gone at the end of input: reported at "End" (line 10, column 3).
  expect_error(kTwoJointBvh.substr(0, kTwoJointBvh.find("\t\t}\n")), {ErrorCode::kUnbalanced, 10, 3});
  // A '{' missing after JOINT: reported where the '{' should be.
  expect_error(edit_bvh("\tJOINT Head\n\t{\n", "\tJOINT Head\n"), {ErrorCode::kSyntax, 7, 3});
}

TEST(BvhErrors, UnbalancedBracesExtraClose) {
  expect_error(edit_bvh("}\nMOTION", "}\n}\nMOTION"), {ErrorCode::kUnbalanced, 16, 1});
}

TEST(BvhErrors, UnbalancedBracesExtraOpen) {
  expect_error(edit_bvh("\t\tOFFSET 0 12 0\n", "\t\tOFFSET 0 12 0\n\t\t{\n"), {ErrorCode::kUnbalanced, 9, 3});
}

TEST(BvhErrors, ChannelsCountLargerThanTheNames) {
  // CHANNELS 3 with two names: the next word is "End", reported at the CHANNELS keyword.
  expect_error(edit_bvh("CHANNELS 3 Zrotation Yrotation Xrotation", "CHANNELS 3 Zrotation Yrotation"),
               {ErrorCode::kChannelCount, 9, 3});
}

TEST(BvhErrors, ChannelsCountSmallerThanTheNames) {
  // CHANNELS 2 with three names: the surplus name (column 34) is the error.
  expect_error(edit_bvh("CHANNELS 3 Zrotation", "CHANNELS 2 Zrotation"), {ErrorCode::kChannelCount, 9, 34});
}

TEST(BvhErrors, ChannelsCountOutOfRange) {
  expect_error(edit_bvh("CHANNELS 3 Zrotation", "CHANNELS 7 Zrotation"), {ErrorCode::kChannelCount, 9, 3});
  expect_error(edit_bvh("CHANNELS 3 Zrotation", "CHANNELS -1 Zrotation"), {ErrorCode::kChannelCount, 9, 3});
  expect_error(edit_bvh("CHANNELS 3 Zrotation", "CHANNELS three Zrotation"), {ErrorCode::kBadNumber, 9, 12});
}

TEST(BvhErrors, UnknownChannelName) {
  expect_error(edit_bvh("Yrotation Xrotation\n\t\tEnd", "Wrotation Xrotation\n\t\tEnd"),
               {ErrorCode::kUnknownChannel, 9, 24});
  expect_error(edit_bvh("Xposition", "Xpos"), {ErrorCode::kUnknownChannel, 5, 13});
}

TEST(BvhErrors, DuplicateChannel) {
  expect_error(edit_bvh("Zrotation Yrotation Xrotation\n\t\tEnd", "Zrotation Zrotation Xrotation\n\t\tEnd"),
               {ErrorCode::kSyntax, 9, 24});
}

TEST(BvhErrors, WordWhereANumberBelongs) {
  expect_error(edit_bvh("OFFSET 0 12 0", "OFFSET 0 twelve 0"), {ErrorCode::kBadNumber, 8, 12});
  expect_error(edit_bvh("-1 -2 -3 -4", "-1 -2 Xrotation -4"), {ErrorCode::kBadNumber, 20, 7});
  expect_error(edit_bvh("Frames: 2", "Frames: two"), {ErrorCode::kBadNumber, 17, 9});
  expect_error(edit_bvh("Frame Time: 0.0083333", "Frame Time: fast"), {ErrorCode::kBadNumber, 18, 13});
  // An OFFSET with two values: the third "value" is the next keyword.
  expect_error(edit_bvh("OFFSET 0 12 0", "OFFSET 0 12"), {ErrorCode::kBadNumber, 9, 3});
}

TEST(BvhErrors, MalformedNumber) {
  expect_error(edit_bvh("4 5 6 7", "4 0.0-7.5 6 7"), {ErrorCode::kBadNumber, 19, 9});
  expect_error(edit_bvh("4 5 6 7", "4 5 1.2.3 7"), {ErrorCode::kBadNumber, 19, 11});
  expect_error(edit_bvh("4 5 6 7", "4 5 +-6 7"), {ErrorCode::kBadNumber, 19, 11});
  expect_error(edit_bvh("4 5 6 7", "4 5 6, 7"), {ErrorCode::kBadNumber, 19, 11});
  expect_error(edit_bvh("4 5 6 7", "4 5 - 7"), {ErrorCode::kBadNumber, 19, 11});
  expect_error(edit_bvh("OFFSET 0 12 0", "OFFSET 0 12cm 0"), {ErrorCode::kBadNumber, 8, 12});
  expect_error(edit_bvh("Frames: 2", "Frames: 2.5"), {ErrorCode::kBadNumber, 17, 9});
  expect_error(edit_bvh("4 5 6 7", "4 5 1e999 7"), {ErrorCode::kBadNumber, 19, 11});  // out of range
}

TEST(BvhErrors, FewerValuesThanFramesTimesChannels) {
  // One value missing: the file ends (line 21, column 1, after the last newline).
  expect_error(edit_bvh(" -9\n", "\n"), {ErrorCode::kFrameCount, 21, 1});
  // Frames: 3 for two frames, with room for the third in the white space: found at the end.
  expect_error(edit_bvh("Frames: 2", "Frames: 3") + std::string(40, ' '), {ErrorCode::kFrameCount, 21, 41});
  // Frames: 3 for two frames, and too few bytes left for 27 values (each takes at least one
  // digit and one separator): refused at the claim before anything is read.
  expect_error(edit_bvh("Frames: 2", "Frames: 3"), {ErrorCode::kFrameCount, 17, 9});
}

TEST(BvhErrors, MoreValuesPartialSurplus) {
  // One value more than 2 x 9: an error at the surplus value, whatever the surplus policy.
  expect_error(edit_bvh("-8 -9\n", "-8 -9 10\n"), {ErrorCode::kFrameCount, 20, 28});
  BvhReadOptions strict;
  strict.allow_surplus_frames = false;
  expect_error(edit_bvh("-8 -9\n", "-8 -9 10\n"), {ErrorCode::kFrameCount, 20, 28}, strict);
  // Ten surplus values: one whole frame and one more.
  expect_error(kTwoJointBvh + "1 2 3 4 5 6 7 8 9 10\n", {ErrorCode::kFrameCount, 21, 1});
}

TEST(BvhErrors, MoreValuesWholeSurplusFrames) {
  const std::string text = edit_bvh("Frames: 2", "Frames: 1");
  BvhReadOptions strict;
  strict.allow_surplus_frames = false;
  expect_error(text, {ErrorCode::kFrameCount, 20, 1}, strict);
  expect_error(kTwoJointBvh + "1 2 3 4 5 6 7 8 9\n1 2 3 4 5 6 7 8 9\n", {ErrorCode::kFrameCount, 21, 1},
               strict);
  // Allowed (the default): read, with one located warning, and the declared frames only.
  auto m = parse_bvh(text, "surplus.bvh");
  ASSERT_TRUE(m) << m.error().located_message();
  EXPECT_EQ(m->frames, 1u);
  EXPECT_EQ(m->values.size(), 9u);
  ASSERT_EQ(m->warnings.size(), 1u);
  EXPECT_EQ(m->warnings[0].code, ErrorCode::kFrameCount);
  EXPECT_EQ(m->warnings[0].line, 20u);
  EXPECT_EQ(m->warnings[0].column, 1u);
  // A word among the surplus values is still a bad number.
  expect_error(text + "oops\n", {ErrorCode::kBadNumber, 21, 1});
}

TEST(BvhErrors, HugeFrameCountFailsFastWithoutAllocating) {
  const std::string text = edit_bvh("Frames: 2", "Frames: 99999999999");
  g_largest = 0;
  g_track = true;
  auto m = parse_bvh(text, "huge.bvh");
  g_track = false;
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kFrameCount);
  EXPECT_EQ(m.error().line, 17u);
  EXPECT_EQ(m.error().column, 9u);
  EXPECT_LT(g_largest.load(), std::size_t{4096}) << "allocated for the claimed frames";
  // Beyond long long: a number out of range, at the same place.
  expect_error(edit_bvh("Frames: 2", "Frames: 99999999999999999999999"), {ErrorCode::kBadNumber, 17, 9});
  expect_error(edit_bvh("Frames: 2", "Frames: -2"), {ErrorCode::kFrameCount, 17, 9});
}

TEST(BvhErrors, NanAndInfinity) {
  for (const char* word : {"nan", "NaN", "-nan", "inf", "-inf", "Infinity", "+inf"}) {
    SCOPED_TRACE(word);
    expect_error(edit_bvh("4 5 6 7", std::string("4 ") + word + " 6 7"), {ErrorCode::kNonFinite, 19, 9});
  }
  expect_error(edit_bvh("OFFSET 0 12 0", "OFFSET 0 nan 0"), {ErrorCode::kNonFinite, 8, 12});
  expect_error(edit_bvh("Frame Time: 0.0083333", "Frame Time: inf"), {ErrorCode::kNonFinite, 18, 13});
  expect_error(edit_bvh("Frame Time: 0.0083333", "Frame Time: 0"), {ErrorCode::kBadNumber, 18, 13});
}

TEST(BvhErrors, DeepNestingIsALimitNotAStackOverflow) {
  // ROOT on line 2, then JOINT k on line 2 + 2k: with the default depth limit 1024, JOINT 1024
  // (which would be the 1025th open body) is refused.
  std::string text = "HIERARCHY\nROOT j\n{\n";
  for (int i = 0; i < 100000; ++i) text += "JOINT j" + std::to_string(i) + "\n{\n";  // names of their own
  auto m = parse_bvh(text, "deep.bvh");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kLimit);
  EXPECT_EQ(m.error().line, 2u + 2u * 1024u);
  EXPECT_EQ(m.error().column, 1u);
  // The limit is an option; an End Site counts as a level too.
  BvhReadOptions shallow;
  shallow.max_depth = 2;
  expect_error(kTwoJointBvh, {ErrorCode::kLimit, 10, 3}, shallow);
  shallow.max_depth = 1;
  expect_error(kTwoJointBvh, {ErrorCode::kLimit, 6, 2}, shallow);
}

TEST(BvhErrors, DeepNestingOfBareBraces) {
  std::string text = "HIERARCHY\nROOT j\n{\n";
  text += std::string(100000, '{');
  expect_error(text, {ErrorCode::kUnbalanced, 4, 1});
}

TEST(BvhErrors, BinaryGarbage) {
  std::mt19937 rng(12345);
  std::string garbage(64 * 1024, '\0');
  for (char& c : garbage) c = static_cast<char>(rng() & 0xffu);
  garbage[0] = '\0';
  expect_error(garbage, {ErrorCode::kSyntax, 1, 1});
  auto m = parse_bvh(garbage, "bad.bvh");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("\\x00"), std::string::npos) << m.error().message;
  // A NUL byte among the values.
  expect_error(edit_bvh("4 5 6 7", std::string("4 5 \0 7", 7)), {ErrorCode::kBadNumber, 19, 11});
  // Garbage after a valid header: the first word after HIERARCHY.
  expect_error("HIERARCHY\n" + garbage, {ErrorCode::kSyntax, 2, 1});
}

TEST(BvhErrors, RandomGarbageNeverCrashes) {
  // Random bytes spliced into a good file at random places: every outcome is either a motion
  // or an error whose position lies inside the text.
  std::mt19937 rng(7);
  for (int round = 0; round < 500; ++round) {
    std::string text = kTwoJointBvh;
    const std::size_t at = rng() % text.size();
    const std::size_t n = 1 + rng() % 8;
    for (std::size_t i = 0; i < n; ++i)
      text[std::min(text.size() - 1, at + i)] = static_cast<char>(rng() & 0xffu);
    auto m = parse_bvh(text, "random.bvh");
    if (m) continue;
    EXPECT_GE(m.error().line, 1u);
    EXPECT_LE(m.error().line, 29u);  // up to 8 new line breaks
    EXPECT_GE(m.error().column, 1u);
  }
}

TEST(BvhErrors, A100MegabyteLineOfDigitsFailsQuickly) {
  // One 100 MB "number": out of range, reported at its start, with a short message.
  std::string text = edit_bvh("1 2 3 4 5 6 7 8 9\n-1 -2 -3 -4 -5 -6 -7 -8 -9\n", "");
  text.reserve(text.size() + (100u << 20));
  text.append(100u << 20, '7');
  expect_error(text, {ErrorCode::kBadNumber, 19, 1});
}

TEST(BvhErrors, A100MegabyteSingleLineFileFailsQuickly) {
  // The whole file on one line, 100 MB of "0.5 " after one declared frame of one channel: the
  // second value is a partial surplus (1 channel: every surplus is whole, so use strict mode).
  std::string text =
      "HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 1 Xrotation } MOTION Frames: 1 Frame Time: 0.01 ";
  const std::uint32_t second_value = static_cast<std::uint32_t>(text.size() + 5);
  text.reserve(text.size() + (100u << 20));
  while (text.size() < (100u << 20)) text += "0.5 ";
  BvhReadOptions strict;
  strict.allow_surplus_frames = false;
  expect_error(text, {ErrorCode::kFrameCount, 1, second_value}, strict);
  // Allowed surplus: 26 million whole frames are ignored, and a word at the very end is found.
  text += "x";
  expect_error(text, {ErrorCode::kBadNumber, 1, static_cast<std::uint32_t>(text.size())});
}

TEST(BvhErrors, A100MegabyteJointNameIsRefusedQuickly) {
  std::string text = "HIERARCHY\nROOT ";
  text.reserve(text.size() + (100u << 20) + 1);
  text.append(100u << 20, 'n');
  text += "\n";
  expect_error(text, {ErrorCode::kLimit, 2, 6});  // longer than BvhReadOptions::max_name_bytes
}

TEST(BvhErrors, FileLargerThanTheLimit) {
  BvhReadOptions small;
  small.max_file_bytes = 100;
  const auto dir = test::scratch_dir("bvh_errors_limit");
  const auto path = dir / "big.bvh";
  std::ofstream(path, std::ios::binary) << kTwoJointBvh;
  auto m = read_bvh(path, small);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kLimit);
  EXPECT_EQ(m.error().line, 0u);
  auto missing = read_bvh(dir / "missing.bvh");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
}

}  // namespace
}  // namespace keypose
