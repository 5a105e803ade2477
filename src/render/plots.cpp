// Key-pose strip, line plots and helpers: SVG written by hand (no library), so the output is
// small, deterministic and readable by rsvg-convert and every browser.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "keypose/name_text.h"
#include "keypose/render.h"
#include "sides.h"
#include "unchecked.h"

namespace keypose {

namespace {

constexpr const char* kLeftColour = "#1f5fb4";
constexpr const char* kRightColour = "#c62828";
constexpr const char* kCentreColour = "#303030";
constexpr const char* kFont = "DejaVu Sans, Arial, Helvetica, sans-serif";
// Font sizes of the key strip's text, pixels.
constexpr double kTitlePx = 15.0;
constexpr double kCaptionPx = 11.0;
constexpr double kFrameLabelPx = 12.0;
constexpr double kTimeLabelPx = 11.0;

// Coordinates with two decimals, trailing zeros dropped: enough for pixels, compact text.
std::string num(double v) {
  if (!std::isfinite(v)) v = 0.0;
  std::string s = fmt::format("{:.2f}", v);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

// Tick label: as few digits as the tick step needs.
std::string tick_label(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0.0;
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt::format("{:.{}f}", v, std::clamp(decimals, 0, 8));
}

// "Nice" tick step (1, 2 or 5 times a power of ten) giving about `target` intervals over span.
double nice_step(double span, int target) {
  if (!(span > 0) || !std::isfinite(span)) return 1.0;
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nice = f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0;
  return nice * mag;
}

const char* side_colour(BodySide side) {
  switch (side) {
    case BodySide::kLeft: return kLeftColour;
    case BodySide::kRight: return kRightColour;
    case BodySide::kCentre: break;
  }
  return kCentreColour;
}

std::string svg_open(double width, double height) {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"{2}\">\n<rect class=\"background\" x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" "
      "fill=\"#ffffff\"/>\n",
      num(width), num(height), kFont);
}

// Axes, grid and data of one plot, shared by the line plot and the method comparison.
struct Frame {
  double left, top, width, height;  // plot area, pixels
  double x0, x1, y0, y1;            // data range
  [[nodiscard]] double px(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  [[nodiscard]] double py(double y) const { return top + height - (y - y0) / (y1 - y0) * height; }
};

void widen(double& lo, double& hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (hi - lo < 1e-12) {
    const double pad = std::max(std::abs(lo) * 0.05, 0.5);
    lo -= pad;
    hi += pad;
  }
}

void axes(std::string& svg, const Frame& f, const std::string& x_label, const std::string& y_label,
          const std::string& title, const PlotOptions& options) {
  svg += fmt::format(
      "<text class=\"plot-title\" x=\"{}\" y=\"18\" font-size=\"14\" font-weight=\"bold\">{}</text>\n",
      num(f.left), xml_escape(title));
  const double xs = nice_step(f.x1 - f.x0, 8);
  const double ys = nice_step(f.y1 - f.y0, 5);
  svg += "<g class=\"grid\" stroke=\"#e2e2e2\" stroke-width=\"1\">\n";
  std::string labels;
  for (double x = std::ceil(f.x0 / xs - 1e-9) * xs; x <= f.x1 + xs * 1e-9; x += xs) {
    const double p = f.px(x);
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n", num(p), num(f.top),
                       num(f.top + f.height));
    labels += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", num(p),
                          num(f.top + f.height + 14), tick_label(x, xs));
  }
  for (double y = std::ceil(f.y0 / ys - 1e-9) * ys; y <= f.y1 + ys * 1e-9; y += ys) {
    const double p = f.py(y);
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>\n", num(f.left), num(p),
                       num(f.left + f.width));
    labels += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n", num(f.left - 5),
                          num(p + 4), tick_label(y, ys));
  }
  svg += "</g>\n<g class=\"tick-labels\" font-size=\"11\" fill=\"#444444\">\n" + labels + "</g>\n";
  svg += fmt::format(
      "<rect class=\"plot-area\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888888\" "
      "data-x-range=\"{:.9g} {:.9g}\" data-y-range=\"{:.9g} {:.9g}\"/>\n",
      num(f.left), num(f.top), num(f.width), num(f.height), f.x0, f.x1, f.y0, f.y1);
  svg += fmt::format(
      "<text class=\"x-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"12\">{}</text>\n",
      num(f.left + f.width / 2), num(options.height_px - 6), xml_escape(x_label));
  svg += fmt::format(
      "<text class=\"y-label\" x=\"14\" y=\"{0}\" text-anchor=\"middle\" font-size=\"12\" "
      "transform=\"rotate(-90 14 {0})\">{1}</text>\n",
      num(f.top + f.height / 2), xml_escape(y_label));
}

