// The key-pose strip (keypose/key_strip.h): the camera, and the key poses side by side as stick
// figures, SVG written by hand (no library), so the output is small, deterministic and readable
// by rsvg-convert and every browser.

#include "keypose/key_strip.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "keypose/svg_text.h"
#include "keypose/up_axis.h"
#include "svg_writer.h"

namespace keypose {

namespace {

using detail::svg_number;
using detail::svg_open;

constexpr const char* kLeftColour = "#1f5fb4";
constexpr const char* kRightColour = "#c62828";
constexpr const char* kCentreColour = "#303030";
// Font sizes of the key strip's text, pixels.
constexpr double kTitlePx = 15.0;
constexpr double kCaptionPx = 11.0;
constexpr double kFrameLabelPx = 12.0;
constexpr double kTimeLabelPx = 11.0;

const char* side_colour(BodySide side) {
  switch (side) {
    case BodySide::kLeft: return kLeftColour;
    case BodySide::kRight: return kRightColour;
    case BodySide::kCentre: break;
  }
  return kCentreColour;
}

}  // namespace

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
    std::string t = fmt::format("<text class=\"{}\" x=\"{}\" y=\"{}\" {}>", cls, svg_number(margin),
                                svg_number(y), attributes);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      t += fmt::format("<tspan x=\"{}\" dy=\"{}\">{}</tspan>", svg_number(margin),
                       i == 0 ? "0" : svg_number(line_h), xml_escape(lines[i]));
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
        svg_number(margin), svg_number(ground), svg_number(width - margin));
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
        d += fmt::format("M{} {}L{} {}", svg_number(sx(pts[b.from])), svg_number(sy(pts[b.from])),
                         svg_number(sx(pts[b.to])), svg_number(sy(pts[b.to])));
      }
      if (d.empty()) continue;
      svg += fmt::format(
          "<path class=\"bones\" d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2.2\" "
          "stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
          d, side_colour(side));
    }
    svg += fmt::format("<circle class=\"root\" cx=\"{}\" cy=\"{}\" r=\"2.5\" fill=\"{}\"/>\n",
                       svg_number(sx(pts[track.root])), svg_number(sy(pts[track.root])), kCentreColour);
    svg += fmt::format(
        "<text class=\"frame-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"12\" "
        "font-weight=\"bold\">frame {}</text>\n",
        svg_number(cx), svg_number(ground + 16), pose.file_frame);
    svg += fmt::format(
        "<text class=\"time-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\" "
        "fill=\"#555555\">{:.3f} s</text>\n",
        svg_number(cx), svg_number(ground + 31), pose.time_s);
    svg += "</g>\n";
  }
  svg += lines_text("caption", caption_lines,
                    height - 14 - static_cast<double>(caption_lines.size() - 1) * caption_line_h,
                    caption_line_h, "font-size=\"11\" fill=\"#555555\"");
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
