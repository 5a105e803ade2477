// Robustness: every motion file in the data folder, cut short at many points and with random
// bytes changed, reads as a valid Motion or fails with a located Error (code, line >= 1,
// column >= 1, inside the text) — never a crash, a hang or an inconsistent Motion.
//
// The variants are derived in memory from the real files (nothing is written), with a fixed
// seed, so a failure names a reproducible variant ("02_01.bvh cut at 1234", "flip #7").

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/io.h"
#include "test_support.h"

namespace keypose {
namespace {

// Where the header ends: after the "Frame Time" line of a BVH, else the first 4 KiB. Cuts and
// flips are concentrated there, because that is where the structure is parsed.
std::size_t header_end(std::string_view text) {
  const std::size_t time = text.find("Frame Time");
  if (time == std::string_view::npos) return std::min<std::size_t>(text.size(), 4096);
  const std::size_t eol = text.find('\n', time);
  return eol == std::string_view::npos ? text.size() : eol + 1;
}

// Cut points: 30 spread over the header (0 and 1 included), and spread over the data: 50 for
// files up to 256 KiB, fewer for larger ones (down to 12), so that the bytes parsed per file stay
// bounded and the whole test takes a few seconds; plus the last byte (a missing final newline or
// digit).
std::vector<std::size_t> cut_points(std::size_t size, std::size_t header) {
  std::vector<std::size_t> cuts{0, 1};
  for (std::size_t i = 1; i <= 28; ++i) cuts.push_back(header * i / 29);
  const std::size_t data = size - header;
  const std::size_t spread =
      std::clamp<std::size_t>(50 * (std::size_t{256} << 10) / std::max<std::size_t>(size, 1), 12, 50);
  for (std::size_t i = 1; i <= spread; ++i) cuts.push_back(header + data * i / (spread + 1));
  if (size > 0) cuts.push_back(size - 1);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  while (!cuts.empty() && cuts.back() >= size) cuts.pop_back();
  return cuts;
}

// Bytes that change a parse the most: digits, signs, separators, braces, line ends, letters of
// keywords and exponents, NUL and high bytes.
constexpr std::string_view kInteresting = "0123456789.-+eE{}: \t\r\nXYZnaif\x00\xff";

// Variant k of a file: 1 to 4 bytes replaced, in the header for k < 10, anywhere after that.
std::string flipped(std::string_view text, std::size_t header, std::uint32_t seed, int k) {
  std::mt19937 rng(seed * 1000u + static_cast<std::uint32_t>(k));
  std::string out(text);
  const std::size_t range = k < 10 ? std::max<std::size_t>(header, 1) : out.size();
  const int count = 1 + static_cast<int>(rng() % 4);
  for (int i = 0; i < count && !out.empty(); ++i) {
    const std::size_t pos = rng() % std::min(range, out.size());
    const bool pick_interesting = rng() % 4 != 0;
    out[pos] = pick_interesting ? kInteresting[rng() % kInteresting.size()]
                                : static_cast<char>(static_cast<unsigned char>(rng() % 256));
  }
  return out;
}

std::size_t line_count(std::string_view text) {
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// Empty when e is a located error inside text; else what is wrong.
std::string check_error(const Error& e, std::string_view text) {
  if (e.message.empty()) return "error without a message";
  if (e.line < 1 || e.column < 1) return "error without a position: " + e.located_message();
  if (e.line > line_count(text) + 1) return "error line beyond the text: " + e.located_message();
  if (e.column > text.size() + 1) return "error column beyond the text: " + e.located_message();
  return {};
}

// Empty when r is a consistent Motion or a located error inside text; else what is wrong.
std::string check(const Result<Motion>& r, std::string_view text) {
  if (!r) return check_error(r.error(), text);
  const Motion& m = *r;
  if (m.skeleton.joints.empty()) return "motion without joints";
  std::size_t column = 0;
  for (std::size_t i = 0; i < m.skeleton.joints.size(); ++i) {
    const Joint& j = m.skeleton.joints[i];
    if (j.parent >= static_cast<int>(i) || j.parent < -1) return "parent not before child";
    if (!j.channels.empty() && j.first_channel != column) return "channel columns not contiguous";
    column += j.channels.size();
  }
  if (column != m.channels()) return "channel count inconsistent";
  if (m.values.size() != m.frames * m.channels()) return "values != frames x channels";
  if (!(m.frame_time > 0) || !std::isfinite(m.frame_time)) return "frame time not positive";
  for (double v : m.values) {
    if (!std::isfinite(v)) return "non-finite value";
  }
  return {};
}

// Runs every variant of one file through parse; returns the number of variants checked.
template <typename Parse, typename Check>
std::size_t check_variants(const std::string& name, std::string_view text, std::uint32_t seed, Parse parse,
                           Check verdict, int& failures) {
  std::size_t checked = 0;
  const std::size_t header = header_end(text);
  auto one = [&](std::string_view variant, const std::string& what) {
    ++checked;
    const std::string problem = verdict(parse(variant), variant);
    if (!problem.empty() && failures++ < 20) ADD_FAILURE() << name << " " << what << ": " << problem;
  };
  for (std::size_t cut : cut_points(text.size(), header)) {
    one(text.substr(0, cut), "cut at byte " + std::to_string(cut));
  }
  for (int k = 0; k < 20; ++k) {
    one(flipped(text, header, seed, k),
        "flip #" + std::to_string(k) + " (seed " + std::to_string(seed) + ")");
  }
  return checked;
}

TEST(Robustness, EveryBvhFileCutShortOrWithBytesChangedGivesAMotionOrALocatedError) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto rows = test::manifest_files(dir, ".bvh");
  ASSERT_GE(rows.size(), 40u);
  int failures = 0;
  std::size_t checked = 0;
  std::uint32_t seed = 1;
  for (const auto& row : rows) {
    auto text = read_file(dir / row.file);
    ASSERT_TRUE(text) << text.error().located_message();
    // The intact file must read: the variants are only meaningful against a good original.
    ASSERT_TRUE(parse_bvh(*text, row.file)) << row.file;
    checked += check_variants(
        row.file, *text, seed++, [&](std::string_view t) { return parse_bvh(t, row.file); },
        [](const Result<Motion>& r, std::string_view t) { return check(r, t); }, failures);
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GE(checked, rows.size() * 60);
}

// The ASF skeletons, cut and changed, read or fail located; every AMC, cut and changed, read against
// its intact skeleton, gives a located error or a motion that amc_to_motion maps consistently.
TEST(Robustness, EveryAsfAndAmcFileCutShortOrWithBytesChangedGivesAValueOrALocatedError) {
  KEYPOSE_REQUIRE_DATA(dir);
  const auto asfs = test::manifest_files(dir, ".asf");
  const auto amcs = test::manifest_files(dir, ".amc");
  ASSERT_GE(asfs.size(), 2u);
  ASSERT_GE(amcs.size(), 2u);
  int failures = 0;
  std::size_t checked = 0;
  std::uint32_t seed = 100;
  for (const auto& row : asfs) {
    auto text = read_file(dir / row.file);
    ASSERT_TRUE(text) << text.error().located_message();
    ASSERT_TRUE(parse_asf(*text, row.file)) << row.file;
    checked += check_variants(
        row.file, *text, seed++, [&](std::string_view t) { return parse_asf(t, row.file); },
        [](const Result<AsfSkeleton>& r, std::string_view t) {
          if (!r) return check_error(r.error(), t);
          for (std::size_t i = 0; i < r->bones.size(); ++i) {
            if (r->bones[i].parent >= static_cast<int>(i) || r->bones[i].parent < -1)
              return std::string("bone parent not before child");
          }
          return std::string();
        },
        failures);
  }
  for (const auto& row : amcs) {
    const auto candidates = asf_candidates_for(dir / row.file);
    ASSERT_FALSE(candidates.empty());
    auto skeleton = read_asf(candidates.front());
    ASSERT_TRUE(skeleton) << skeleton.error().located_message();
    auto text = read_file(dir / row.file);
    ASSERT_TRUE(text) << text.error().located_message();
    ASSERT_TRUE(parse_amc(*text, row.file, *skeleton)) << row.file;
    checked += check_variants(
        row.file, *text, seed++, [&](std::string_view t) { return parse_amc(t, row.file, *skeleton); },
        [&](const Result<AmcMotion>& r, std::string_view t) {
          if (!r) return check_error(r.error(), t);
          if (r->values.size() != r->frames * r->width) return std::string("AMC values != frames x width");
          auto m = amc_to_motion(*skeleton, *r);
          if (!m) return std::string();  // e.g. no frames left: not a text position to check
          if (m->frames != r->frames) return std::string("amc_to_motion changed the frame count");
          return check(Result<Motion>(std::move(*m)), t);
        },
        failures);
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GE(checked, (asfs.size() + amcs.size()) * 40);
}

// A cut inside the motion data is always an error (a Motion with fewer values than Frames: says
// would be silent data loss). It points at the Frames: line when so few bytes are left that the
// count cannot be met (checked before anything is allocated), else at the end, where values stop.
TEST(Robustness, ACutInsideTheFrameDataIsAFrameCountError) {
  KEYPOSE_REQUIRE_DATA(dir);
  const std::string file = "cmu/02_01.bvh";
  auto text = read_file(dir / file);
  ASSERT_TRUE(text) << text.error().located_message();
  const std::size_t header = header_end(*text);
  const std::size_t frames_line = line_count(std::string_view(*text).substr(0, text->find("Frames:")));
  for (std::size_t cut : {header + 10, text->size() * 9 / 10, text->size() - 40}) {
    SCOPED_TRACE(cut);
    // Cut at the start of a value, so that what is left is complete numbers only.
    const std::size_t at = text->find(' ', cut);
    ASSERT_NE(at, std::string::npos);
    const std::string_view part = std::string_view(*text).substr(0, at);
    auto r = parse_bvh(part, file);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::kFrameCount) << r.error().located_message();
    const std::size_t expected_line = cut == header + 10 ? frames_line : line_count(part);
    EXPECT_EQ(r.error().line, expected_line) << r.error().located_message();
  }
}

}  // namespace
}  // namespace keypose