Frame plot_frame(const PlotOptions& options, double x0, double x1, double y0, double y1) {
  widen(x0, x1);
  widen(y0, y1);
  const double left = 66.0;
  const double top = 30.0;
  return Frame{left,
               top,
               std::max(options.width_px - left - 18.0, 10.0),
               std::max(options.height_px - top - 44.0, 10.0),
               x0,
               x1,
               y0,
               y1};
}

// Advance widths of DejaVu Sans in em (its hmtx table / 2048), for the characters the pictures
// print; others count as a wide lowercase letter.
double advance_em(char32_t c) {
  if (c >= '0' && c <= '9') return 0.637;
  if (c >= 'a' && c <= 'z') {
    static constexpr std::array<double, 26> kLower = {
        0.613, 0.635, 0.550, 0.635, 0.615, 0.352, 0.635, 0.634, 0.278, 0.278, 0.579, 0.278, 0.974,
        0.634, 0.612, 0.635, 0.635, 0.411, 0.521, 0.392, 0.634, 0.592, 0.818, 0.592, 0.592, 0.525};
    return kLower[static_cast<std::size_t>(c - 'a')];
  }
  if (c >= 'A' && c <= 'Z') {
    static constexpr std::array<double, 26> kUpper = {
        0.684, 0.686, 0.698, 0.770, 0.632, 0.575, 0.775, 0.752, 0.295, 0.295, 0.656, 0.557, 0.863,
        0.748, 0.787, 0.603, 0.787, 0.695, 0.635, 0.611, 0.732, 0.684, 0.989, 0.685, 0.611, 0.685};
    return kUpper[static_cast<std::size_t>(c - 'A')];
  }
  switch (c) {
    case ' ':
    case '.':
    case ',': return 0.318;
    case ':':
    case ';': return 0.337;
    case '(':
    case ')':
    case '[':
    case ']': return 0.390;
    case '-': return 0.361;
    case '/':
    case '\\': return 0.337;
    case '\'': return 0.275;
    case '"': return 0.460;
    case '_': return 0.500;
    case '=':
    case '+':
    case '<':
    case '>':
    case '~': return 0.838;
    case '%': return 0.950;
    case '&': return 0.780;
    case '#': return 0.838;
    case '*': return 0.500;
    case '!':
    case '|': return 0.400;
    case 0xB0: return 0.500;  // degree sign
    default: return 0.700;
  }
}

}  // namespace

double estimated_text_width_px(std::string_view text, double font_size_px, bool bold) {
  double em = 0.0;
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    char32_t c = b;
    std::size_t len = 1;
    if (b >= 0xF0) {
      len = 4;
    } else if (b >= 0xE0) {
      len = 3;
    } else if (b >= 0xC0) {
      len = 2;
      if (i + 1 < text.size())
        c = static_cast<char32_t>(((b & 0x1Fu) << 6) | (static_cast<unsigned char>(text[i + 1]) & 0x3Fu));
    }
    if (len > 1 && len != 2) c = 0xFFFF;  // outside the table: counted wide
    em += advance_em(c);
    i += len;
  }
  return em * font_size_px * (bold ? 1.10 : 1.0) * 1.05;
}

