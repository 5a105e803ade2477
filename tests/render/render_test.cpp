// SVG figures: the key-pose strip (one pose group per key, labels, one scale, ground, camera),
// the plots, PNG through rsvg-convert, and `keypose render` on real data.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "keypose/io.h"
#include "keypose/load.h"
#include "keypose/render.h"
#include "render/render_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::matches;

// A stick figure of 7 points: 0 hips (root), 1 spine, 2 head (end site), 3 left knee, 4 left
// foot, 5 right knee, 6 right foot. Scaled by `h` vertically, offset by (dx, dz).
std::vector<Vec3> figure(double h, double dx, double dz, double arm = 1.0) {
  return {{dx, 0.5 * h, dz},   {dx, 0.8 * h, dz},        {dx, h, dz},        {dx - arm, 0.25 * h, dz},
          {dx - arm, 0.0, dz}, {dx + arm, 0.25 * h, dz}, {dx + arm, 0.0, dz}};
}

PoseTrack track_of(const std::vector<std::vector<Vec3>>& frames) {
  PoseTrack t;
  t.points_per_frame = frames.front().size();
  t.frames = frames.size();
  for (const auto& f : frames) t.points.insert(t.points.end(), f.begin(), f.end());
  t.bones = {{0, 1, BodySide::kCentre}, {1, 2, BodySide::kCentre}, {0, 3, BodySide::kLeft},
             {3, 4, BodySide::kLeft},   {0, 5, BodySide::kRight},  {5, 6, BodySide::kRight}};
  t.root = 0;
  return t;
}

std::vector<double> numbers(const std::string& text) {
  std::vector<double> out;
  const std::regex re(R"(-?[0-9]+(\.[0-9]+)?(e[-+]?[0-9]+)?|nan|inf)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string s = it->str();
    out.push_back(s == "nan" || s == "inf" ? std::numeric_limits<double>::quiet_NaN() : std::stod(s));
  }
  return out;
}

// Tiny XML walk: every '<' opens a tag that is closed by '>' and element names balance.
bool balanced_xml(const std::string& svg) {
  std::vector<std::string> stack;
  const std::regex tag(R"(<(/?)([a-zA-Z]+)[^>]*?(/?)>)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tag); it != std::sregex_iterator(); ++it) {
    const bool closing = (*it)[1] == "/";
    const bool self = (*it)[3] == "/";
    const std::string name = (*it)[2];
    if (closing) {
      if (stack.empty() || stack.back() != name) return false;
      stack.pop_back();
    } else if (!self) {
      stack.push_back(name);
    }
  }
  return stack.empty();
}

struct ViewBox {
  double x, y, w, h;
};

