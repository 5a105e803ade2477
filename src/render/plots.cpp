// Line plots (keypose/plots.h): SVG written by hand (no library), so the output is small,
// deterministic and readable by rsvg-convert and every browser.

#include "keypose/plots.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "keypose/svg_text.h"
#include "svg_writer.h"

namespace keypose {

namespace {

using detail::svg_number;
using detail::svg_open;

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
      svg_number(f.left), xml_escape(title));
  const double xs = nice_step(f.x1 - f.x0, 8);
  const double ys = nice_step(f.y1 - f.y0, 5);
  svg += "<g class=\"grid\" stroke=\"#e2e2e2\" stroke-width=\"1\">\n";
  std::string labels;
  for (double x = std::ceil(f.x0 / xs - 1e-9) * xs; x <= f.x1 + xs * 1e-9; x += xs) {
    const double p = f.px(x);
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n", svg_number(p),
                       svg_number(f.top), svg_number(f.top + f.height));
    labels += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", svg_number(p),
                          svg_number(f.top + f.height + 14), tick_label(x, xs));
  }
  for (double y = std::ceil(f.y0 / ys - 1e-9) * ys; y <= f.y1 + ys * 1e-9; y += ys) {
    const double p = f.py(y);
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>\n", svg_number(f.left),
                       svg_number(p), svg_number(f.left + f.width));
    labels += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n", svg_number(f.left - 5),
                          svg_number(p + 4), tick_label(y, ys));
  }
  svg += "</g>\n<g class=\"tick-labels\" font-size=\"11\" fill=\"#444444\">\n" + labels + "</g>\n";
  svg += fmt::format(
      "<rect class=\"plot-area\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888888\" "
      "data-x-range=\"{:.9g} {:.9g}\" data-y-range=\"{:.9g} {:.9g}\"/>\n",
      svg_number(f.left), svg_number(f.top), svg_number(f.width), svg_number(f.height), f.x0, f.x1, f.y0,
      f.y1);
  svg += fmt::format(
      "<text class=\"x-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"12\">{}</text>\n",
      svg_number(f.left + f.width / 2), svg_number(options.height_px - 6), xml_escape(x_label));
  svg += fmt::format(
      "<text class=\"y-label\" x=\"14\" y=\"{0}\" text-anchor=\"middle\" font-size=\"12\" "
      "transform=\"rotate(-90 14 {0})\">{1}</text>\n",
      svg_number(f.top + f.height / 2), xml_escape(y_label));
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

}  // namespace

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
                         svg_number(f.px(m)), svg_number(f.top), svg_number(f.top + f.height));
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
      d += fmt::format("{}{} {}", pen_down ? "L" : "M", svg_number(f.px(plot.x[i])),
                       svg_number(f.py(line.y[i])));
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
        svg_number(lx - 6), svg_number(f.top + 3), svg_number(16.0 * static_cast<double>(named) + 4.0));
    for (const Line& line : lines) {
      if (line.name.empty()) continue;
      svg += fmt::format(
          "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"3\" fill=\"{}\"/><text class=\"legend-label\" x=\"{}\" "
          "y=\"{}\">{}</text>\n",
          svg_number(lx), svg_number(ly - 5), line.colour, svg_number(lx + 20), svg_number(ly),
          xml_escape(line.name));
      ly += 16.0;
    }
    svg += "</g>\n";
  }
  if (plot.threshold && std::isfinite(*plot.threshold)) {
    const double y = f.py(*plot.threshold);
    svg += fmt::format(
        "<line class=\"threshold\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#c62828\" "
        "stroke-width=\"1.2\" stroke-dasharray=\"6 4\"/>\n",
        svg_number(f.left), svg_number(y), svg_number(f.left + f.width));
    svg += fmt::format(
        "<text class=\"threshold-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"11\" "
        "fill=\"#c62828\">{}</text>\n",
        svg_number(f.left + f.width - 4), svg_number(y - 4), xml_escape(plot.threshold_label));
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

namespace {

// A plot over the file's frames with the keys marked: x the file frames, y the values, the title
// and y axis as given; kInvalidArgument for a key row past file_frames.
Result<LinePlot> frames_plot(std::span<const std::size_t> file_frames, std::span<const std::size_t> key_rows,
                             std::span<const double> values, std::string title, std::string y_label) {
  LinePlot plot;
  plot.markers_x.reserve(key_rows.size());
  for (std::size_t i = 0; i < key_rows.size(); ++i) {
    if (key_rows[i] >= file_frames.size()) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("key_rows[{}] = {} is out of range: file_frames holds {} frames", i,
                              key_rows[i], file_frames.size()));
    }
    plot.markers_x.push_back(static_cast<double>(file_frames[key_rows[i]]));
  }
  plot.title = std::move(title);
  plot.x_label = "frame (file numbering)";
  plot.y_label = std::move(y_label);
  plot.x.assign(file_frames.begin(), file_frames.end());
  plot.y.assign(values.begin(), values.end());
  return plot;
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
  auto plot = frames_plot(file_frames, key_rows, similarity,
                          "Cosine similarity to the current key (paper Eq. 1); keys marked", "similarity");
  if (!plot) return std::unexpected(plot.error());
  plot->threshold = alpha;
  if (alpha) plot->threshold_label = fmt::format("alpha = {}", *alpha);
  return line_plot_svg(*plot, options);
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
  auto plot = frames_plot(file_frames, key_rows, frame_mean_cm,
                          "Joint position error per frame after forward kinematics; keys marked",
                          "position error (cm)");
  if (!plot) return std::unexpected(plot.error());
  plot->name = "mean over joints";
  plot->more.push_back(
      {"max over joints", std::vector<double>(frame_max_cm.begin(), frame_max_cm.end()), "#c62828"});
  plot->y_from_zero = true;
  return line_plot_svg(*plot, options);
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
      d += fmt::format("{}{} {}", d.empty() ? "M" : "L", svg_number(f.px(k)), svg_number(f.py(e)));
      dots += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"3\"/>", svg_number(f.px(k)), svg_number(f.py(e)));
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
        svg_number(lx), svg_number(ly - 5), svg_number(lx + 20), svg_number(ly),
        xml_escape(series[i].method));
    svg += "</g>\n";
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

}  // namespace keypose