std::vector<std::string> wrap_text(std::string_view text, double font_size_px, double max_width_px,
                                   bool bold) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t space = text.find(' ', at);
    const std::string_view word =
        text.substr(at, space == std::string_view::npos ? std::string_view::npos : space - at);
    at = space == std::string_view::npos ? text.size() : space + 1;
    if (word.empty()) continue;
    const std::string candidate = line.empty() ? std::string(word) : line + " " + std::string(word);
    if (line.empty() || estimated_text_width_px(candidate, font_size_px, bold) <= max_width_px) {
      line = candidate;
    } else {
      lines.push_back(line);
      line = std::string(word);
    }
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

std::string xml_escape(std::string_view bytes) {
  // Names in titles and captions are bytes; SVG and HTML are UTF-8 text (name_text, the one rule).
  const std::string text = name_text(bytes);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default:
        // XML 1.0 has no form for the other control bytes (not even &#1;): a file or joint name
        // holding one would make the whole SVG or page malformed. Shown as \xNN, as in messages.
        if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == '\x7f') {
          out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
        } else {
          out += c;
        }
    }
  }
  return out;
}

const char* view_name(View view) noexcept {
  switch (view) {
    case View::kFront: return "front";
    case View::kSide: return "side";
    case View::kAuto: break;
  }
  return "auto";
}

std::optional<View> parse_view(std::string_view text) noexcept {
  if (text == "auto") return View::kAuto;
  if (text == "front") return View::kFront;
  if (text == "side") return View::kSide;
  return std::nullopt;
}

View resolve_view(const PoseTrack& track, View requested) noexcept {
  if (requested != View::kAuto) return requested;
  if (track.points.empty()) return View::kFront;
  double min_x = std::numeric_limits<double>::infinity();
  double max_x = -min_x;
  double min_z = min_x;
  double max_z = -min_x;
  for (const Vec3& p : track.points) {
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_z = std::min(min_z, p.z);
    max_z = std::max(max_z, p.z);
  }
  return max_x - min_x >= max_z - min_z ? View::kFront : View::kSide;
}

double view_horizontal(View view, const Vec3& p) noexcept { return view == View::kSide ? -p.z : p.x; }

std::vector<Bone> detail::skeleton_bones_unchecked(const Skeleton& skeleton) {
  const auto& joints = skeleton.joints;
  std::vector<BodySide> sides(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    sides[j] = detail::name_side(skeleton, joints[j].name).first;
    // A joint without a side of its own (e.g. a finger whose twin is named differently) takes
    // its parent's, so a whole limb has one colour while the spine, whose parents are all
    // centre, stays centre.
    if (sides[j] == BodySide::kCentre && joints[j].parent >= 0) {
      sides[j] = sides[static_cast<std::size_t>(joints[j].parent)];
    }
  }
  std::vector<Bone> bones;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].parent >= 0) {
      bones.push_back({static_cast<std::size_t>(joints[j].parent), j, sides[j]});
    }
  }
  std::size_t site = joints.size();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    for (std::size_t e = 0; e < joints[j].end_sites.size(); ++e) bones.push_back({j, site++, sides[j]});
  }
  return bones;
}

Result<std::vector<Bone>> skeleton_bones(const Skeleton& skeleton) {
  if (auto ok = detail::check_skeleton_alone(skeleton, "skeleton"); !ok) return std::unexpected(ok.error());
  return detail::skeleton_bones_unchecked(skeleton);
}