ViewBox view_box(const std::string& svg) {
  const auto v = matches(svg, R"(viewBox="([^"]*)\")");
  EXPECT_EQ(v.size(), 1u);
  if (v.empty()) return {0, 0, 0, 0};
  const auto n = numbers(v[0]);
  EXPECT_EQ(n.size(), 4u);
  if (n.size() != 4) return {0, 0, 0, 0};
  return {n[0], n[1], n[2], n[3]};
}

// The pose groups of a strip, in order.
std::vector<std::string> pose_groups(const std::string& svg) {
  return matches(svg, R"((<g class="pose"[\s\S]*?</g>))");
}

// Vertical pixel extent (min y, max y) of the bone paths of a pose group.
std::pair<double, double> path_y_extent(const std::string& group) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const std::string& d : matches(group, R"(<path class="bones" d="([^"]*)\")")) {
    const auto n = numbers(d);
    for (std::size_t i = 1; i < n.size(); i += 2) {
      lo = std::min(lo, n[i]);
      hi = std::max(hi, n[i]);
    }
  }
  return {lo, hi};
}

TEST(SkeletonBones, BonesToChildrenAndEndSitesWithSides) {
  Skeleton s;
  auto add = [&](std::string name, int parent, std::size_t sites = 0) {
    Joint j;
    j.name = std::move(name);
    j.parent = parent;
    j.end_sites.resize(sites);
    s.joints.push_back(j);
  };
  add("root", -1);
  add("lowerback", 0);
  add("head", 1, 1);
  add("lfemur", 0);
  add("ltibia", 3, 1);
  add("rfemur", 0);
  add("rtibia", 5, 1);
  add("LeftArm", 1);
  add("RightArm", 1);
  add("LeftHandThumb", 7, 1);  // no twin: inherits its parent's side
  const auto bones = skeleton_bones(s).value();
  // 9 parent->child bones + 4 end sites.
  ASSERT_EQ(bones.size(), 13u);
  auto side_of_to = [&](std::size_t to) {
    for (const Bone& b : bones) {
      if (b.to == to) return b.side;
    }
    ADD_FAILURE() << "no bone to " << to;
    return BodySide::kCentre;
  };
  EXPECT_EQ(side_of_to(1), BodySide::kCentre);  // lowerback: "rowerback" does not exist
  EXPECT_EQ(side_of_to(3), BodySide::kLeft);
  EXPECT_EQ(side_of_to(5), BodySide::kRight);
  EXPECT_EQ(side_of_to(7), BodySide::kLeft);
  EXPECT_EQ(side_of_to(8), BodySide::kRight);
  EXPECT_EQ(side_of_to(9), BodySide::kLeft);
  // End sites come after the 10 joints, in joint order: head, ltibia, rtibia, LeftHandThumb.
  EXPECT_EQ(bones[9].from, 2u);
  EXPECT_EQ(bones[9].to, 10u);
  EXPECT_EQ(bones[10].from, 4u);
  EXPECT_EQ(bones[10].side, BodySide::kLeft);
  EXPECT_EQ(bones[12].from, 9u);
  EXPECT_EQ(bones[12].to, 13u);
}

TEST(View, AutoLooksAcrossTheLargerHorizontalSpread) {
  // Travelling along z: the side view shows the travel.
  const PoseTrack along_z = track_of({figure(10, 0, 0, 0.5), figure(10, 0, 30, 0.5)});
  EXPECT_EQ(resolve_view(along_z, View::kAuto), View::kSide);
  const PoseTrack along_x = track_of({figure(10, 0, 0), figure(10, 30, 0)});
  EXPECT_EQ(resolve_view(along_x, View::kAuto), View::kFront);
  EXPECT_EQ(resolve_view(along_x, View::kSide), View::kSide);
  EXPECT_EQ(parse_view("side"), View::kSide);
  EXPECT_EQ(parse_view("front"), View::kFront);
  EXPECT_EQ(parse_view("auto"), View::kAuto);
  EXPECT_FALSE(parse_view("top").has_value());
  EXPECT_DOUBLE_EQ(view_horizontal(View::kSide, {1, 2, 3}), -3.0);
  EXPECT_DOUBLE_EQ(view_horizontal(View::kFront, {1, 2, 3}), 1.0);
}

TEST(KeyStrip, OnePoseGroupPerKeyWithLabelsInOrder) {
  // Frame 1 stands 10 units tall, frame 2 crouches at 5, travelling in x.
  const PoseTrack t = track_of({figure(10, 0, 0), figure(10, 5, 0), figure(5, 10, 0), figure(10, 15, 0)});
  const std::vector<StripPose> poses = {{0, 1, 1 / 120.0}, {2, 3, 3 / 120.0}, {3, 4, 4 / 120.0}};
  KeyStripOptions opt;
  opt.view = View::kFront;
  opt.figure_height_px = 100;
  opt.title = "walk <02_01>";
  auto svg = key_strip_svg(t, poses, opt);
  ASSERT_TRUE(svg) << svg.error().message;
  EXPECT_TRUE(balanced_xml(*svg));
  EXPECT_NE(svg->find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(svg->find("walk &lt;02_01&gt;"), std::string::npos);  // title escaped
  const auto groups = pose_groups(*svg);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(matches(*svg, R"(<g class="pose" data-frame="([0-9]+)\")"),
            (std::vector<std::string>{"1", "3", "4"}));
  EXPECT_EQ(matches(*svg, R"(class="frame-label"[^>]*>frame ([0-9]+)<)"),
            (std::vector<std::string>{"1", "3", "4"}));
  EXPECT_EQ(matches(*svg, R"(class="time-label"[^>]*>([0-9.]+) s<)"),
            (std::vector<std::string>{"0.008", "0.025", "0.033"}));
  const ViewBox vb = view_box(*svg);
  EXPECT_EQ(vb.x, 0);
  EXPECT_EQ(vb.y, 0);
  EXPECT_GT(vb.w, 3 * 92.0 - 1);  // three cells side by side
  EXPECT_GT(vb.h, 100.0);
  EXPECT_LT(vb.w, 2000.0);
  EXPECT_LT(vb.h, 1000.0);
  // Every coordinate finite and inside the view box.
  for (const std::string& g : groups) {
    for (const std::string& d : matches(g, R"(<path class="bones" d="([^"]*)\")")) {
      const auto n = numbers(d);
      ASSERT_FALSE(n.empty());
      for (std::size_t i = 0; i < n.size(); ++i) {
        ASSERT_TRUE(std::isfinite(n[i]));
        EXPECT_GE(n[i], 0.0);
        EXPECT_LE(n[i], i % 2 == 0 ? vb.w : vb.h);
      }
    }
  }
  // One scale for all: the crouch (5 units) is half as tall as the standing pose (10 units),
  // and the standing one is figure_height_px tall. Both feet stand on the ground line.
  const auto [top0, bottom0] = path_y_extent(groups[0]);
  const auto [top1, bottom1] = path_y_extent(groups[1]);
  EXPECT_NEAR(bottom0 - top0, 100.0, 0.02);
  EXPECT_NEAR(bottom1 - top1, 50.0, 0.02);
  EXPECT_NEAR(bottom0, bottom1, 0.02);
  const auto ground = matches(*svg, R"(<line class="ground" x1="[^"]*" y1="([^"]*)\")");
  ASSERT_EQ(ground.size(), 1u);
  EXPECT_NEAR(std::stod(ground[0]), bottom0, 0.02);
  // Each pose is centred on its own root: the hips sit at the centre of each cell although the
  // figure travelled 15 units.
  const auto roots = matches(*svg, R"(<circle class="root" cx="([^"]*)\")");
  ASSERT_EQ(roots.size(), 3u);
  const double cell = std::stod(roots[1]) - std::stod(roots[0]);
  EXPECT_GT(cell, 0.0);
  EXPECT_NEAR(std::stod(roots[2]) - std::stod(roots[1]), cell, 0.02);
  EXPECT_NE(svg->find("centred on its own centring joint"), std::string::npos);
}

TEST(KeyStrip, SideViewDrawsDepthAndWrapsRows) {
  // Legs spread along z only: in the front view they overlap, in the side view they do not.
  std::vector<Vec3> f = figure(10, 0, 0, 0);
  f[4].z = 3.0;  // left foot forward
  f[6].z = -3.0;
  const PoseTrack t = track_of({f, f, f});
  KeyStripOptions opt;
  opt.per_row = 2;
  auto svg = key_strip_svg(t, std::vector<StripPose>{{0, 0, 0}, {1, 1, 0}, {2, 2, 0}}, opt);
  ASSERT_TRUE(svg);
  EXPECT_NE(svg->find("data-view=\"side\""), std::string::npos);
  EXPECT_EQ(matches(*svg, R"((<line class="ground"))").size(), 2u);  // 3 poses, 2 per row
  const auto groups = pose_groups(*svg);
  ASSERT_EQ(groups.size(), 3u);
  // Left foot (forward, +z) is drawn left of the right foot in the side view (screen x = -z).
  const auto left = matches(groups[0], R"(stroke="#1f5fb4")");
  EXPECT_EQ(left.size(), 1u);
}

TEST(KeyStrip, RejectsBadInput) {
  const PoseTrack t = track_of({figure(10, 0, 0), figure(10, 1, 0)});
  EXPECT_FALSE(key_strip_svg(t, {}));
  EXPECT_EQ(key_strip_svg(t, std::vector<StripPose>{{2, 2, 0}}).error().code, ErrorCode::kInvalidArgument);
  PoseTrack bad = t;
  bad.points[3].y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(key_strip_svg(bad, std::vector<StripPose>{{0, 0, 0}}));
}

TEST(Plots, SimilarityToCurrentKeyFollowsTheCurrentKey) {
  FeatureMatrix fm;
  fm.rows = 4;
  fm.dims = 2;
  fm.values = {1, 0, 1, 1, 0, 1, 0, 2};  // rows: (1,0) (1,1) (0,1) (0,2)
  const std::vector<std::size_t> keys = {0, 2, 3};
  const auto s = similarity_to_current_key(fm, keys).value();
  ASSERT_EQ(s.size(), 4u);
  EXPECT_DOUBLE_EQ(s[0], 1.0);
  EXPECT_NEAR(s[1], std::sqrt(0.5), 1e-12);  // row 1 against key 0
  EXPECT_NEAR(s[2], 0.0, 1e-12);             // row 2 against key 0: the drop that made it a key
  EXPECT_NEAR(s[3], 1.0, 1e-12);             // row 3 against key 2
}

TEST(Plots, SimilarityPlotMarksKeysAndAlpha) {
  const std::vector<double> sim = {1.0, 0.99, 0.97, 0.93, 1.0, 0.96};
  const std::vector<std::size_t> frames = {1, 2, 3, 4, 5, 6};
  const std::vector<std::size_t> keys = {0, 3, 5};
  const std::string svg = similarity_plot_svg(sim, frames, keys, 0.95).value();
  EXPECT_TRUE(balanced_xml(svg));
  EXPECT_EQ(matches(svg, R"((class="key-mark"))").size(), 3u);
  EXPECT_NE(svg.find("alpha = 0.95"), std::string::npos);
  const auto d = matches(svg, R"(<path class="series" d="([^"]*)\")");
  ASSERT_EQ(d.size(), 1u);
  const auto n = numbers(d[0]);
  ASSERT_EQ(n.size(), 12u);  // 6 points
  // Threshold line lies between the 0.93 point and the 0.96 point in screen y (y grows down).
  const auto thr = matches(svg, R"(<line class="threshold" x1="[^"]*" y1="([^"]*)\")");
  ASSERT_EQ(thr.size(), 1u);
  const double ty = std::stod(thr[0]);
  EXPECT_LT(ty, n[7]);   // point 3 (0.93) is below the line
  EXPECT_GT(ty, n[11]);  // point 5 (0.96) is above it
  const ViewBox vb = view_box(svg);
  EXPECT_EQ(vb.w, 820.0);
  EXPECT_EQ(vb.h, 260.0);
}

// Maps the points of a line-plot path back to data values through the plot area's geometry and
// its data-x-range / data-y-range.
std::vector<std::pair<double, double>> path_values(const std::string& svg, const std::string& d) {
  const auto area = matches(
      svg,
      R"re(<rect class="plot-area" x="([^"]*)" y="([^"]*)" width="([^"]*)" height="([^"]*)"[^>]*data-x-range="([^"]*)" data-y-range="([^"]*)")re",
      0);
  EXPECT_EQ(area.size(), 1u);
  if (area.size() != 1) return {};
  const std::regex re(
      R"re(<rect class="plot-area" x="([^"]*)" y="([^"]*)" width="([^"]*)" height="([^"]*)"[^>]*data-x-range="([^"]*)" data-y-range="([^"]*)")re");
  std::smatch m;
  std::regex_search(area[0], m, re);
  const double left = std::stod(m[1]), top = std::stod(m[2]), w = std::stod(m[3]), h = std::stod(m[4]);
  const auto xr = numbers(m[5]);
  const auto yr = numbers(m[6]);
  std::vector<std::pair<double, double>> out;
  const auto n = numbers(d);
  for (std::size_t i = 0; i + 1 < n.size(); i += 2) {
    out.emplace_back(xr[0] + (n[i] - left) / w * (xr[1] - xr[0]),
                     yr[0] + (top + h - n[i + 1]) / h * (yr[1] - yr[0]));
  }
  return out;
}

TEST(Plots, PositionErrorPlotDrawsMeanAndMaxInCm) {
  const std::vector<double> mean = {0.0, 1.25, 2.5, 0.75, 0.0};
  const std::vector<double> max = {0.0, 3.5, 6.125, 2.0, 0.0};
  const std::vector<std::size_t> frames = {1, 2, 3, 4, 5};
  const std::vector<std::size_t> keys = {0, 4};
  const std::string svg = position_error_plot_svg(mean, max, frames, keys).value();
  EXPECT_TRUE(balanced_xml(svg));
  EXPECT_NE(svg.find(">position error (cm)</text>"), std::string::npos);
  EXPECT_EQ(matches(svg, R"((class="key-mark"))").size(), 2u);
  EXPECT_EQ(matches(svg, R"(<text class="legend-label"[^>]*>([^<]*)<)"),
            (std::vector<std::string>{"mean over joints", "max over joints"}));
  const auto mean_d = matches(svg, R"(<path class="series" data-series="mean over joints" d="([^"]*)\")");
  const auto max_d = matches(svg, R"(<path class="series" data-series="max over joints" d="([^"]*)\")");
  ASSERT_EQ(mean_d.size(), 1u);
  ASSERT_EQ(max_d.size(), 1u);
  // The drawn points are the values, to the pixel rounding (0.005 px) over the axis range.
  const auto a = path_values(svg, mean_d[0]);
  const auto b = path_values(svg, max_d[0]);
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(b.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(a[i].first, static_cast<double>(frames[i]), 1e-3);
    EXPECT_NEAR(a[i].second, mean[i], 1e-3);
    EXPECT_NEAR(b[i].second, max[i], 1e-3);
  }
  // Errors start the axis at zero.
  const auto yr = matches(svg, R"(data-y-range="([^"]*)\")");
  ASSERT_EQ(yr.size(), 1u);
  EXPECT_EQ(numbers(yr[0])[0], 0.0);
}

TEST(Plots, NonFiniteBreaksTheLine) {
  LinePlot p;
  p.x = {0, 1, 2, 3};
  p.y = {1, std::numeric_limits<double>::quiet_NaN(), 2, 3};
  const std::string svg = line_plot_svg(p).value();
  const auto d = matches(svg, R"(<path class="series" d="([^"]*)\")");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(std::count(d[0].begin(), d[0].end(), 'M'), 2);  // broken at the NaN
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("class=\"legend\""), std::string::npos);  // no names, no legend
}

TEST(Plots, MethodComparisonOneLinePerMethod) {
  const std::vector<MethodSeries> series = {
      {"cosine", {{20, 4.0}, {10, 9.0}, {40, 1.5}}},
      {"uniform", {{10, 12.0}, {20, 6.0}, {40, 2.0}}},
  };
  const std::string svg = method_comparison_svg(series, "paper E");
  EXPECT_TRUE(balanced_xml(svg));
  EXPECT_EQ(matches(svg, R"(<g class="method" data-method="([a-z]+)\")"),
            (std::vector<std::string>{"cosine", "uniform"}));
  EXPECT_EQ(matches(svg, R"((<circle ))").size(), 6u);
  // Points sorted by key count: x of the cosine path increases.
  const auto d = matches(svg, R"(<g class="method"[^>]*>\s*<path d="([^"]*)\")");
  ASSERT_EQ(d.size(), 2u);
  const auto n = numbers(d[0]);
  ASSERT_EQ(n.size(), 6u);
  EXPECT_LT(n[0], n[2]);
  EXPECT_LT(n[2], n[4]);
  EXPECT_LT(n[1], n[3]);  // 9.0 at 10 keys is drawn higher (smaller y) than 4.0 at 20
}

TEST(TextWidth, DejaVuAdvancesAndWrapping) {
  EXPECT_DOUBLE_EQ(estimated_text_width_px("", 12), 0.0);
  // DejaVu Sans: '0' advances 1303/2048 em, 'i' 569/2048, 'm' 1995/2048; 5 % of headroom.
  EXPECT_NEAR(estimated_text_width_px("0", 10), 6.37 * 1.05, 1e-9);
  EXPECT_NEAR(estimated_text_width_px("im", 20), (0.278 + 0.974) * 20 * 1.05, 1e-9);
  EXPECT_NEAR(estimated_text_width_px("0", 10, true), 6.37 * 1.05 * 1.1, 1e-9);
  EXPECT_NEAR(estimated_text_width_px("°", 10), 5.0 * 1.05, 1e-9);  // one code point, two bytes
  const std::string text =
      "front view, up +Y; each pose centred on its own centring joint's horizontal position";
  const auto lines = wrap_text(text, 11, 200);
  ASSERT_GT(lines.size(), 2u);
  std::string joined;
  for (const auto& l : lines) {
    EXPECT_LE(estimated_text_width_px(l, 11), 200.0) << l;
    joined += (joined.empty() ? "" : " ") + l;
  }
  EXPECT_EQ(joined, text);
  // A word longer than a line keeps a line of its own.
  EXPECT_EQ(wrap_text("a bbbbbbbbbbbbbbbbbbbb c", 10, 30),
            (std::vector<std::string>{"a", "bbbbbbbbbbbbbbbbbbbb", "c"}));
  EXPECT_EQ(wrap_text("", 10, 30), (std::vector<std::string>{""}));
}

// The text of a strip as drawn: each tspan's x, its line's font size and weight, and its text.
struct DrawnLine {
  std::string cls;  // the <text>'s class
  double x = 0;
  double y = 0;
  double size = 0;
  bool bold = false;
  std::string text;
};
std::vector<DrawnLine> drawn_lines(const std::string& svg) {
  std::vector<DrawnLine> out;
  const std::regex text_re(
      R"re(<text class="([a-z-]+)" x="([0-9.]+)" y="([0-9.]+)"([^>]*)>([\s\S]*?)</text>)re");
  const std::regex tspan_re(R"re(<tspan x="([0-9.]+)" dy="([0-9.]+)">([^<]*)</tspan>)re");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text_re); it != std::sregex_iterator(); ++it) {
    const std::string attrs = (*it)[4];
    const auto size = matches(attrs, R"re(font-size="([0-9.]+)")re");
    const bool bold = attrs.find("bold") != std::string::npos;
    const std::string body = (*it)[5];
    double y = std::stod((*it)[3]);
    const double x = std::stod((*it)[2]);
    const double font = size.empty() ? 0 : std::stod(size[0]);
    const auto anchor_middle = attrs.find("text-anchor=\"middle\"") != std::string::npos;
    bool any = false;
    for (auto t = std::sregex_iterator(body.begin(), body.end(), tspan_re); t != std::sregex_iterator();
         ++t) {
      y += std::stod((*t)[2]);
      out.push_back({(*it)[1], std::stod((*t)[1]), y, font, bold, (*t)[3]});
      any = true;
    }
    if (!any) {
      const double w = estimated_text_width_px(body, font, bold);
      out.push_back({(*it)[1], anchor_middle ? x - w / 2 : x, y, font, bold, body});
    }
  }
  return out;
}

// `render --view front --keys 5 --height 400` made a strip of five narrow poses whose title and
// caption ran past its right edge: now every line fits inside the picture with its margin.
TEST(KeyStrip, NarrowStripWrapsTitleAndCaptionInside) {
  std::vector<std::vector<Vec3>> frames;
  for (int i = 0; i < 5; ++i) frames.push_back(figure(10, i * 0.1, 0, 0.3));
  const PoseTrack t = track_of(frames);
  std::vector<StripPose> poses;
  for (std::size_t i = 0; i < 5; ++i) poses.push_back({i, 1000 + i * 1111, 8.5 + static_cast<double>(i)});
  KeyStripOptions opt;
  opt.view = View::kFront;
  opt.figure_height_px = 400;
  opt.title = "02_01_with_a_long_name.bvh: 5 key poses of 343 frames (cosine)";
  auto svg = key_strip_svg(t, poses, opt);
  ASSERT_TRUE(svg);
  EXPECT_TRUE(balanced_xml(*svg));
  const ViewBox vb = view_box(*svg);
  const auto lines = drawn_lines(*svg);
  std::size_t caption_lines = 0;
  std::size_t title_lines = 0;
  for (const DrawnLine& l : lines) {
    SCOPED_TRACE(l.text);
    ASSERT_GT(l.size, 0);
    EXPECT_GE(l.x, 0.0);
    EXPECT_LE(l.x + estimated_text_width_px(l.text, l.size, l.bold), vb.w - 8.0);
    EXPECT_GE(l.y - l.size, 0.0);
    EXPECT_LE(l.y + 4.0, vb.h);
  }
  for (const auto& c : matches(*svg, R"re(<text class="caption"[^>]*>([\s\S]*?)</text>)re")) {
    caption_lines = matches(c, "(<tspan)").size();
  }
  for (const auto& c : matches(*svg, R"re(<text class="strip-title"[^>]*>([\s\S]*?)</text>)re")) {
    title_lines = matches(c, "(<tspan)").size();
  }
  // Five poses of ~100 px: the caption (~1300 px in one line) needs several lines, the title two.
  EXPECT_GE(caption_lines, 3u);
  EXPECT_GE(title_lines, 2u);
  // The caption still reads whole, line by line.
  std::string caption;
  for (const DrawnLine& l : lines) {
    if (l.cls == "caption") caption += (caption.empty() ? "" : " ") + l.text;
  }
  EXPECT_NE(caption.find("front view, up +Y; each pose centred"), std::string::npos) << caption;
  EXPECT_NE(caption.find("blue = left, red = right"), std::string::npos) << caption;
  // A title word longer than the poses' width widens the strip instead of overflowing it.
  opt.title = std::string(120, 'W');
  auto wide = key_strip_svg(t, poses, opt);
  ASSERT_TRUE(wide);
  EXPECT_GE(view_box(*wide).w, estimated_text_width_px(opt.title, 15, true) + 32.0 - 1.0);
  for (const DrawnLine& l : drawn_lines(*wide)) {
    EXPECT_LE(l.x + estimated_text_width_px(l.text, l.size, l.bold), view_box(*wide).w - 8.0) << l.text;
  }
}

TEST(Xml, Escape) { EXPECT_EQ(xml_escape("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&#39;"); }

// XML 1.0 cannot hold the control bytes but tab, LF and CR (not even as &#1;): shown as \xNN.
TEST(Xml, EscapesControlBytesAsText) {
  EXPECT_EQ(xml_escape(std::string("a\x01"
                                   "b\tc\nd\re\x1b[31m\x7f",
                                   15)),
            "a\\x01b\tc\nd\re\\x1b[31m\\x7f");
}

// PNG signature, IHDR width and height.
struct PngInfo {
  bool ok = false;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::size_t bytes = 0;
};

PngInfo png_info(const std::filesystem::path& path) {
  PngInfo info;
  auto data = read_file(path);
  if (!data || data->size() < 24) return info;
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  if (data->compare(0, 8, std::string(reinterpret_cast<const char*>(kSig), 8)) != 0) return info;
  if (data->compare(12, 4, "IHDR") != 0) return info;
  auto be32 = [&](std::size_t at) {
    const auto* u = reinterpret_cast<const unsigned char*>(data->data() + at);
    return (std::uint32_t{u[0]} << 24) | (std::uint32_t{u[1]} << 16) | (std::uint32_t{u[2]} << 8) | u[3];
  };
  info.width = be32(16);
  info.height = be32(20);
  info.bytes = data->size();
  info.ok = true;
  return info;
}

TEST(Png, StripRendersToANonBlankPngOfTheSvgSize) {
  if (!have_rsvg_convert()) GTEST_SKIP() << "rsvg-convert not installed (Debian librsvg2-bin)";
  const auto dir = test::scratch_dir("render_png");
  const PoseTrack t = track_of({figure(10, 0, 0), figure(8, 1, 0), figure(6, 2, 0), figure(10, 3, 0)});
  auto svg = key_strip_svg(t, std::vector<StripPose>{{0, 0, 0}, {1, 1, 0.1}, {2, 2, 0.2}, {3, 3, 0.3}});
  ASSERT_TRUE(svg);
  const ViewBox vb = view_box(*svg);
  ASSERT_TRUE(write_file_atomic(dir / "strip.svg", *svg));
  // The same canvas with nothing drawn on it, as the blank reference.
  const std::string blank = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">"
      "<rect x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" fill=\"#ffffff\"/></svg>\n",
      vb.w, vb.h);
  ASSERT_TRUE(write_file_atomic(dir / "blank.svg", blank));
  ASSERT_TRUE(svg_to_png((dir / "strip.svg").string(), (dir / "strip.png").string()));
  ASSERT_TRUE(svg_to_png((dir / "blank.svg").string(), (dir / "blank.png").string()));
  const PngInfo strip = png_info(dir / "strip.png");
  const PngInfo empty = png_info(dir / "blank.png");
  ASSERT_TRUE(strip.ok);
  ASSERT_TRUE(empty.ok);
  EXPECT_EQ(strip.width, static_cast<std::uint32_t>(std::lround(vb.w)));
  EXPECT_EQ(strip.height, static_cast<std::uint32_t>(std::lround(vb.h)));
  // Lines and text do not compress like a blank canvas of the same size.
  EXPECT_GT(strip.bytes, 4 * empty.bytes) << strip.bytes << " vs blank " << empty.bytes;
  EXPECT_FALSE(std::filesystem::exists(dir / "strip.png.tmp-keypose"));
}

TEST(Png, MissingRsvgConvertIsAnIoError) {
  const char* old = std::getenv("PATH");
  const std::string saved = old != nullptr ? old : "";
  ::setenv("PATH", "/nonexistent-keypose", 1);
  EXPECT_FALSE(have_rsvg_convert());
  auto r = svg_to_png("a.svg", "a.png");
  ::setenv("PATH", saved.c_str(), 1);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  EXPECT_NE(r.error().message.find("librsvg2-bin"), std::string::npos);
}

}  // namespace
}  // namespace keypose
