// The HTML report: self-contained (no URL anywhere), the keys as markers and in the embedded
// JSON, coordinates rounded as asked, bad input refused; and `keypose report` / `keypose render`
// on real data against `keypose extract --json`.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "keypose/gltf.h"
#include "keypose/io.h"
#include "keypose/render.h"
#include "keypose/report.h"
#include "render/render_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::expect_self_contained;
using test::matches;
using test::script_json;
using test::script_text;

PoseTrack small_track(std::size_t frames, double shift) {
  PoseTrack t;
  t.points_per_frame = 3;
  t.frames = frames;
  for (std::size_t f = 0; f < frames; ++f) {
    const double x = static_cast<double>(f) * 0.123456 + shift;
    t.points.push_back({x, 10.0, 0.0});        // root
    t.points.push_back({x - 1.0, 0.0, 0.5});   // left foot
    t.points.push_back({x + 1.0, 0.0, -0.5});  // right foot
  }
  t.bones = {{0, 1, BodySide::kLeft}, {0, 2, BodySide::kRight}};
  return t;
}

ReportContent content_for(const PoseTrack& a, const PoseTrack& b) {
  ReportContent c;
  c.title = "keypose report: <test>";
  c.subtitle = "synthetic";
  c.summary = {{"frames", "5"}, {"note", "a < b & c"}};
  c.result_json = R"({"keys":[3,5,7],"file":"x</script><b>.bvh"})";
  c.player.original = &a;
  c.player.reconstructed = &b;
  c.player.file_frames = {3, 4, 5, 6, 7};
  c.player.key_rows = {0, 2, 4};
  c.player.frame_time = 0.5;
  c.player.view = View::kFront;
  auto strip = key_strip_svg(a, std::vector<StripPose>{{0, 3, 1.5}, {2, 5, 2.5}, {4, 7, 3.5}});
  EXPECT_TRUE(strip);
  if (strip) c.key_strip_svg = *strip;
  LinePlot plot;
  plot.title = "t";
  plot.x = {0, 1};
  plot.y = {0, 1};
  c.figures.push_back({line_plot_svg(plot).value(), "caption <1>"});
  return c;
}

TEST(ReportHtml, SelfContainedWithMarkersAndData) {
  const PoseTrack a = small_track(5, 0.0);
  const PoseTrack b = small_track(5, 0.01);
  auto html = report_html(content_for(a, b));
  ASSERT_TRUE(html) << html.error().message;
  expect_self_contained(*html);
  EXPECT_EQ(html->rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html->find("keypose report: &lt;test&gt;"), std::string::npos);
  EXPECT_NE(html->find("a &lt; b &amp; c"), std::string::npos);
  EXPECT_NE(html->find("caption &lt;1&gt;"), std::string::npos);
  // Markers: one per key with the file frame and the row.
  EXPECT_EQ(matches(*html, R"re(class="key-marker"[^>]*data-frame="([0-9]+)")re"),
            (std::vector<std::string>{"3", "5", "7"}));
  EXPECT_EQ(matches(*html, R"re(class="key-marker"[^>]*data-row="([0-9]+)")re"),
            (std::vector<std::string>{"0", "2", "4"}));
  EXPECT_EQ(matches(*html, R"re(<g class="pose" data-frame="([0-9]+)")re"),
            (std::vector<std::string>{"3", "5", "7"}));
  EXPECT_NE(html->find("id=\"player\" data-current-frame=\"3\""), std::string::npos);
  EXPECT_NE(html->find("id=\"frame-label\""), std::string::npos);
  EXPECT_NE(html->find("window.keypose"), std::string::npos);  // the player script is inlined
  // The result JSON survives a "</script>" inside a string, and parses back.
  const std::string result_text = script_json(*html, "keypose-result");
  EXPECT_EQ(result_text.find("</"), std::string::npos);
  const auto result = nlohmann::json::parse(result_text);
  EXPECT_EQ(result["keys"], nlohmann::json::parse("[3,5,7]"));
  EXPECT_EQ(result["file"], "x</script><b>.bvh");
  // The player data: positions with 2 decimals, both motions, keys as file frames.
  const auto data = nlohmann::json::parse(script_json(*html, "keypose-data"));
  EXPECT_EQ(data["frames"], 5);
  EXPECT_EQ(data["points_per_frame"], 3);
  EXPECT_EQ(data["key_frames"], nlohmann::json::parse("[3,5,7]"));
  EXPECT_EQ(data["file_frames"], nlohmann::json::parse("[3,4,5,6,7]"));
  EXPECT_EQ(data["view"], "front");
  EXPECT_EQ(data["up"], "+Y");
  ASSERT_EQ(data["original"].size(), 5u * 3u * 3u);
  ASSERT_EQ(data["reconstructed"].size(), 5u * 3u * 3u);
  EXPECT_DOUBLE_EQ(data["original"][9].get<double>(), 0.12);       // frame 1 root x = 0.123456
  EXPECT_DOUBLE_EQ(data["reconstructed"][9].get<double>(), 0.13);  // 0.133456
  EXPECT_DOUBLE_EQ(data["original"][4].get<double>(), 0.0);        // left foot y
  EXPECT_EQ(data["bones"], nlohmann::json::parse("[[0,1,-1],[0,2,1]]"));
}

