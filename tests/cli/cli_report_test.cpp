// The HTML report: self-contained (no URL anywhere), the keys as markers and in the embedded
// JSON, coordinates rounded as asked, bad input refused; and `keypose report` / `keypose render`
// on real data against `keypose extract --json`.
// Its command-line cases, moved here from tests/render/report_test.cpp so that only tests/cli links the CLI
// (they run it in-process); the library cases stay there.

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

#include "cli/cli_support.h"
#include "render/render_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::expect_self_contained;
using test::matches;
using test::script_json;
using test::script_text;

std::vector<double> numbers_in(const std::string& text) {
  std::vector<double> out;
  const std::regex re(R"(-?[0-9]+(\.[0-9]+)?(e[-+]?[0-9]+)?)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    out.push_back(std::stod(it->str()));
  }
  return out;
}

// The position-error plot of a report against `keypose extract --json` of the same file and
// options: the drawn lines, read back through the plot area's data range, are the per-frame mean
// and max over the joints in cm, so the max-line peaks at position_max_cm and the mean-line
// averages to position_mean_cm; the axis says cm; the summary prints the same two numbers.
void expect_position_plot_matches(const std::string& html, const nlohmann::json& expected) {
  const double max_cm = expected["error"]["position_max_cm"].get<double>();
  const double mean_cm = expected["error"]["position_mean_cm"].get<double>();
  // The <svg> around the max-line (plain search: std::regex recurses per character).
  const auto at = html.find("data-series=\"max over joints\"");
  ASSERT_NE(at, std::string::npos);
  const auto open = html.rfind("<svg ", at);
  const auto close = html.find("</svg>", at);
  ASSERT_NE(open, std::string::npos);
  ASSERT_NE(close, std::string::npos);
  const std::string svg = html.substr(open, close - open);
  std::smatch m;
  EXPECT_NE(svg.find(">position error (cm)</text>"), std::string::npos);
  EXPECT_EQ(matches(svg, R"re((class="key-mark"))re").size(), expected["keys"].size());
  const std::regex area(
      R"re(<rect class="plot-area" x="([^"]*)" y="([^"]*)" width="([^"]*)" height="([^"]*)"[^>]*data-x-range="([^"]*)" data-y-range="([^"]*)")re");
  ASSERT_TRUE(std::regex_search(svg, m, area));
  const double left = std::stod(m[1]), top = std::stod(m[2]), w = std::stod(m[3]), h = std::stod(m[4]);
  const auto xr = numbers_in(m[5]);
  const auto yr = numbers_in(m[6]);
  ASSERT_EQ(xr.size(), 2u);
  ASSERT_EQ(yr.size(), 2u);
  // Half a unit of the last printed pixel digit (0.005 px) in cm, plus the 3 decimals of extract.
  const double tol = 0.005 / h * (yr[1] - yr[0]) + 1e-6;
  auto values = [&](const std::string& name) {
    std::vector<std::pair<double, double>> out;
    const auto d = matches(svg, "<path class=\"series\" data-series=\"" + name + "\" d=\"([^\"]*)\"");
    EXPECT_EQ(d.size(), 1u) << name;
    if (d.empty()) return out;
    const auto n = numbers_in(d[0]);
    for (std::size_t i = 0; i + 1 < n.size(); i += 2) {
      out.emplace_back(xr[0] + (n[i] - left) / w * (xr[1] - xr[0]),
                       yr[0] + (top + h - n[i + 1]) / h * (yr[1] - yr[0]));
    }
    return out;
  };
  const auto mean_line = values("mean over joints");
  const auto max_line = values("max over joints");
  ASSERT_EQ(mean_line.size(), expected["frames"].get<std::size_t>());
  ASSERT_EQ(max_line.size(), mean_line.size());
  double peak = 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < max_line.size(); ++i) {
    peak = std::max(peak, max_line[i].second);
    sum += mean_line[i].second;
    EXPECT_LE(mean_line[i].second, max_line[i].second + 2 * tol);
  }
  EXPECT_NEAR(peak, max_cm, tol);
  // Every frame has the same joints, so the mean of the per-frame means is the overall mean.
  EXPECT_NEAR(sum / static_cast<double>(mean_line.size()), mean_cm, tol);
  EXPECT_NEAR(mean_line.front().first, expected["first_frame"].get<double>(), 1e-3);
  // The summary row and the embedded result agree with extract --json.
  const auto row =
      matches(html, R"re(<tr><th>position error \(cm\)</th><td>mean ([0-9.]+) cm, max ([0-9.]+) cm)re");
  ASSERT_EQ(row.size(), 1u);
  EXPECT_EQ(row[0], fmt::format("{:.3f}", mean_cm));
  EXPECT_NE(html.find(fmt::format("max {:.3f} cm", max_cm)), std::string::npos);
  const auto result = nlohmann::json::parse(script_json(html, "keypose-result"));
  EXPECT_DOUBLE_EQ(result["error"]["position_max_cm"].get<double>(), max_cm);
  EXPECT_DOUBLE_EQ(result["error"]["position_mean_cm"].get<double>(), mean_cm);
}

