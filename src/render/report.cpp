// The self-contained HTML report (include/keypose/report.h). The page is assembled as text: the
// CSS and the player script come from src/render/report.css and src/render/player.js, embedded
// at build time by cmake/embed.cmake.

#include "keypose/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>
#include <string_view>

#include "keypose/io.h"
#include "keypose/render_assets.h"

namespace keypose {

namespace {

// Inside <script type="application/json"> the only danger is "</script" or "<!--": escaping
// every '<' as \u003c (valid JSON inside strings, and '<' cannot occur outside one) removes both.
std::string script_safe_json(std::string_view json) {
  std::string out;
  out.reserve(json.size());
  for (char c : json) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

// HTML knows <svg> without a namespace declaration; dropping it keeps the page free of any URL.
std::string inline_svg(std::string svg) {
  static constexpr std::string_view kXmlns = " xmlns=\"http://www.w3.org/2000/svg\"";
  for (std::size_t at = svg.find(kXmlns); at != std::string::npos; at = svg.find(kXmlns, at)) {
    svg.erase(at, kXmlns.size());
  }
  return svg;
}

// What each interpolation does, for the note under the player (docs/algorithms.md, step 5).
const char* interpolation_description(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::kLinear:
      return "every channel (Euler angles and root position) linearly between the keys, the paper's "
             "reconstruction (interpolation linear)";
    case Interpolation::kSlerp:
      return "joint rotations by quaternion slerp and positions linearly between the keys (interpolation slerp)";
    case Interpolation::kCubic:
      return "cubic Hermite between the keys with tangents from the motion at each key, rotations on "
             "quaternion components then normalised (interpolation cubic)";
    case Interpolation::kNlerp:
      return "joint rotations by blending quaternion components linearly and normalising (nlerp, as Blender "
             "and game engines play them), positions linearly between the keys (interpolation nlerp)";
  }
  return "";
}

// Appends v with `decimals` digits, trailing zeros dropped ("12.5", "-3", "0").
void append_number(fmt::memory_buffer& out, double v, int decimals) {
  char buf[64];
  auto res = fmt::format_to_n(buf, sizeof buf - 1, "{:.{}f}", v, decimals);
  std::size_t n = res.size < sizeof buf ? res.size : sizeof buf - 1;
  if (decimals > 0) {
    while (n > 0 && buf[n - 1] == '0') --n;
    if (n > 0 && buf[n - 1] == '.') --n;
  }
  if (n == 2 && buf[0] == '-' && buf[1] == '0') {  // "-0" after rounding
    buf[0] = '0';
    n = 1;
  }
  out.append(buf, buf + n);
}

void append_track(fmt::memory_buffer& out, const PoseTrack& track, int decimals) {
  out.push_back('[');
  bool first = true;
  for (const Vec3& p : track.points) {
    for (double v : {p.x, p.y, p.z}) {
      if (!first) out.push_back(',');
      first = false;
      append_number(out, v, decimals);
    }
  }
  out.push_back(']');
}

Result<std::string> player_json(const PlayerContent& pc, View view) {
  const PoseTrack& t = *pc.original;
  const int decimals = std::clamp(pc.decimals, 0, 6);
  fmt::memory_buffer out;
  fmt::format_to(
      std::back_inserter(out),
      "{{\"frames\":{},\"points_per_frame\":{},\"joints\":{},\"root\":{},\"frame_time\":{},"
      "\"view\":\"{}\",\"up\":\"{}\",\"decimals\":{},\"interpolation\":{},\"file_frames\":[{}],"
      "\"key_rows\":[{}],\"key_frames\":[",
      t.frames, t.points_per_frame, t.joints, t.root, pc.frame_time, view_name(view), up_axis_name(t.up),
      decimals,
      pc.interpolation ? fmt::format("\"{}\"", interpolation_name(*pc.interpolation)) : std::string("null"),
      fmt::join(pc.file_frames, ","), fmt::join(pc.key_rows, ","));
  for (std::size_t i = 0; i < pc.key_rows.size(); ++i) {
    fmt::format_to(std::back_inserter(out), "{}{}", i ? "," : "", pc.file_frames[pc.key_rows[i]]);
  }
  out.append(std::string_view("],\"other_keys\":["));
  for (std::size_t i = 0; i < pc.other_keys.size(); ++i) {
    // Method names are selector names (letters, digits, '_'), but escape for JSON all the same.
    std::string escaped;
    for (char c : pc.other_keys[i].method) {
      if (c == '"' || c == '\\') escaped += '\\';
      if (static_cast<unsigned char>(c) >= 0x20) escaped += c;
    }
    fmt::format_to(std::back_inserter(out), "{}{{\"method\":\"{}\",\"key_rows\":[{}]}}", i ? "," : "",
                   escaped, fmt::join(pc.other_keys[i].key_rows, ","));
  }
  out.append(std::string_view("],\"bones\":["));
  for (std::size_t i = 0; i < t.bones.size(); ++i) {
    fmt::format_to(std::back_inserter(out), "{}[{},{},{}]", i ? "," : "", t.bones[i].from, t.bones[i].to,
                   static_cast<int>(t.bones[i].side));
  }
  out.append(std::string_view("],\"original\":"));
  append_track(out, t, decimals);
  out.append(std::string_view(",\"reconstructed\":"));
  if (pc.reconstructed != nullptr) {
    append_track(out, *pc.reconstructed, decimals);
  } else {
    out.append(std::string_view("null"));
  }
  out.push_back('}');
  return fmt::to_string(out);
}

Result<void> validate(const PlayerContent& pc) {
  if (pc.original == nullptr)
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "the report has no motion to play");
  const PoseTrack& t = *pc.original;
  if (t.frames == 0 || t.points_per_frame == 0 || t.points.size() != t.frames * t.points_per_frame) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0, "the original pose track is empty or inconsistent");
  }
  if (pc.reconstructed != nullptr &&
      (pc.reconstructed->frames != t.frames || pc.reconstructed->points_per_frame != t.points_per_frame ||
       pc.reconstructed->points.size() != t.points.size())) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                "the reconstructed track differs in size from the original");
  }
  if (pc.file_frames.size() != t.frames) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{} file frame numbers for {} frames", pc.file_frames.size(), t.frames));
  }
  for (std::size_t k : pc.key_rows) {
    if (k >= t.frames) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("key row {} outside {} frames", k, t.frames));
    }
  }
  for (const PlayerKeySet& set : pc.other_keys) {
    for (std::size_t k : set.key_rows) {
      if (k >= t.frames) {
        return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                    fmt::format("key row {} of {} outside {} frames", k, set.method, t.frames));
      }
    }
  }
  for (const PoseTrack* track : {pc.original, pc.reconstructed}) {
    if (track == nullptr) continue;
    for (const Vec3& p : track->points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        return fail(ErrorCode::kInvalidArgument, "", 0, 0, "a pose track has a non-finite position");
      }
    }
  }
  return {};
}

}  // namespace

