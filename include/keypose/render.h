#pragma once
// Pictures of a motion and of an extraction, as hand-written SVG text: the key poses side by side
// as stick figures (the paper's Figures 2-6 show key poses this way), and line plots of the
// similarity to the current key, of the per-frame reconstruction error, and of error against key
// count per method. Drawing lives in the keypose_render target, never in the core library.
//
// Axes: a PoseTrack holds *drawing coordinates*: the world positions rotated so that the
// skeleton's up axis (UpAxis; the CMU files are +Y-up, other/bvh_test1.bvh is +Z-up) becomes +Y,
// then turned about +Y by quarter turns so that the rest pose faces +Z (facing_turns).
// In drawing coordinates the front view looks along -Z (screen right = +X, up = +Y) and the side
// view looks along -X from +X (screen right = -Z, up = +Y). Positions are in skeleton units.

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
#include "keypose/pipeline.h"

namespace keypose {

/// Which side of the body a bone is on, for colouring (left and right limbs told apart).
enum class BodySide : std::int8_t { kLeft = -1, kCentre = 0, kRight = 1 };

/// One bone of a stick figure: two point indices into a frame of a PoseTrack.
struct Bone {
  std::size_t from = 0;  ///< the parent joint's point
  std::size_t to = 0;    ///< the child joint's or End Site's point
  BodySide side = BodySide::kCentre;
};

/// Which world axis points up: axis 0 (x), 1 (y) or 2 (z), sign +1 or -1. Default +Y (BVH's
/// usual convention and the CMU files').
struct UpAxis {
  std::uint8_t axis = 1;
  std::int8_t sign = 1;
  /// Quarter turns (0..3) about the drawn +Y after the up axis is turned to it, so that the rest
  /// pose faces the front camera (facing_turns); 0 draws the world as the up rotation leaves it.
  std::uint8_t turns = 0;
  friend bool operator==(const UpAxis&, const UpAxis&) = default;
};

/// "+Y", "-Z", ... (the axis only, not up.turns).
std::string up_axis_name(UpAxis up);
/// ", turned 180° to face the camera" (90°, 270°) for a drawing with up.turns quarter turns, ""
/// for none: appended where a command says which up axis it drew with.
std::string facing_turn_note(UpAxis up);

/// p (world coordinates) in drawing coordinates: the proper rotation taking `up` to +Y, chosen
/// so that +Y-up is the identity and +Z-up maps (x, y, z) to (x, z, -y) (the front view of a
/// Z-up file then looks along +Y from -Y with +X to the right, as in Blender); then up.turns
/// quarter turns about +Y, each taking (x, y, z) to (z, y, -x).
Vec3 to_drawing(UpAxis up, const Vec3& p) noexcept;

/// The quarter turns about the drawn +Y that make the rest pose face the front camera (+Z in
/// drawing coordinates), for a skeleton drawn with `up` (its turns ignored). The figure faces
/// left x up, where left is the summed offset of the joints paired by name as left/right (as
/// in detect_up_axis) from their twins, in the rest pose; of the four quarter turns the one that
/// brings that direction closest to +Z, the smallest on a tie. 0 without left/right pairs.
/// kInvalidArgument when the skeleton fails check_skeleton or has no joints.
Result<std::uint8_t> facing_turns(const Skeleton& skeleton, UpAxis up);

/// How a motion is turned to face the front camera (motion_facing).
struct Facing {
  std::uint8_t turns = 0;          ///< quarter turns to draw with (UpAxis::turns)
  std::uint8_t rest_turns = 0;     ///< what the rest pose alone gives (facing_turns)
  bool from_motion = false;        ///< true: the frames decided; false: the rest pose did
  std::size_t frames_counted = 0;  ///< sampled frames whose limb roots lie apart horizontally
  double agreement = 0.0;          ///< length of the mean unit heading, 0 (all ways) .. 1 (one way)
};

/// Frames of a motion looked at by motion_facing (evenly spaced, the first and the last included).
inline constexpr std::size_t kFacingSampleFrames = 512;
/// Below this agreement the frames face every way (a figure turning round) and the rest pose decides.
inline constexpr double kFacingMinAgreement = 0.3;

/// The quarter turns about the drawn +Y that make the figure face the front camera while it
/// moves, not only in its rest pose (other/Boxing_Toes.bvh's rest pose faces the camera, but its
/// root is turned about 180° through the whole take). Each sampled frame faces left x up, left
/// being the summed offset from their right twins of the left joints that start a limb (a joint
/// named left with at most one named-left ancestor: hips and shoulders, not hands or feet,
/// which swing across); the unit horizontal facings of the frames are averaged and the quarter
/// turn bringing the mean closest to +Z wins, the smallest on a tie. When the mean is shorter
/// than kFacingMinAgreement, or no frame has such a pair, the rest pose decides (facing_turns).
/// up.turns is ignored. kInvalidArgument when the motion fails check_motion.
Result<Facing> motion_facing(const Motion& motion, UpAxis up);

/// The --up option: auto, y (+Y) or z (+Z).
enum class UpRequest : std::uint8_t { kAuto, kY, kZ };
/// "auto", "y", "z".
const char* up_request_name(UpRequest request) noexcept;
/// Inverse of up_request_name; nullopt for any other text.
std::optional<UpRequest> parse_up(std::string_view text) noexcept;

/// The up axis to draw with and why.
struct UpChoice {
  UpAxis up;
  bool automatic = false;  ///< chosen by detect_up_axis (--up auto)
  std::string reason;      ///< one line: the rule's evidence, e.g. "rest pose tallest along Z ..."
  std::string warning;     ///< non-empty when the rule could not decide and fell back to +Y
  std::string facing;      ///< what decided up.turns (resolve_up of a Motion), e.g. "the rest pose"
};

/// The up axis of a skeleton from its rest pose (no rotation, every joint at its parent plus its
/// OFFSET, position channels ignored), docs/conventions.md "Up
/// axis": (1) the lateral axis is the one along which joints paired by name as left/right
/// (Left/Right, L/R, l/r prefixes; _L/_R, _l/_r, .L/.R suffixes) lie farthest apart, summed over
/// the pairs (none without pairs); (2) up is the remaining axis along which the rest pose is
/// tallest, which must beat the next by kUpAxisMinRatio and be at least kUpMinShareOfWidest of
/// the widest extent (a figure lying flat is not decided by its feet); (3) the sign points from the root to
/// the first joint named *head* (any case), else to the farthest End Site of the body's centre line, which
/// must be at least kUpSignMinShare of the height away. When (2) fails the choice is +Y with a warning; when
/// (3) fails, the positive axis with a warning. kInvalidArgument when the skeleton fails
/// check_skeleton or has no joints.
Result<UpChoice> detect_up_axis(const Skeleton& skeleton);
inline constexpr double kUpAxisMinRatio = 1.5;
inline constexpr double kUpMinShareOfWidest = 0.5;
inline constexpr double kUpSignMinShare = 0.05;

/// The up axis for a request: +Y / +Z as asked, or detect_up_axis for kAuto; either way with
/// the facing_turns of the skeleton for that axis. Errors as detect_up_axis.
Result<UpChoice> resolve_up(const Skeleton& skeleton, UpRequest request);
/// The same with the turns of motion_facing: what `render` and `report` draw with. choice.facing
/// says which decided ("the motion's heading over 512 frames", "the rest pose"). Errors as
/// motion_facing; a motion without joints is well formed and gets +Y with a warning.
Result<UpChoice> resolve_up(const Motion& motion, UpRequest request);

/// The joint a drawing centres a pose on: the first joint with two or more children (joints or
/// End Sites) down the chain of single-child joints from the root (a pelvis below a static
/// "root" joint, as in the Bandai files); the root (joint 0) when that chain never branches.
/// kInvalidArgument when the skeleton fails check_skeleton or has no joints.
Result<std::size_t> centring_joint(const Skeleton& skeleton);

/// Positions of the frames of a motion in the flat forward-kinematics layout, in drawing
/// coordinates (see the top of this file): per frame, one point per joint (skeleton order), then
/// one per End Site (joint order, file order within a joint). Skeleton units.
struct PoseTrack {
  std::size_t points_per_frame = 0;
  std::size_t joints = 0;  ///< points [0, joints) of a frame are joint origins, the rest End Sites
  std::size_t frames = 0;
  std::vector<Vec3> points;  ///< frames * points_per_frame
  std::vector<Bone> bones;   ///< parent -> child and joint -> End Site segments
  std::size_t root = 0;      ///< point whose horizontal position centres a pose (centring_joint);
                             ///< points before it (the chain above it) are not drawn
  UpAxis up;                 ///< the world axis drawn as +Y (recorded in the outputs)