// `keypose report` on the paper's walk: the markers are the keys of `keypose extract --json`, the
// curve of per-frame paper error terms averages to paper_E, and nothing points outside the file.
TEST(ReportCli, WalkMarkersEqualExtractKeys) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto file = (data / "cmu/02_01.bvh").string();
  const auto dir = test::scratch_dir("report_cli");
  const auto extract = test::run_cli({"extract", file, "--json"});
  ASSERT_EQ(extract.code, 0) << extract.err;
  const auto expected = nlohmann::json::parse(extract.out);
  const auto out = (dir / "walk.html").string();
  const auto r = test::run_cli({"report", file, "-o", out});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // no progress output when stderr is not a terminal
  auto html = read_file(out);
  ASSERT_TRUE(html);
  expect_self_contained(*html);
  std::vector<std::string> keys;
  for (const auto& k : expected["keys"]) keys.push_back(std::to_string(k.get<std::size_t>()));
  EXPECT_EQ(matches(*html, R"re(class="key-marker"[^>]*data-frame="([0-9]+)")re"), keys);
  EXPECT_EQ(matches(*html, R"re(<g class="pose" data-frame="([0-9]+)")re"), keys);
  const auto result = nlohmann::json::parse(script_json(*html, "keypose-result"));
  EXPECT_EQ(result["keys"], expected["keys"]);
  EXPECT_EQ(result["key_count"], expected["key_count"]);
  const auto pdata = nlohmann::json::parse(script_json(*html, "keypose-data"));
  EXPECT_EQ(pdata["frames"], expected["frames"]);
  EXPECT_EQ(pdata["file_frames"][0], 1);  // the T-pose frame 0 is skipped, numbering kept
  EXPECT_EQ(pdata["original"].size(),
            pdata["frames"].get<std::size_t>() * pdata["points_per_frame"].get<std::size_t>() * 3);
  // The caption of the paper-term curve states its mean, which must be the JSON's paper_E.
  const auto caption = matches(*html, R"(The paper&#39;s E is the mean of this curve: ([0-9.e+-]+)\.)");
  ASSERT_EQ(caption.size(), 1u);
  EXPECT_NEAR(std::stod(caption[0]), expected["error"]["paper_E"].get<double>(),
              1e-5 * expected["error"]["paper_E"].get<double>());
  expect_position_plot_matches(*html, expected);
  // Writing over the input is refused.
  EXPECT_EQ(test::run_cli({"report", file, "-o", file}).code, 1);
  EXPECT_EQ(test::run_cli({"report", file, "-o", out, "--view", "top"}).code, 1);
}

