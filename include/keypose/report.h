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
#include <functional>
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

/// Progress of extraction_report, for a display; either may be empty.
struct ReportProgress {
  /// The stage starting ("keypose report: writing..."); an empty text: the stage ended.
  std::function<void(const std::string& text)> stage;
  /// A frame counter for the labelled stage ("keypose report: poses (original)"), or an empty one.
  std::function<ProgressFn(const std::string& label)> frames;
};

/// What `keypose report` and the Python package's write_report draw of an extraction: the same
/// request gives the same page (timing_ms in the embedded JSON aside).
struct ReportRequest {
  /// Page title and heading; empty: "keypose report: NAME", NAME the file name of the
  /// extraction's source_file ("motion" when it has none).
  std::string title;
  View view = View::kAuto;          ///< camera of the strip and the player (kAuto: resolve_view)
  UpRequest up = UpRequest::kAuto;  ///< the skeleton's up axis (resolve_up of the analysed frames)
  int decimals = 2;                 ///< digits kept of each embedded coordinate, 0..6
  /// Also plot paper E against key count for these methods (the extraction's own always
  /// included, first), and show each other method's keys at the extraction's key count as a lane
  /// of the player's timeline. Empty: no comparison.
  std::vector<std::string> compare_methods;
  /// Key counts of the comparison, each at least 2; empty: half, the same and twice the
  /// extraction's key count, within [2, analysed frames].
  std::vector<std::size_t> compare_keys;
  /// The motion the extraction ran on and its options: the comparison extracts from them again
  /// (method and budget replaced), in the extraction's unit. Needed only with compare_methods.
  const Motion* source = nullptr;
  ExtractOptions options;
  ReportProgress progress;
};

/// The page and what the caller should tell the user.
struct ExtractionReport {
  std::string html;
  /// The up axis's and the unit's warnings (resolve_up, detect_unit), in that order, as lines.
  std::vector<std::string> warnings;
};

/// The report of an extraction with position error measured: the summary (the numbers of
/// `keypose extract --json`, the unit, the up axis), the key strip, the similarity, per-frame
/// paper error and position error plots, the comparison, the player and the glTF download.
/// kInvalidArgument for an extraction without position error, decimals outside 0..6, an unknown
/// comparison method, a comparison key count below 2 or without source; otherwise the errors of
/// the stages (a comparison run's error says its method and key count). Errors name the
/// extraction's source_file when they name no file.
Result<ExtractionReport> extraction_report(const Extraction& ex, const ReportRequest& request);

}  // namespace keypose