TEST(ReportHtml, DecimalsAndMissingReconstruction) {
  const PoseTrack a = small_track(5, 0.0);
  ReportContent c = content_for(a, a);
  c.player.reconstructed = nullptr;
  c.player.decimals = 4;
  auto html = report_html(c);
  ASSERT_TRUE(html);
  const auto data = nlohmann::json::parse(script_json(*html, "keypose-data"));
  EXPECT_TRUE(data["reconstructed"].is_null());
  EXPECT_DOUBLE_EQ(data["original"][9].get<double>(), 0.1235);
}

// Other methods' keys: one lane each with a checkbox, markers with file frame and row, and the
// same keys in the player data; the main lane is labelled with its method.
TEST(ReportHtml, OtherMethodsKeysAreLanesOfTheTimeline) {
  const PoseTrack a = small_track(5, 0.0);
  ReportContent c = content_for(a, a);
  c.player.method = "cosine";
  c.player.other_keys = {{"uniform", {0, 1, 4}}, {"curve<x>", {3}}};
  auto html = report_html(c);
  ASSERT_TRUE(html) << html.error().message;
  expect_self_contained(*html);
  EXPECT_EQ(matches(*html, R"re(class="key-lane[^"]*" data-method="([^"]+)")re"),
            (std::vector<std::string>{"cosine", "uniform", "curve&lt;x&gt;"}));
  EXPECT_EQ(matches(*html, R"re(class="lane-toggle" type="checkbox" data-method="([^"]+)")re"),
            (std::vector<std::string>{"uniform", "curve&lt;x&gt;"}));
  EXPECT_EQ(matches(*html, R"re(class="compare-marker"[^>]*data-frame="([0-9]+)")re"),
            (std::vector<std::string>{"3", "4", "7", "6"}));
  EXPECT_EQ(matches(*html, R"re(class="compare-marker"[^>]*data-row="([0-9]+)")re"),
            (std::vector<std::string>{"0", "1", "4", "3"}));
  EXPECT_EQ(matches(*html, R"re(class="key-marker"[^>]*data-frame="([0-9]+)")re"),
            (std::vector<std::string>{"3", "5", "7"}));  // the main keys only
  EXPECT_NE(html->find("<div class=\"lane-label\">cosine (3 keys)</div>"), std::string::npos);
  EXPECT_NE(html->find("id=\"key-popup\""), std::string::npos);
  EXPECT_NE(html->find("<option value=\"side\">side by side</option>"), std::string::npos);
  const auto data = nlohmann::json::parse(script_json(*html, "keypose-data"));
  EXPECT_EQ(data["other_keys"],
            nlohmann::json::parse(
                R"([{"method":"uniform","key_rows":[0,1,4]},{"method":"curve<x>","key_rows":[3]}])"));
  // Without other methods: no lane but the main one, and no checkbox.
  c.player.other_keys.clear();
  html = report_html(c);
  ASSERT_TRUE(html);
  EXPECT_EQ(matches(*html, R"re((class="compare-marker"))re").size(), 0u);
  EXPECT_EQ(matches(*html, R"re((class="lane-toggle"))re").size(), 0u);
  EXPECT_EQ(nlohmann::json::parse(script_json(*html, "keypose-data"))["other_keys"], nlohmann::json::array());
  // A lane key outside the frames is refused.
  c.player.other_keys = {{"uniform", {0, 5}}};
  ASSERT_FALSE(report_html(c));
  EXPECT_NE(report_html(c).error().message.find("key row 5 of uniform"), std::string::npos);
}

// The interpolation is named on the page and in the player data; the glTF bytes are embedded as
// base64 behind a download link without href (the script makes it a blob: URL), or the note says
// why there is none.
TEST(ReportHtml, InterpolationAndGltfDownload) {
  PoseTrack a = small_track(5, 0.0);
  a.joints = 1;
  const PoseTrack b = small_track(5, 0.01);
  ReportContent c = content_for(a, b);
  c.player.interpolation = Interpolation::kCubic;
  c.gltf.glb = std::string("glTF\x02\0\0\0\xff<\n", 11);
  c.gltf.file_name = "walk<1>.glb";
  c.gltf.note = "keys & samplers";
  auto html = report_html(c);
  ASSERT_TRUE(html) << html.error().message;
  expect_self_contained(*html);
  EXPECT_NE(html->find("data-playing=\"false\" data-interpolation=\"cubic\">"), std::string::npos);
  const auto data = nlohmann::json::parse(script_json(*html, "keypose-data"));
  EXPECT_EQ(data["interpolation"], "cubic");
  EXPECT_EQ(data["joints"], 1);
  EXPECT_NE(html->find(
                "<p id=\"interp-note\" class=\"note\">The reconstructed figure is the motion keypose rebuilt "
                "from the keys with cubic Hermite"),
            std::string::npos);
  EXPECT_EQ(matches(*html, R"re(<a id="gltf-download" download="([^"]*)" data-bytes="11">)re"),
            (std::vector<std::string>{"walk&lt;1&gt;.glb"}));
  EXPECT_NE(html->find("<span id=\"gltf-note\">keys &amp; samplers</span>"), std::string::npos);
  EXPECT_EQ(script_text(*html, "application/octet-stream", "keypose-gltf"),
            "\n" + base64_encode(c.gltf.glb) + "\n");
  EXPECT_EQ(html->find("id=\"gltf-none\""), std::string::npos);

  // Without bytes the note says why; with neither nothing is shown; without an interpolation the
  // page does not name one.
  c.gltf.glb.clear();
  c.gltf.note = "no glTF for <linear>";
  c.player.interpolation = Interpolation::kLinear;
  html = report_html(c);
  ASSERT_TRUE(html);
  EXPECT_NE(html->find("<p id=\"gltf-none\" class=\"note\">no glTF for &lt;linear&gt;</p>"),
            std::string::npos);
  EXPECT_EQ(html->find("id=\"gltf-download\""), std::string::npos);
  EXPECT_EQ(html->find("id=\"keypose-gltf\""), std::string::npos);
  EXPECT_NE(html->find("data-interpolation=\"linear\""), std::string::npos);
  c.gltf.note.clear();
  c.player.interpolation.reset();
  html = report_html(c);
  ASSERT_TRUE(html);
  EXPECT_EQ(html->find("id=\"gltf"), std::string::npos);
  EXPECT_EQ(html->find("data-interpolation"), std::string::npos);
  EXPECT_EQ(html->find("id=\"interp-note\""), std::string::npos);
  EXPECT_TRUE(nlohmann::json::parse(script_json(*html, "keypose-data"))["interpolation"].is_null());
}

TEST(ReportHtml, RejectsInconsistentInput) {
  const PoseTrack a = small_track(5, 0.0);
  const PoseTrack shorter = small_track(4, 0.0);
  ReportContent c = content_for(a, shorter);
  EXPECT_EQ(report_html(c).error().code, ErrorCode::kInvalidArgument);
  c = content_for(a, a);
  c.player.key_rows = {0, 5};
  EXPECT_FALSE(report_html(c));
  c = content_for(a, a);
  c.player.file_frames = {0, 1};
  EXPECT_FALSE(report_html(c));
  c = content_for(a, a);
  c.player.original = nullptr;
  EXPECT_FALSE(report_html(c));
}

}  // namespace
}  // namespace keypose