// --compare adds the error-against-keys plot: one line per method, one dot per key count.
TEST(ReportCli, CompareMethodsPlotsOneLinePerMethod) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto file = (data / "cmu/02_01.bvh").string();
  const auto dir = test::scratch_dir("report_compare");
  const auto out = (dir / "walk.html").string();
  const auto r =
      test::run_cli({"report", file, "-o", out, "--compare", "cosine,uniform", "--compare-keys", "10,20,40"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto html = read_file(out);
  ASSERT_TRUE(html);
  expect_self_contained(*html);
  EXPECT_EQ(matches(*html, R"re(<g class="method" data-method="([a-z]+)")re"),
            (std::vector<std::string>{"cosine", "uniform"}));
  const auto groups = matches(*html, R"re((<g class="method"[\s\S]*?</g>))re");
  ASSERT_EQ(groups.size(), 2u);
  for (const auto& g : groups) EXPECT_EQ(matches(g, R"re((<circle ))re").size(), 3u);
  EXPECT_EQ(test::run_cli({"report", file, "-o", out, "--compare", "nosuch"}).code, 1);
}

// --compare without the report's own method still compares it (first), and the player shows the
// other method's keys at the report's key count: those of `extract --method uniform --keys K`.
TEST(ReportCli, CompareIncludesTheReportsMethodAndLanesHoldTheirKeys) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto file = (data / "cmu/02_01.bvh").string();
  const auto dir = test::scratch_dir("report_compare_lanes");
  const auto out = (dir / "walk.html").string();
  const auto main_keys = nlohmann::json::parse(test::run_cli({"extract", file, "--json"}).out)["keys"];
  const std::string k = std::to_string(main_keys.size());
  const auto r =
      test::run_cli({"report", file, "-o", out, "--compare", "uniform", "--compare-keys", "10,20"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto html = read_file(out);
  ASSERT_TRUE(html);
  EXPECT_EQ(matches(*html, R"re(<g class="method" data-method="([a-z]+)")re"),
            (std::vector<std::string>{"cosine", "uniform"}));
  const auto groups = matches(*html, R"re((<g class="method"[\s\S]*?</g>))re");
  ASSERT_EQ(groups.size(), 2u);
  for (const auto& g : groups) EXPECT_EQ(matches(g, R"re((<circle ))re").size(), 2u);  // 10 and 20 keys only
  const auto uniform = test::run_cli({"extract", file, "--method", "uniform", "--keys", k, "--json"});
  ASSERT_EQ(uniform.code, 0) << uniform.err;
  const auto uniform_json = nlohmann::json::parse(uniform.out);
  std::vector<std::string> expected;
  for (const auto& f : uniform_json["keys"]) expected.push_back(std::to_string(f.get<std::size_t>()));
  ASSERT_EQ(expected.size(), main_keys.size());
  EXPECT_EQ(matches(*html, R"re(class="compare-marker"[^>]*data-frame="([0-9]+)")re"), expected);
  std::vector<std::string> main;
  for (const auto& f : main_keys) main.push_back(std::to_string(f.get<std::size_t>()));
  EXPECT_EQ(matches(*html, R"re(class="key-marker"[^>]*data-frame="([0-9]+)")re"), main);
  EXPECT_EQ(matches(*html, R"re(class="lane-toggle" type="checkbox" data-method="([^"]+)")re"),
            (std::vector<std::string>{"uniform"}));
}

// Mean over frames and joints of the distance between the player's two tracks (drawing
// coordinates: the world turned, not scaled), in cm: the position_mean_cm of what the player shows.
double player_mean_cm(const nlohmann::json& data, double unit_cm) {
  const auto& a = data["original"];
  const auto& b = data["reconstructed"];
  const std::size_t frames = data["frames"], points = data["points_per_frame"], joints = data["joints"];
  double sum = 0.0;
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t j = 0; j < joints; ++j) {
      const std::size_t o = (f * points + j) * 3;
      double d2 = 0.0;
      for (std::size_t c = 0; c < 3; ++c) {
        const double d = a[o + c].get<double>() - b[o + c].get<double>();
        d2 += d * d;
      }
      sum += std::sqrt(d2);
    }
  }
  return sum / static_cast<double>(frames * joints) * unit_cm;
}

// The player plays the reconstruction of --interp, whose errors the report gives: its rebuilt
// track measures the position_mean_cm of `extract --interp X --json`, linear and cubic differ,
// and the page names the interpolation. slerp and cubic embed the .glb of `extract --write-gltf`
// (byte for byte) behind a download link; linear says why there is none.
TEST(ReportCli, PlayerShowsTheChosenInterpolationAndOffersItsGltf) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto file = (data / "cmu/02_01.bvh").string();
  const auto dir = test::scratch_dir("report_interp");
  std::map<std::string, nlohmann::json> tracks;
  std::map<std::string, double> measured;
  for (const std::string interp : {"linear", "slerp", "cubic"}) {
    SCOPED_TRACE(interp);
    const auto glb = dir / ("keys." + interp + ".glb");
    std::vector<std::string> args{"extract", file, "--interp", interp, "--json"};
    if (interp != "linear") args.insert(args.end(), {"--write-gltf", glb.string()});
    const auto extract = test::run_cli(args);
    ASSERT_EQ(extract.code, 0) << extract.err;
    const auto expected = nlohmann::json::parse(extract.out);
    const auto out = (dir / ("walk." + interp + ".html")).string();
    const auto r = test::run_cli({"report", file, "-o", out, "--interp", interp});
    ASSERT_EQ(r.code, 0) << r.err;
    auto html = read_file(out);
    ASSERT_TRUE(html);
    expect_self_contained(*html);
    EXPECT_NE(html->find("data-interpolation=\"" + interp + "\""), std::string::npos);
    const auto pdata = nlohmann::json::parse(script_json(*html, "keypose-data"));
    EXPECT_EQ(pdata["interpolation"], interp);
    EXPECT_EQ(pdata["joints"], 31);
    const double unit_cm = expected["error"]["unit_cm"].get<double>();
    const double mean_cm = expected["error"]["position_mean_cm"].get<double>();
    measured[interp] = player_mean_cm(pdata, unit_cm);
    // Each coordinate is rounded to 2 decimals: a distance moves by at most 2 x sqrt(3) x 0.005.
    EXPECT_NEAR(measured[interp], mean_cm, 2 * std::sqrt(3.0) * 0.005 * unit_cm);
    expect_position_plot_matches(*html, expected);
    tracks[interp] = pdata["reconstructed"];
    const std::string embedded = script_text(*html, "application/octet-stream", "keypose-gltf");
    if (interp == "linear") {
      EXPECT_EQ(embedded, "");
      EXPECT_EQ(html->find("id=\"gltf-download\""), std::string::npos);
      EXPECT_NE(html->find("<p id=\"gltf-none\" class=\"note\">No glTF download: " +
                           *gltf_form_refusal(Interpolation::kLinear) + ".</p>"),
                std::string::npos);
      continue;
    }
    auto written = read_file(glb);
    ASSERT_TRUE(written);
    EXPECT_EQ(written->substr(0, 4), "glTF");
    EXPECT_EQ(embedded, "\n" + base64_encode(*written) + "\n");
    EXPECT_EQ(matches(*html, R"re(<a id="gltf-download" download="([^"]*)")re"),
              (std::vector<std::string>{"02_01.keys." + interp + ".glb"}));
    EXPECT_EQ(matches(*html, R"re(<a id="gltf-download"[^>]*data-bytes="([0-9]+)")re"),
              (std::vector<std::string>{std::to_string(written->size())}));
    EXPECT_NE(html->find(interp == "cubic" ? "with CUBICSPLINE samplers" : "with LINEAR samplers"),
              std::string::npos);
  }
  // Three different tracks were played. On the walk linear and slerp measure alike (1.16 cm each)
  // and cubic 0.32 cm, far from them compared with the rounding.
  EXPECT_NE(tracks["linear"], tracks["slerp"]);
  EXPECT_NE(tracks["linear"], tracks["cubic"]);
  EXPECT_NE(tracks["slerp"], tracks["cubic"]);
  EXPECT_GT(std::abs(measured["linear"] - measured["cubic"]), 0.5);
}

// Output names: report writes .html or .htm (any case), nothing else, as a usage error.
TEST(ReportCli, OutputMustBeHtml) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto file = (data / "other/bvh_test2.bvh").string();
  const auto dir = test::scratch_dir("report_ext");
  for (const char* name : {"r.txt", "r.svg", "r", "r.html.bak"}) {
    SCOPED_TRACE(name);
    const auto r = test::run_cli({"report", file, "-o", (dir / name).string()});
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("the file name must end in .html or .htm"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / name));
  }
  for (const char* name : {"r.html", "R.HTM"}) {
    SCOPED_TRACE(name);
    EXPECT_EQ(test::run_cli({"report", file, "-o", (dir / name).string()}).code, 0);
    EXPECT_TRUE(std::filesystem::exists(dir / name));
  }
}

// render -o x.png writes a real PNG (it used to write SVG text there with exit 0); other names
// are usage errors, checked as report checks its -o.
TEST(RenderCli, OutputExtensionDecidesTheFormatOrIsRefused) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto file = (data / "other/bvh_test2.bvh").string();
  const auto dir = test::scratch_dir("render_ext");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"-o", (dir / "k.txt").string()},
           {"-o", (dir / "k").string()},
           {"-o", (dir / "k.svg").string(), "--png", (dir / "k.jpg").string()},
           {"-o", (dir / "k.png").string(), "--png", (dir / "k2.png").string()}}) {
    std::vector<std::string> all = {"render", file};
    all.insert(all.end(), args.begin(), args.end());
    const auto r = test::run_cli(all);
    EXPECT_EQ(r.code, 1) << args[1];
    EXPECT_FALSE(r.err.empty());
  }
  EXPECT_NE(test::run_cli({"render", file, "-o", (dir / "k.txt").string()})
                .err.find("the file name must end in .svg or .png"),
            std::string::npos);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  EXPECT_EQ(test::run_cli({"render", file, "-o", (dir / "K.SVG").string()}).code, 0);
  auto svg = read_file(dir / "K.SVG");
  ASSERT_TRUE(svg);
  EXPECT_EQ(svg->rfind("<svg ", 0), 0u);
  if (!have_rsvg_convert()) GTEST_SKIP() << "rsvg-convert not installed (Debian librsvg2-bin)";
  const auto r = test::run_cli({"render", file, "-o", (dir / "k.png").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  auto png = read_file(dir / "k.png");
  ASSERT_TRUE(png);
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png->find("<svg"), std::string::npos);
  // Nothing but the outputs is left behind (no temporary SVG).
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"K.SVG", "k.png"}));
}