Result<std::string> report_html(const ReportContent& content) {
  const PlayerContent& pc = content.player;
  if (auto ok = validate(pc); !ok) return std::unexpected(ok.error());
  const PoseTrack& t = *pc.original;
  const View view = resolve_view(t, pc.view);
  auto data = player_json(pc, view);
  if (!data) return std::unexpected(data.error());

  std::string html;
  html.reserve(data->size() + 64 * 1024);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  // An empty data: icon, so the browser does not ask the disk (or a server) for favicon.ico.
  html += "<link rel=\"icon\" href=\"data:,\">\n";
  html += fmt::format("<title>{}</title>\n<style>\n{}</style>\n</head>\n<body>\n", xml_escape(content.title),
                      assets::kReportCss);
  html += fmt::format("<header>\n<h1>{}</h1>\n<p class=\"subtitle\">{}</p>\n</header>\n",
                      xml_escape(content.title), xml_escape(content.subtitle));

  html += "<section id=\"summary\">\n<h2>Summary</h2>\n<table class=\"summary\">\n";
  for (const ReportSummaryRow& row : content.summary) {
    html += fmt::format("<tr><th>{}</th><td>{}</td></tr>\n", xml_escape(row.label), xml_escape(row.value));
  }
  html += "</table>\n</section>\n";

  html += "<section id=\"player-section\">\n<h2>Player</h2>\n";
  html += fmt::format(
      "<div id=\"player\" data-current-frame=\"{}\" data-current-row=\"0\" data-playing=\"false\"{}>\n",
      pc.file_frames.front(),
      pc.interpolation ? fmt::format(" data-interpolation=\"{}\"", interpolation_name(*pc.interpolation))
                       : std::string());
  html += "<canvas id=\"player-canvas\" width=\"1040\" height=\"520\"></canvas>\n";
  html +=
      "<div class=\"controls\">\n<button id=\"play\" type=\"button\">Play</button>\n"
      "<button id=\"prev-key\" type=\"button\" title=\"previous key (Page Up)\">&#9664; key</button>\n"
      "<button id=\"next-key\" type=\"button\" title=\"next key (Page Down)\">key &#9654;</button>\n";
  html += fmt::format(
      "<input id=\"scrub\" type=\"range\" min=\"0\" max=\"{}\" value=\"0\" step=\"1\" "
      "aria-label=\"frame\">\n",
      t.frames - 1);
  html += fmt::format("<span id=\"frame-label\">frame {}</span>\n", pc.file_frames.front());
  html +=
      "</div>\n<div class=\"controls\">\n<label>show <select id=\"mode\">"
      "<option value=\"both\">both overlaid</option><option value=\"side\">side by side</option>"
      "<option value=\"original\">original</option>"
      "<option value=\"reconstructed\">reconstructed</option></select></label>\n"
      "<label>view <select id=\"view\"><option value=\"front\">front</option>"
      "<option value=\"side\">side</option></select></label>\n"
      "<label><input id=\"follow\" type=\"checkbox\" checked> follow the root</label>\n"
      "<label>speed <select id=\"speed\"><option value=\"0.25\">0.25x</option>"
      "<option value=\"0.5\">0.5x</option><option value=\"1\" selected>1x</option>"
      "<option value=\"2\">2x</option></select></label>\n</div>\n";
  // The timeline: one lane per method. Marker positions are percentages of the frames; the
  // script groups markers too close to click apart (see report.h).
  const double last = t.frames > 1 ? static_cast<double>(t.frames - 1) : 1.0;
  const auto markers = [&](const char* cls, const std::vector<std::size_t>& rows, const std::string& method) {
    std::string out;
    for (std::size_t k : rows) {
      out += fmt::format(
          "<button class=\"{3}\" type=\"button\" data-frame=\"{0}\" data-row=\"{1}\" "
          "style=\"left:{2:.3f}%\" title=\"{4} key: frame {0}\" aria-label=\"{4} key frame {0}\"></button>\n",
          pc.file_frames[k], k, 100.0 * static_cast<double>(k) / last, cls, xml_escape(method));
    }
    return out;
  };
  const std::string main_method = pc.method.empty() ? std::string("keys") : pc.method;
  html += "<div id=\"timeline-area\">\n";
  html += fmt::format("<div class=\"lane-label\">{} ({} keys)</div>\n", xml_escape(main_method),
                      pc.key_rows.size());
  html += fmt::format(
      "<div id=\"timeline\" class=\"key-lane\" data-method=\"{}\" "
      "title=\"click to jump; markers are the keys\">\n<div id=\"playhead\"></div>\n",
      xml_escape(main_method));
  html += markers("key-marker", pc.key_rows, main_method);
  html += "</div>\n";
  for (const PlayerKeySet& set : pc.other_keys) {
    const std::string m = xml_escape(set.method);
    html += fmt::format(
        "<label class=\"lane-label\"><input class=\"lane-toggle\" type=\"checkbox\" data-method=\"{0}\" "
        "checked> {0} ({1} keys)</label>\n",
        m, set.key_rows.size());
    html += fmt::format("<div class=\"key-lane compare-lane\" data-method=\"{}\">\n", m);
    html += markers("compare-marker", set.key_rows, set.method);
    html += "</div>\n";
  }
  html += "<div id=\"key-popup\" role=\"dialog\" aria-label=\"keys close together\" hidden></div>\n</div>\n";
  html +=
      "<p class=\"note\">Space plays and pauses, the arrow keys step, Page Up and Page Down go to the "
      "previous and next key. Orange markers are the keys; clicking one (or a pose of the strip) jumps "
      "to it; a numbered marker holds keys too close together to click apart and lists them. ";
  if (!pc.other_keys.empty()) {
    html +=
        "Grey markers are the keys of the other methods compared at the same key count (the boxes "
        "show or hide them). ";
  }
  html += "Frame numbers are the file's, 0-based.</p>\n";
  if (pc.interpolation && pc.reconstructed != nullptr) {
    html += fmt::format(
        "<p id=\"interp-note\" class=\"note\">The reconstructed figure is the motion keypose rebuilt from the "
        "keys with {}: the reconstruction whose E and centimetres the summary and the plots give.</p>\n",
        xml_escape(interpolation_description(*pc.interpolation)));
  }
  const ReportGltf& gltf = content.gltf;
  if (!gltf.glb.empty()) {
    const std::string name = gltf.file_name.empty() ? std::string("keys.glb") : gltf.file_name;
    // No href here: the script points it at a blob: URL of the embedded bytes (data: URLs of a
    // few megabytes are more than some browsers download), and the page names no URL.
    html += fmt::format(
        "<p id=\"gltf\" class=\"note\"><a id=\"gltf-download\" download=\"{0}\" data-bytes=\"{1}\">Download the "
        "keys as glTF</a> ({0}, {1} bytes). <span id=\"gltf-note\">{2}</span></p>\n",
        xml_escape(name), gltf.glb.size(), xml_escape(gltf.note));
  } else if (!gltf.note.empty()) {
    html += fmt::format("<p id=\"gltf-none\" class=\"note\">{}</p>\n", xml_escape(gltf.note));
  }
  html += "</div>\n</section>\n";

  html += "<section id=\"keys\">\n<h2>Key poses</h2>\n";
  if (!content.key_strip_svg.empty()) {
    html += "<div class=\"figure\">\n" + inline_svg(content.key_strip_svg) + "</div>\n";
    html += fmt::format("<p class=\"caption\">{}</p>\n", xml_escape(content.key_strip_caption));
  }
  html += "</section>\n";

  if (!content.figures.empty()) {
    html += "<section id=\"plots\">\n<h2>Plots</h2>\n";
    for (const ReportFigure& fig : content.figures) {
      html += "<div class=\"figure\">\n" + inline_svg(fig.svg) + "</div>\n";
      html += fmt::format("<p class=\"caption\">{}</p>\n", xml_escape(fig.caption));
    }
    html += "</section>\n";
  }

  html += "<script type=\"application/json\" id=\"keypose-result\">\n" +
          script_safe_json(content.result_json) + "\n</script>\n";
  html +=
      "<script type=\"application/json\" id=\"keypose-data\">\n" + script_safe_json(*data) + "\n</script>\n";
  if (!gltf.glb.empty()) {
    // base64 holds no '<', so nothing in it can close the script; browsers do not run this type.
    html += "<script type=\"application/octet-stream\" id=\"keypose-gltf\">\n" + base64_encode(gltf.glb) +
            "\n</script>\n";
  }
  html += "<script>\n";
  html += assets::kPlayerJs;
  html += "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace keypose
