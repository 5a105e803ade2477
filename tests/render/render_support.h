#pragma once
// Reading the HTML report back, for tests/render and the command-line cases in tests/cli: regex
// captures, the embedded scripts, and the check that the page pulls nothing from anywhere.

#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

namespace keypose::test {

/// Capture group `group` of every match of pattern in text, in order.
inline std::vector<std::string> matches(const std::string& text, const std::string& pattern, int group = 1) {
  std::vector<std::string> out;
  const std::regex re(pattern);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[group].str());
  }
  return out;
}

/// The text of <script type="application/json" id="ID">.
inline std::string script_json(const std::string& html, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "\">";
  const auto a = html.find(open);
  if (a == std::string::npos) return {};
  const auto b = html.find("</script>", a);
  return html.substr(a + open.size(), b - a - open.size());
}

/// The text of <script type="TYPE" id="ID"> (empty when there is none).
inline std::string script_text(const std::string& html, const std::string& type, const std::string& id) {
  const std::string open = "<script type=\"" + type + "\" id=\"" + id + "\">";
  const auto a = html.find(open);
  if (a == std::string::npos) return {};
  const auto b = html.find("</script>", a);
  return html.substr(a + open.size(), b - a - open.size());
}

/// No URL, script source, stylesheet import or link other than "data:," in the page.
inline void expect_self_contained(const std::string& html) {
  EXPECT_EQ(html.find("http:"), std::string::npos);
  EXPECT_EQ(html.find("https:"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);  // no script, image or frame pulled from anywhere
  EXPECT_EQ(html.find("url("), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("//cdn"), std::string::npos);
  EXPECT_EQ(matches(html, R"re(href="([^"]*)")re"), (std::vector<std::string>{"data:,"}));
}

}  // namespace keypose::test
