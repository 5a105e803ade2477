#pragma once
// Line plots as hand-written SVG: the similarity to the current key, the per-frame position
// error, and error against key count per method. Part of keypose_render (keypose/render.h
// includes it).

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "keypose/error.h"

namespace keypose {

/// Size of a plot.
struct PlotOptions {
  double width_px = 820.0;
  double height_px = 260.0;
};

/// A further line of a LinePlot, over the same x.
struct LineSeries {
  std::string name;  ///< legend text; also data-series="name" on its path
  std::vector<double> y;
  std::string colour;  ///< CSS colour; empty: the next of a fixed palette
};

/// A line plot: y over x, vertical markers (e.g. the keys), an optional horizontal threshold.
/// The plot area rect carries data-x-range="x0 x1" and data-y-range="y0 y1" (the data range of
/// its left/right and bottom/top edges), so a reader can map the drawn points back to values.
struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<double> x;  ///< same size as y; non-finite y values break the line
  std::vector<double> y;
  std::vector<double> markers_x;  ///< drawn as thin vertical lines with class "key-mark"
  std::optional<double> threshold;
  std::string threshold_label;   ///< e.g. "alpha = 0.95"
  std::string name;              ///< legend text of y; a legend is drawn when any line is named
  std::vector<LineSeries> more;  ///< further lines over x (non-finite values break them too)
  bool y_from_zero = false;      ///< start the y axis at 0 (errors, so heights compare)
};

/// SVG of a line plot with axes, ticks and labels. An empty plot draws only its frame and title.
/// kMismatch when plot.y or a plot.more[i].y does not hold one value per plot.x.
Result<std::string> line_plot_svg(const LinePlot& plot, const PlotOptions& options = {});

/// Similarity over the file's frame numbers, alpha (when the method has one) as a dashed line,
/// keys marked. file_frames[r] is the file frame of row r. kMismatch when file_frames does not
/// hold one frame per value of similarity, kInvalidArgument when a key row is >= that size.
Result<std::string> similarity_plot_svg(std::span<const double> similarity,
                                        std::span<const std::size_t> file_frames,
                                        std::span<const std::size_t> key_rows, std::optional<double> alpha,
                                        const PlotOptions& options = {});

/// The per-frame position error of keypose::position_error (frame_mean_cm, frame_max_cm: mean
/// and max over the joints of each frame, centimetres) over the file's frame numbers: two lines,
/// data-series="mean over joints" and "max over joints", with a legend, the y axis in cm from 0, the keys
/// marked. kMismatch unless frame_mean_cm, frame_max_cm and file_frames have one value per analysed frame,
/// kInvalidArgument when a key row is >= that count.
Result<std::string> position_error_plot_svg(std::span<const double> frame_mean_cm,
                                            std::span<const double> frame_max_cm,
                                            std::span<const std::size_t> file_frames,
                                            std::span<const std::size_t> key_rows,
                                            const PlotOptions& options = {});

/// One method's error at several key counts, for comparing methods.
struct MethodSeries {
  std::string method;
  std::vector<std::pair<double, double>> points;  ///< (key count, error), any order
};

/// Error against number of keys, one coloured line with dots per method and a legend.
std::string method_comparison_svg(std::span<const MethodSeries> series, const std::string& y_label,
                                  const PlotOptions& options = {});

}  // namespace keypose