Result<std::string> key_strip_svg(const PoseTrack& track, std::span<const StripPose> poses,
                                  const KeyStripOptions& options) {
  if (poses.empty()) return fail(ErrorCode::kInvalidArgument, "", 0, 0, "no poses to draw");
  if (track.points_per_frame == 0 || track.points.size() != track.frames * track.points_per_frame ||
      track.root >= track.points_per_frame) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "empty or inconsistent pose track");
  }
  for (const StripPose& p : poses) {
    if (p.row >= track.frames) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("pose row {} is outside the {} frames of the track", p.row, track.frames));
    }
  }
  const View view = resolve_view(track, options.view);
  // One scale for all poses: the vertical extent and the widest root-relative reach over the whole
  // motion, not just the keys, so a pose's size in the strip compares with every other's.
  double min_y = std::numeric_limits<double>::infinity();
  double max_y = -min_y;
  double half_w = 0.0;
  for (std::size_t f = 0; f < track.frames; ++f) {
    const auto pts = track.frame(f);
    const double root_h = view_horizontal(view, pts[track.root]);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec3& p = pts[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                    fmt::format("frame {} of the pose track has a non-finite position", f));
      }
      if (i < track.root) continue;  // the undrawn chain above the centring joint
      min_y = std::min(min_y, p.y);
      max_y = std::max(max_y, p.y);
      half_w = std::max(half_w, std::abs(view_horizontal(view, p) - root_h));
    }
  }
  const double extent = std::max(max_y - min_y, 1e-9);
  const double fig_h = std::max(options.figure_height_px, 10.0);
  const double scale = fig_h / extent;  // pixels per skeleton unit
  // A cell is as wide as the widest reach and its longest label ("frame N", "T s") need.
  double label_w = 0.0;
  for (const StripPose& p : poses) {
    label_w = std::max({label_w,
                        estimated_text_width_px(fmt::format("frame {}", p.file_frame), kFrameLabelPx, true),
                        estimated_text_width_px(fmt::format("{:.3f} s", p.time_s), kTimeLabelPx)});
  }
  const double cell_w = std::max({2.0 * half_w * scale + 16.0, 92.0, label_w + 10.0});
  const double label_h = 40.0;
  const double cell_h = 14.0 + fig_h + label_h;
  const double margin = 16.0;
  const std::size_t per_row = options.per_row == 0 ? poses.size() : options.per_row;
  const std::size_t cols = std::min(per_row, poses.size());
  const std::size_t rows = (poses.size() + per_row - 1) / per_row;
  const std::string caption = fmt::format(
      "{} view, up {}; each pose centred on its own centring joint's horizontal position; ground = lowest point "
      "over the motion; one scale for all poses ({} px per unit); blue = left, red = right",
      view_name(view), up_axis_name(track.up), fmt::format("{:.3g}", scale));
  // The title and the caption wrap to the poses' width; a word longer than a line (a long file
  // name) widens the strip instead.
  double width = std::max(2 * margin + static_cast<double>(cols) * cell_w, 420.0);
  std::vector<std::string> title_lines;
  std::vector<std::string> caption_lines;
  for (int pass = 0; pass < 2; ++pass) {
    double widest = 0.0;
    title_lines = options.title.empty() ? std::vector<std::string>{}
                                        : wrap_text(options.title, kTitlePx, width - 2 * margin, true);
    caption_lines = wrap_text(caption, kCaptionPx, width - 2 * margin);
    for (const auto& l : title_lines) widest = std::max(widest, estimated_text_width_px(l, kTitlePx, true));
    for (const auto& l : caption_lines) widest = std::max(widest, estimated_text_width_px(l, kCaptionPx));
    if (widest <= width - 2 * margin) break;
    width = std::ceil(widest + 2 * margin);  // the second pass wraps to the widened strip
  }
  const double title_line_h = 19.0;
  const double caption_line_h = 14.0;
  const double title_h =
      title_lines.empty() ? 0.0 : static_cast<double>(title_lines.size()) * title_line_h + 7.0;
  const double caption_h = static_cast<double>(caption_lines.size()) * caption_line_h + 20.0;
  const double height = margin + title_h + static_cast<double>(rows) * cell_h + caption_h;

  std::string svg = svg_open(width, height);
  svg += fmt::format("<g class=\"key-strip\" data-view=\"{}\" data-up=\"{}\" data-scale=\"{}\">\n",
                     view_name(view), up_axis_name(track.up), fmt::format("{:.6g}", scale));
  // One <text> per title or caption, one <tspan> per line, so a reader finds it whole.
  const auto lines_text = [&](const char* cls, const std::vector<std::string>& lines, double y, double line_h,
                              const char* attributes) {
    std::string t =
        fmt::format("<text class=\"{}\" x=\"{}\" y=\"{}\" {}>", cls, num(margin), num(y), attributes);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      t += fmt::format("<tspan x=\"{}\" dy=\"{}\">{}</tspan>", num(margin), i == 0 ? "0" : num(line_h),
                       xml_escape(lines[i]));
    }
    return t + "</text>\n";
  };
  if (!title_lines.empty()) {
    svg += lines_text("strip-title", title_lines, margin + 12, title_line_h,
                      "font-size=\"15\" font-weight=\"bold\"");
  }
  for (std::size_t r = 0; r < rows; ++r) {
    const double ground = margin + title_h + static_cast<double>(r) * cell_h + 14.0 + fig_h;
    svg += fmt::format(
        "<line class=\"ground\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#9a8f7a\" stroke-width=\"2\"/>\n",
        num(margin), num(ground), num(width - margin));
  }
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const StripPose& pose = poses[i];
    const std::size_t r = i / per_row;
    const std::size_t c = i % per_row;
    const double cx = margin + (static_cast<double>(c) + 0.5) * cell_w;
    const double ground = margin + title_h + static_cast<double>(r) * cell_h + 14.0 + fig_h;
    const auto pts = track.frame(pose.row);
    const double root_h = view_horizontal(view, pts[track.root]);
    auto sx = [&](const Vec3& p) { return cx + (view_horizontal(view, p) - root_h) * scale; };
    auto sy = [&](const Vec3& p) { return ground - (p.y - min_y) * scale; };
    svg += fmt::format("<g class=\"pose\" data-frame=\"{}\" data-row=\"{}\">\n", pose.file_frame, pose.row);
    // Centre bones first, then the limbs on top, one path per side.
    for (BodySide side : {BodySide::kCentre, BodySide::kLeft, BodySide::kRight}) {
      std::string d;
      for (const Bone& b : track.bones) {
        if (b.side != side || b.from >= pts.size() || b.to >= pts.size()) continue;
        d += fmt::format("M{} {}L{} {}", num(sx(pts[b.from])), num(sy(pts[b.from])), num(sx(pts[b.to])),
                         num(sy(pts[b.to])));
      }
      if (d.empty()) continue;
      svg += fmt::format(
          "<path class=\"bones\" d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2.2\" "
          "stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
          d, side_colour(side));
    }
    svg += fmt::format("<circle class=\"root\" cx=\"{}\" cy=\"{}\" r=\"2.5\" fill=\"{}\"/>\n",
                       num(sx(pts[track.root])), num(sy(pts[track.root])), kCentreColour);
    svg += fmt::format(
        "<text class=\"frame-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"12\" "
        "font-weight=\"bold\">frame {}</text>\n",
        num(cx), num(ground + 16), pose.file_frame);
    svg += fmt::format(
        "<text class=\"time-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\" "
        "fill=\"#555555\">{:.3f} s</text>\n",
        num(cx), num(ground + 31), pose.time_s);
    svg += "</g>\n";
  }
  svg += lines_text("caption", caption_lines,
                    height - 14 - static_cast<double>(caption_lines.size() - 1) * caption_line_h,
                    caption_line_h, "font-size=\"11\" fill=\"#555555\"");
  svg += "</g>\n</svg>\n";
  return svg;
}