TEST(RenderCli, WalkStripHasOnePosePerKeyAndAPng) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto file = (data / "cmu/02_01.bvh").string();
  const auto dir = test::scratch_dir("render_cli");
  const auto extract = test::run_cli({"extract", file, "--json"});
  ASSERT_EQ(extract.code, 0) << extract.err;
  const auto expected = nlohmann::json::parse(extract.out);
  const auto svg_path = (dir / "keys.svg").string();
  const auto png_path = (dir / "keys.png").string();
  std::vector<std::string> args = {"render", file, "-o", svg_path};
  if (have_rsvg_convert()) {
    args.push_back("--png");
    args.push_back(png_path);
  }
  const auto r = test::run_cli(args);
  ASSERT_EQ(r.code, 0) << r.err;
  auto svg = read_file(svg_path);
  ASSERT_TRUE(svg);
  std::vector<std::string> keys;
  for (const auto& k : expected["keys"]) keys.push_back(std::to_string(k.get<std::size_t>()));
  EXPECT_EQ(matches(*svg, R"re(<g class="pose" data-frame="([0-9]+)")re"), keys);
  EXPECT_EQ(matches(*svg, R"(class="frame-label"[^>]*>frame ([0-9]+)<)"), keys);
  // The walk travels along its length: the automatic camera looks from the side.
  EXPECT_NE(svg->find("data-view=\"side\""), std::string::npos);
  if (have_rsvg_convert()) {
    auto png = read_file(png_path);
    ASSERT_TRUE(png);
    EXPECT_EQ(png->substr(1, 3), "PNG");
    EXPECT_GT(png->size(), 20000u);
  }
  // Missing rsvg-convert: exit 3 with a clear message, before any work.
  const char* old = std::getenv("PATH");
  const std::string saved = old != nullptr ? old : "";
  ::setenv("PATH", "/nonexistent-keypose", 1);
  const auto missing = test::run_cli({"render", file, "-o", svg_path, "--png", png_path});
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(missing.code, 3);
  EXPECT_NE(missing.err.find("rsvg-convert not found"), std::string::npos) << missing.err;
  EXPECT_EQ(test::run_cli({"render", file, "-o", file}).code, 1);
  EXPECT_EQ(test::run_cli({"render", (dir / "absent.bvh").string(), "-o", svg_path}).code, 2);
}

}  // namespace
}  // namespace keypose