  /// The points of frame f. Precondition: f < frames.
  [[nodiscard]] std::span<const Vec3> frame(std::size_t f) const noexcept {
    return {points.data() + f * points_per_frame, points_per_frame};
  }
};

/// The bones of a skeleton in the PoseTrack layout. A bone's side comes from its child joint's
/// name: a Left/left/L/l prefix whose Right/right/R/r counterpart also names a joint (and the
/// mirror), so "lfemur" is left when "rfemur" exists but "lowerback" is centre; else a _L/_l/.L
/// suffix with its _R/_r/.R twin ("Hand_L", the Bandai Namco files); else the parent's side.
/// kInvalidArgument when the skeleton fails check_skeleton or has no joints.
Result<std::vector<Bone>> skeleton_bones(const Skeleton& skeleton);

/// Called as work proceeds: (frames done, frames in total).
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Forward kinematics of every frame of motion (keypose::forward_kinematics), rotated into
/// drawing coordinates with to_drawing(up). progress, when set, is called every few hundred
/// frames and at the end. kInvalidArgument when the motion fails check_motion.
Result<PoseTrack> pose_track(const Motion& motion, const ProgressFn& progress = {}, UpAxis up = {});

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

/// Estimated width in pixels of one line of text in DejaVu Sans (the first font the SVGs name,
/// and wider than the Arial and Helvetica after it) at font_size_px, from per-character advance
/// widths (bold: 10 % wider), rounded up by 5 %, so that a layout made with it does not clip.
/// UTF-8 aware (one advance per code point).
double estimated_text_width_px(std::string_view text, double font_size_px, bool bold = false);

/// text broken at spaces into lines whose estimated width is at most max_width_px; a word wider
/// than that stays whole on its own line (the caller widens the picture for it).
std::vector<std::string> wrap_text(std::string_view text, double font_size_px, double max_width_px,
                                   bool bold = false);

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

/// SVG of the poses side by side as stick figures, each centred on its centring joint's horizontal
/// position (the caption says so), with "frame N" and the time in seconds under each, one scale
/// for all poses and a ground line at the lowest point over the whole track. The title and the
/// caption are wrapped to the strip's width (estimated_text_width_px), and the strip is widened
/// for a word longer than that, so no text is clipped however narrow the strip. Each pose is a
/// <g class="pose" data-frame="N" data-row="R">. kInvalidArgument when there are no poses, a row
/// is outside the track, or a point is not finite.
Result<std::string> key_strip_svg(const PoseTrack& track, std::span<const StripPose> poses,
                                  const KeyStripOptions& options = {});

/// The key-pose strip of an extraction: its keys as StripPoses (file frames and times), drawn from
/// the analysed frames posed with the up axis found by resolve_up(kAuto) (the pictures of
/// `keypose render`). Errors as key_strip_svg.
Result<std::string> extraction_strip_svg(const Extraction& ex, const KeyStripOptions& options = {});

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

/// The similarity curve of the cosine method: value r is cos(features row r, current key row)
/// where the current key of row r is the last key before r (paper Eq. 1 and Steps 2-4), so a
/// row that became a key shows the drop below alpha that made it one; row 0 gives 1.
/// kInvalidArgument when the features fail check_features, or key_rows is empty, not strictly
/// ascending, does not start at 0 or holds a row >= features.rows.
Result<std::vector<double>> similarity_to_current_key(const FeatureMatrix& features,
                                                      std::span<const std::size_t> key_rows);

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

/// The PNG of an SVG, drawn by rsvg-convert (librsvg2-bin), which reads and writes anonymous
/// in-memory files (no temporary in any folder). png_name is the file named in errors. kIo when
/// rsvg-convert is not on PATH (the message says which package provides it) or fails.
Result<std::string> png_from_svg(std::string_view svg, const std::string& png_name);

/// Renders an SVG file to a PNG file (png_from_svg, then write_file_atomic).
Result<void> svg_to_png(const std::string& svg_path, const std::string& png_path);

/// True when rsvg-convert can be run.
bool have_rsvg_convert();

/// Escapes &, <, >, " and ' for XML text and attribute values; the control bytes XML 1.0 cannot hold
/// (all below 0x20 but tab, LF and CR) and DEL become the text \xNN, as in the CLI's messages.
/// The bytes are first made UTF-8 text by name_text (keypose/name_text.h), so a file or joint name
/// that is not UTF-8 still gives a well-formed SVG or page.
std::string xml_escape(std::string_view text);

}  // namespace keypose