Result<std::string> line_plot_svg(const LinePlot& plot, const PlotOptions& options) {
  if (plot.y.size() != plot.x.size()) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("plot.y holds {} values, plot.x {}: one y per x", plot.y.size(), plot.x.size()));
  }
  for (std::size_t i = 0; i < plot.more.size(); ++i) {
    if (plot.more[i].y.size() != plot.x.size()) {
      return fail(ErrorCode::kMismatch, "", 0, 0,
                  fmt::format("plot.more[{}].y holds {} values, plot.x {}: one y per x", i,
                              plot.more[i].y.size(), plot.x.size()));
    }
  }
  static constexpr std::array<const char*, 4> kSeriesPalette = {"#c62828", "#2e7d32", "#6a1b9a", "#ef6c00"};
  struct Line {
    std::string name;
    std::span<const double> y;
    std::string colour;
  };
  std::vector<Line> lines;
  lines.push_back({plot.name, plot.y, "#1f5fb4"});
  for (std::size_t i = 0; i < plot.more.size(); ++i) {
    const LineSeries& m = plot.more[i];
    lines.push_back({m.name, m.y, m.colour.empty() ? kSeriesPalette[i % kSeriesPalette.size()] : m.colour});
  }
  double x0 = std::numeric_limits<double>::infinity();
  double x1 = -x0;
  double y0 = x0;
  double y1 = -x0;
  for (const Line& line : lines) {
    const std::size_t n = std::min(plot.x.size(), line.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(plot.x[i]) || !std::isfinite(line.y[i])) continue;
      x0 = std::min(x0, plot.x[i]);
      x1 = std::max(x1, plot.x[i]);
      y0 = std::min(y0, line.y[i]);
      y1 = std::max(y1, line.y[i]);
    }
  }
  if (plot.threshold && std::isfinite(*plot.threshold)) {
    y0 = std::min(y0, *plot.threshold);
    y1 = std::max(y1, *plot.threshold);
  }
  if (std::isfinite(y0) && std::isfinite(y1)) {
    const double pad = (y1 - y0) * 0.06;
    y0 = plot.y_from_zero && y0 >= 0 ? 0.0 : y0 - pad;
    y1 += pad;
  }
  const Frame f = plot_frame(options, x0, x1, y0, y1);
  std::string svg = svg_open(options.width_px, options.height_px);
  svg += "<g class=\"line-plot\">\n";
  axes(svg, f, plot.x_label, plot.y_label, plot.title, options);
  std::string marks;
  for (double m : plot.markers_x) {
    if (!std::isfinite(m) || m < f.x0 || m > f.x1) continue;
    marks += fmt::format("<line class=\"key-mark\" x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n",
                         num(f.px(m)), num(f.top), num(f.top + f.height));
  }
  if (!marks.empty()) {
    svg +=
        "<g class=\"key-marks\" stroke=\"#f0a030\" stroke-width=\"1\" opacity=\"0.8\">\n" + marks + "</g>\n";
  }
  bool legend = false;
  for (const Line& line : lines) {
    const std::size_t n = std::min(plot.x.size(), line.y.size());
    std::string d;
    bool pen_down = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(plot.x[i]) || !std::isfinite(line.y[i])) {
        pen_down = false;
        continue;
      }
      d += fmt::format("{}{} {}", pen_down ? "L" : "M", num(f.px(plot.x[i])), num(f.py(line.y[i])));
      pen_down = true;
    }
    legend = legend || !line.name.empty();
    if (d.empty()) continue;
    svg += fmt::format(
        "<path class=\"series\"{} d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" "
        "stroke-linejoin=\"round\"/>\n",
        line.name.empty() ? std::string() : fmt::format(" data-series=\"{}\"", xml_escape(line.name)), d,
        line.colour);
  }
  if (legend) {
    // Top right, inside the plot area, one swatch and name per line.
    svg += "<g class=\"legend\" font-size=\"11\" fill=\"#222222\">\n";
    double ly = f.top + 14.0;
    const double lx = f.left + f.width - 150.0;
    const auto named =
        std::count_if(lines.begin(), lines.end(), [](const Line& l) { return !l.name.empty(); });
    // A light box behind the names keeps them readable where a line passes under them.
    svg += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"142\" height=\"{}\" fill=\"#ffffff\" opacity=\"0.85\"/>\n",
        num(lx - 6), num(f.top + 3), num(16.0 * static_cast<double>(named) + 4.0));
    for (const Line& line : lines) {
      if (line.name.empty()) continue;
      svg += fmt::format(
          "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"3\" fill=\"{}\"/><text class=\"legend-label\" x=\"{}\" "
          "y=\"{}\">{}</text>\n",
          num(lx), num(ly - 5), line.colour, num(lx + 20), num(ly), xml_escape(line.name));
      ly += 16.0;
    }
    svg += "</g>\n";
  }
  if (plot.threshold && std::isfinite(*plot.threshold)) {
    const double y = f.py(*plot.threshold);
    svg += fmt::format(
        "<line class=\"threshold\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#c62828\" "
        "stroke-width=\"1.2\" stroke-dasharray=\"6 4\"/>\n",
        num(f.left), num(y), num(f.left + f.width));
    svg += fmt::format(
        "<text class=\"threshold-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"11\" "
        "fill=\"#c62828\">{}</text>\n",
        num(f.left + f.width - 4), num(y - 4), xml_escape(plot.threshold_label));
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

Result<std::vector<double>> similarity_to_current_key(const FeatureMatrix& features,
                                                      std::span<const std::size_t> key_rows) {
  if (auto ok = check_features(features); !ok) return std::unexpected(ok.error());
  if (key_rows.empty() || key_rows.front() != 0) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "key_rows must start at row 0");
  }
  for (std::size_t k = 0; k < key_rows.size(); ++k) {
    if (key_rows[k] >= features.rows) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("key_rows[{}] = {} is out of range: the features have {} rows", k, key_rows[k],
                              features.rows));
    }
    if (k > 0 && key_rows[k] <= key_rows[k - 1]) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("key_rows must be sorted and unique: key_rows[{}] = {} follows {}", k,
                              key_rows[k], key_rows[k - 1]));
    }
  }
  std::vector<double> out(features.rows, 1.0);
  std::size_t next = 0;  // index of the first key > r (keys before it are behind r)
  std::size_t current = 0;
  for (std::size_t r = 0; r < features.rows; ++r) {
    // Step 4 compares row r with the key found before it; r itself becomes current afterwards.
    while (next < key_rows.size() && key_rows[next] < r) current = key_rows[next++];
    if (r == 0) continue;
    out[r] = *cosine_similarity(features.row(current), features.row(r));  // rows of one matrix: same size
  }
  return out;
}

