#pragma once
// Pictures of a motion and of an extraction, as hand-written SVG text: the key poses side by side
// as stick figures (the paper's Figures 2-6 show key poses this way), and line plots of the
// similarity to the current key, of the per-frame reconstruction error, and of error against key
// count per method. Drawing lives in the keypose_render target, never in the core library.
//
// Axes: BVH is Y-up. The front view looks along -Z (screen right = +X, up = +Y); the side view
// looks along -X from +X (screen right = -Z, up = +Y). Positions are in skeleton units.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/motion.h"

namespace keypose {

/// Which side of the body a bone is on, for colouring (left and right limbs told apart).
enum class BodySide : std::int8_t { kLeft = -1, kCentre = 0, kRight = 1 };

/// One bone of a stick figure: two point indices into a frame of a PoseTrack.
struct Bone {
  std::size_t from = 0;  ///< the parent joint's point
  std::size_t to = 0;    ///< the child joint's or End Site's point
  BodySide side = BodySide::kCentre;
};

/// World positions of the frames of a motion in the flat forward-kinematics layout: per frame,
/// one point per joint (skeleton order), then one per End Site (joint order, file order within
/// a joint). Skeleton units.
struct PoseTrack {
  std::size_t points_per_frame = 0;
  std::size_t frames = 0;
  std::vector<Vec3> points;  ///< frames * points_per_frame
  std::vector<Bone> bones;   ///< parent -> child and joint -> End Site segments
  std::size_t root = 0;      ///< point whose horizontal position centres a pose in the strip

  /// The points of frame f. Precondition: f < frames.
  [[nodiscard]] std::span<const Vec3> frame(std::size_t f) const noexcept {
    return {points.data() + f * points_per_frame, points_per_frame};
  }
};

/// The bones of a skeleton in the PoseTrack layout. A bone's side comes from its child joint's
/// name: a Left/left/L/l prefix whose Right/right/R/r counterpart also names a joint (and the
/// mirror), so "lfemur" is left when "rfemur" exists but "lowerback" is centre.
std::vector<Bone> skeleton_bones(const Skeleton& skeleton);

/// Called as work proceeds: (frames done, frames in total).
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Forward kinematics of every frame of motion (keypose::forward_kinematics). progress, when set,
/// is called every few hundred frames and at the end.
PoseTrack pose_track(const Motion& motion, const ProgressFn& progress = {});

/// Camera of the stick figures.
enum class View : std::uint8_t { kAuto, kFront, kSide };
/// "auto", "front", "side".
const char* view_name(View view) noexcept;
/// Inverse of view_name; nullopt for any other text.
std::optional<View> parse_view(std::string_view text) noexcept;
/// The view to draw with: requested unless kAuto. kAuto picks front when the X extent of every
/// point over every frame (the motion's spread, travel included) is at least its Z extent, else
/// side, so the camera looks across the larger horizontal spread. An empty track gives kFront.
View resolve_view(const PoseTrack& track, View requested) noexcept;
/// Horizontal screen coordinate of p in a resolved view (front: x, side: -z).
double view_horizontal(View view, const Vec3& p) noexcept;

/// One pose of the strip: the track frame to draw and what to write under it.
struct StripPose {
  std::size_t row = 0;         ///< frame of the PoseTrack (analysed frame)
  std::size_t file_frame = 0;  ///< 0-based frame number in the file, printed under the pose
  double time_s = 0.0;         ///< time of that frame in the file, seconds
};

/// How the key-pose strip is laid out.
struct KeyStripOptions {
  View view = View::kAuto;
  double figure_height_px = 160.0;  ///< pixels for the motion's whole vertical extent (one scale)
  std::size_t per_row = 10;         ///< poses per row before wrapping; 0: all in one row
  std::string title;                ///< printed above the strip when not empty
};

/// SVG of the poses side by side as stick figures, each centred on its own root's horizontal
/// position (the caption says so), with "frame N" and the time in seconds under each, one scale
/// for all poses and a ground line at the lowest point over the whole track. Each pose is a
/// <g class="pose" data-frame="N" data-row="R">. kInvalidArgument when there are no poses, a row
/// is outside the track, or a point is not finite.
Result<std::string> key_strip_svg(const PoseTrack& track, std::span<const StripPose> poses,
                                  const KeyStripOptions& options = {});

/// Size of a plot.
struct PlotOptions {
  double width_px = 820.0;
  double height_px = 260.0;
};

/// A line plot: y over x, vertical markers (e.g. the keys), an optional horizontal threshold.
struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<double> x;          ///< same size as y; non-finite y values break the line
  std::vector<double> y;
  std::vector<double> markers_x;  ///< drawn as thin vertical lines with class "key-mark"
  std::optional<double> threshold;
  std::string threshold_label;    ///< e.g. "alpha = 0.95"
};

/// SVG of a line plot with axes, ticks and labels. An empty plot draws only its frame and title.
std::string line_plot_svg(const LinePlot& plot, const PlotOptions& options = {});

/// The similarity curve of the cosine method: value r is cos(features row r, current key row)
/// where the current key of row r is the last key before r (paper Eq. 1 and Steps 2-4), so a
/// row that became a key shows the drop below alpha that made it one; row 0 gives 1.
/// Precondition: key_rows sorted, key_rows[0] == 0, every key < features.rows.
std::vector<double> similarity_to_current_key(const FeatureMatrix& features,
                                              std::span<const std::size_t> key_rows);

/// Similarity over the file's frame numbers, alpha (when the method has one) as a dashed line,
/// keys marked. file_frames[r] is the file frame of row r (same size as similarity).
std::string similarity_plot_svg(std::span<const double> similarity,
                                std::span<const std::size_t> file_frames,
                                std::span<const std::size_t> key_rows, std::optional<double> alpha,
                                const PlotOptions& options = {});

/// Mean distance between corresponding points of two tracks of the same skeleton, per frame,
/// skeleton units. Precondition: same points_per_frame and frames.
std::vector<double> per_frame_position_error(const PoseTrack& original,
                                             const PoseTrack& reconstructed);

/// Per-frame error over the file's frame numbers with the keys marked; y_label names the unit.
std::string error_plot_svg(std::span<const double> error, std::span<const std::size_t> file_frames,
                           std::span<const std::size_t> key_rows, const std::string& y_label,
                           const PlotOptions& options = {});

/// One method's error at several key counts, for comparing methods.
struct MethodSeries {
  std::string method;
  std::vector<std::pair<double, double>> points;  ///< (key count, error), any order
};

/// Error against number of keys, one coloured line with dots per method and a legend.
std::string method_comparison_svg(std::span<const MethodSeries> series, const std::string& y_label,
                                  const PlotOptions& options = {});

/// Renders an SVG file to PNG with rsvg-convert (librsvg2-bin). kIo when rsvg-convert is not on
/// PATH (the message says which package provides it) or fails.
Result<void> svg_to_png(const std::string& svg_path, const std::string& png_path);

/// True when rsvg-convert can be run.
bool have_rsvg_convert();

/// Escapes &, <, >, " and ' for XML text and attribute values.
std::string xml_escape(std::string_view text);

}  // namespace keypose
