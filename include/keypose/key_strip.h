#pragma once
// The key-pose strip: the key poses side by side as stick figures (the paper's Figures 2-6 show
// key poses this way), from a PoseTrack (keypose/pose_track.h) and the camera it is seen with.
// Part of keypose_render (keypose/render.h includes it).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/pipeline.h"
#include "keypose/pose_track.h"

namespace keypose {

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

}  // namespace keypose