namespace {

std::vector<double> as_x(std::span<const std::size_t> file_frames) {
  std::vector<double> x(file_frames.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(file_frames[i]);
  return x;
}

// The file frames of the key rows; kInvalidArgument for a row past file_frames.
Result<std::vector<double>> key_x(std::span<const std::size_t> file_frames,
                                  std::span<const std::size_t> key_rows) {
  std::vector<double> x;
  x.reserve(key_rows.size());
  for (std::size_t i = 0; i < key_rows.size(); ++i) {
    if (key_rows[i] >= file_frames.size()) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("key_rows[{}] = {} is out of range: file_frames holds {} frames", i,
                              key_rows[i], file_frames.size()));
    }
    x.push_back(static_cast<double>(file_frames[key_rows[i]]));
  }
  return x;
}

}  // namespace

Result<std::string> similarity_plot_svg(std::span<const double> similarity,
                                        std::span<const std::size_t> file_frames,
                                        std::span<const std::size_t> key_rows, std::optional<double> alpha,
                                        const PlotOptions& options) {
  if (file_frames.size() != similarity.size()) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("file_frames holds {} frames, similarity {} values: one frame per value",
                            file_frames.size(), similarity.size()));
  }
  auto markers = key_x(file_frames, key_rows);
  if (!markers) return std::unexpected(markers.error());
  LinePlot plot;
  plot.title = "Cosine similarity to the current key (paper Eq. 1); keys marked";
  plot.x_label = "frame (file numbering)";
  plot.y_label = "similarity";
  plot.x = as_x(file_frames);
  plot.y.assign(similarity.begin(), similarity.end());
  plot.markers_x = std::move(*markers);
  plot.threshold = alpha;
  if (alpha) plot.threshold_label = fmt::format("alpha = {}", *alpha);
  return line_plot_svg(plot, options);
}

