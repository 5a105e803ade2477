// Control bytes in names (docs/cli.md, "Conventions"): a file name holding a newline and a
// terminal escape sequence never reaches the terminal raw, in the text output and the warnings of
// compare, render and report, and the SVG and HTML they write stay well-formed (XML has no form
// for those bytes: they are shown as the text \xNN). Runs on the committed fixtures.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <string_view>

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

namespace fs = std::filesystem;

// True when text holds a control byte other than newline (and, for XML, tab and CR).
bool has_raw_control(std::string_view text, bool xml) {
  return std::any_of(text.begin(), text.end(), [xml](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') return false;
    if (xml && (c == '\t' || c == '\r')) return false;
    return c < 0x20 || c == 0x7f;
  });
}

class CliEscape : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this fixture in parallel processes, and a
    // shared folder was removed under a running test by the next one's SetUp.
    dir_ = test::scratch_dir(std::string("cli_escape_") +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    // "\x1b[31m" would turn a terminal red; "\x01" is not allowed in XML 1.0.
    file_ = dir_ / "walk\x1b[31m\x01.bvh";
    fs::copy_file(fs::path(KEYPOSE_SOURCE_DIR) / "tests" / "fixtures" / "bvh" / "canonical.bvh", file_);
  }
  fs::path dir_;
  fs::path file_;
  const std::string shown_ = "walk\\x1b[31m\\x01.bvh";
};

TEST_F(CliEscape, CompareTextAndWarning) {
  const auto r = test::run_cli({"compare", file_.string(), "--methods", "uniform", "--keys", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has_raw_control(r.out, false)) << r.out;
  EXPECT_NE(r.out.find(shown_ + "  frames: 9"), std::string::npos) << r.out;
  // The fixture's figure has no measurable height: a unit warning naming the file.
  EXPECT_NE(r.err.find("keypose: warning: "), std::string::npos);
  EXPECT_NE(r.err.find(shown_ + ": "), std::string::npos) << r.err;
  EXPECT_FALSE(has_raw_control(r.err, false)) << r.err;
}

TEST_F(CliEscape, ExtractWarning) {
  const auto r = test::run_cli({"extract", file_.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has_raw_control(r.out, false)) << r.out;
  EXPECT_NE(r.err.find("keypose: warning: " + (dir_ / shown_).string() + ": "), std::string::npos) << r.err;
  EXPECT_FALSE(has_raw_control(r.err, false)) << r.err;
}

TEST_F(CliEscape, RenderLineAndSvg) {
  const fs::path svg = dir_ / "k\x1b]0;title\x07.svg";  // an escape that would set the window title
  const auto r =
      test::run_cli({"render", file_.string(), "-o", svg.string(), "--method", "uniform", "--keys", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has_raw_control(r.out, false)) << r.out;
  EXPECT_NE(r.out.find("k\\x1b]0;title\\x07.svg: 3 key poses"), std::string::npos) << r.out;
  const std::string text = test::slurp(svg);
  EXPECT_FALSE(has_raw_control(text, true)) << "the SVG must stay well-formed XML";
  EXPECT_NE(text.find(shown_), std::string::npos) << "the title names the file, escaped";
}

TEST_F(CliEscape, ReportLineAndHtml) {
  const fs::path html = dir_ / "r\x1b[2J.html";  // "clear the screen"
  const auto r =
      test::run_cli({"report", file_.string(), "-o", html.string(), "--method", "uniform", "--keys", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has_raw_control(r.out, false)) << r.out;
  EXPECT_EQ(r.out.rfind((dir_ / "r\\x1b[2J.html").string() + ": 3 key frames of 9 frames, ", 0), 0u) << r.out;
  EXPECT_FALSE(has_raw_control(r.err, false)) << r.err;
  const std::string page = test::slurp(html);
  EXPECT_FALSE(has_raw_control(page, true)) << "the page holds no raw control byte";
  EXPECT_NE(page.find("<title>keypose report: " + shown_ + "</title>"), std::string::npos);
}

}  // namespace
}  // namespace keypose
