#pragma once
// A self-contained HTML report of an extraction: one file that opens from disk with no network
// (CSS, JS, SVG and data inline): the summary table, the key-pose strip, the plots, and a player
// of the motion as a stick figure (original, reconstructed, both overlaid or side by side; play,
// pause, scrub; a timeline with the keys as clickable markers, and other methods' keys).
//
// DOM hooks that tests and scripts may rely on: #player (attributes data-current-frame = the
// file frame shown, data-current-row, data-ready="true" once the script ran), #frame-label,
// #scrub, #play, #mode (both, side, original, reconstructed), #view, #timeline with one
// button.key-marker[data-frame][data-row] per key, #keys .pose[data-frame] (the strip), and
// window.keypose = {result, data, player} where result is the extraction JSON and player has
// seek(row), seekFrame(file_frame), play(), pause(), row(), frame(), and pose(which): the points
// of the current row that the figure `which` (original or reconstructed) is drawn from, as
// [x, y, z] in drawing coordinates (data.joints of them are joint origins, then End Sites).
// #player[data-interpolation] names the reconstruction's interpolation (linear, slerp, cubic).
// The glTF download (ReportGltf): a#gltf-download[download][data-bytes] whose href the script
// sets to a blob: URL of the embedded .glb (<script type="application/octet-stream"
// id="keypose-gltf">, base64), and #gltf-note; or #gltf-none saying why there is none.
// Timeline lanes (.key-lane[data-method]: #timeline first, then one per other method with its
// button.compare-marker[data-frame][data-row] and a checkbox input.lane-toggle[data-method]):
// markers closer than a few pixels share one button.key-group[data-group] (its count as text),
// and the marker's data-group names it (absent while the marker stands alone, where the marker
// itself is clicked); clicking a group opens #key-popup with one button.key-choice[data-row] per
// key of the group. The player re-lays the lanes out when the window is resized.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "keypose/error.h"
#include "keypose/gltf.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"
#include "keypose/render.h"

namespace keypose {

/// One line of the summary table.
struct ReportSummaryRow {
  std::string label;
  std::string value;
};

/// A figure of the report: an SVG (from render.h) and a caption under it.
struct ReportFigure {
  std::string svg;
  std::string caption;
};

/// Another method's keys, shown as a lane of the player's timeline that a checkbox shows or hides.
struct PlayerKeySet {
  std::string method;                 ///< lane label and data-method (escaped)
  std::vector<std::size_t> key_rows;  ///< keys as track frames (sorted)
};

/// What the player shows.
struct PlayerContent {
  const PoseTrack* original = nullptr;       ///< required: the analysed frames (its up is embedded)
  const PoseTrack* reconstructed = nullptr;  ///< optional: same skeleton and frame count
  std::vector<std::size_t> file_frames;      ///< file frame number of each track frame
  std::vector<std::size_t> key_rows;         ///< keys as track frames (sorted)
  double frame_time = 0.0;                   ///< seconds per frame
  View view = View::kFront;                  ///< initial camera (kAuto is resolved from original)
  int decimals = 2;                          ///< digits kept of each embedded coordinate (0..6)
  std::string method;                        ///< the keys' method, labelling the main lane
  std::vector<PlayerKeySet> other_keys;      ///< further lanes (report --compare), in this order
  /// How `reconstructed` was rebuilt from the keys (reconstruct.h). The page names it: the
  /// reconstruction's legend and panel title, #player[data-interpolation], data.interpolation and
  /// the note under the player. nullopt: the page does not say.
  std::optional<Interpolation> interpolation;
};

/// The keys as glTF (gltf_bytes, .glb container), offered for download under the player.
struct ReportGltf {
  std::string glb;        ///< the .glb bytes, embedded as base64; empty: no download
  std::string file_name;  ///< the name the browser saves it under, e.g. "02_01.keys.glb" (escaped)
  std::string note;       ///< shown beside the link, or alone (why there is none) when glb is empty
};

/// The download for keys of `analysed` (file frames, as gltf_bytes takes them) rebuilt as
/// `reconstruct` says: the .glb that write_gltf writes with the same options, so that the file
/// plays what the player shows, named "STEM.keys.INTERP.glb" after source_file ("motion" for none
/// or "-"). For linear interpolation, which has no glTF form, no bytes and a note saying why.
/// Errors: those of gltf_bytes, named after source_file.
Result<ReportGltf> report_gltf(const Motion& analysed, std::span<const std::size_t> file_keys,
                               const ReconstructOptions& reconstruct, const GltfOptions& options,
                               std::string_view source_file);
/// The same for an extraction: its keys, reconstruction options, unit and first frame.
Result<ReportGltf> report_gltf(const Extraction& ex);

/// Everything on the page.
struct ReportContent {
  std::string title;     ///< page title and heading (escaped)
  std::string subtitle;  ///< one line under the heading (escaped)
  std::vector<ReportSummaryRow> summary;
  std::string result_json = "{}";  ///< a JSON object text, embedded as window.keypose.result
  std::string key_strip_svg;       ///< from key_strip_svg(); shown under "Key poses"
  std::string key_strip_caption;
  std::vector<ReportFigure> figures;
  PlayerContent player;
  ReportGltf gltf;  ///< nothing shown when both glb and note are empty
};

/// The HTML page. The SVGs are inlined (their xmlns attribute dropped: HTML knows <svg>), JSON is
/// embedded in <script type="application/json"> with every '<' escaped. kInvalidArgument when
/// the player has no original track, the tracks disagree in size, file_frames does not match
/// the frame count, or a key row is out of range.
Result<std::string> report_html(const ReportContent& content);

}  // namespace keypose