Result<std::string> position_error_plot_svg(std::span<const double> frame_mean_cm,
                                            std::span<const double> frame_max_cm,
                                            std::span<const std::size_t> file_frames,
                                            std::span<const std::size_t> key_rows,
                                            const PlotOptions& options) {
  if (frame_max_cm.size() != frame_mean_cm.size() || file_frames.size() != frame_mean_cm.size()) {
    return fail(
        ErrorCode::kMismatch, "", 0, 0,
        fmt::format("frame_mean_cm, frame_max_cm and file_frames hold {}, {} and {} values: one per frame",
                    frame_mean_cm.size(), frame_max_cm.size(), file_frames.size()));
  }
  auto markers = key_x(file_frames, key_rows);
  if (!markers) return std::unexpected(markers.error());
  LinePlot plot;
  plot.title = "Joint position error per frame after forward kinematics; keys marked";
  plot.x_label = "frame (file numbering)";
  plot.y_label = "position error (cm)";
  plot.x = as_x(file_frames);
  plot.y.assign(frame_mean_cm.begin(), frame_mean_cm.end());
  plot.name = "mean over joints";
  plot.more.push_back(
      {"max over joints", std::vector<double>(frame_max_cm.begin(), frame_max_cm.end()), "#c62828"});
  plot.markers_x = std::move(*markers);
  plot.y_from_zero = true;
  return line_plot_svg(plot, options);
}

std::string method_comparison_svg(std::span<const MethodSeries> series, const std::string& y_label,
                                  const PlotOptions& options) {
  static constexpr std::array<const char*, 8> kPalette = {"#1f5fb4", "#c62828", "#2e7d32", "#ef6c00",
                                                          "#6a1b9a", "#00838f", "#5d4037", "#ad1457"};
  double x0 = std::numeric_limits<double>::infinity();
  double x1 = -x0;
  double y0 = 0.0;  // errors are >= 0: the axis starts at zero so lines compare by height
  double y1 = -x0;
  for (const MethodSeries& s : series) {
    for (const auto& [k, e] : s.points) {
      if (!std::isfinite(k) || !std::isfinite(e)) continue;
      x0 = std::min(x0, k);
      x1 = std::max(x1, k);
      y0 = std::min(y0, e);
      y1 = std::max(y1, e);
    }
  }
  if (std::isfinite(y1)) y1 += (y1 - y0) * 0.06;
  const Frame f = plot_frame(options, x0, x1, y0, y1);
  std::string svg = svg_open(options.width_px, options.height_px);
  svg += "<g class=\"comparison-plot\">\n";
  axes(svg, f, "number of keys", y_label, "Error against number of keys, per method", options);
  for (std::size_t i = 0; i < series.size(); ++i) {
    const char* colour = kPalette[i % kPalette.size()];
    std::vector<std::pair<double, double>> pts;
    for (const auto& pt : series[i].points) {
      if (std::isfinite(pt.first) && std::isfinite(pt.second)) pts.push_back(pt);
    }
    std::sort(pts.begin(), pts.end());
    std::string d;
    std::string dots;
    for (const auto& [k, e] : pts) {
      d += fmt::format("{}{} {}", d.empty() ? "M" : "L", num(f.px(k)), num(f.py(e)));
      dots += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"3\"/>", num(f.px(k)), num(f.py(e)));
    }
    svg += fmt::format("<g class=\"method\" data-method=\"{}\" fill=\"{}\">\n", xml_escape(series[i].method),
                       colour);
    if (!d.empty()) {
      svg += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\"/>\n", d, colour);
    }
    svg += dots + "\n";
    const double ly = f.top + 14.0 + 16.0 * static_cast<double>(i);
    const double lx = f.left + f.width - 150.0;
    svg += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"4\"/><text class=\"legend\" x=\"{}\" y=\"{}\" "
        "font-size=\"11\" fill=\"#222222\">{}</text>\n",
        num(lx), num(ly - 5), num(lx + 20), num(ly), xml_escape(series[i].method));
    svg += "</g>\n";
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

Result<std::string> extraction_strip_svg(const Extraction& ex, const KeyStripOptions& options) {
  auto up = resolve_up(ex.analysed, UpRequest::kAuto);
  if (!up) return std::unexpected(up.error());
  auto track = pose_track(ex.analysed, {}, up->up);
  if (!track) return std::unexpected(track.error());
  std::vector<StripPose> poses;
  for (std::size_t k : ex.selection.keys) {
    const std::size_t f = ex.file_frame(k);
    poses.push_back({k, f, static_cast<double>(f) * ex.analysed.frame_time});
  }
  return key_strip_svg(*track, poses, options);
}

}  // namespace keypose
