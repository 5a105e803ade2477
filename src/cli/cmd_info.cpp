// keypose info FILE... [--json]: what a motion file holds.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "cli.h"
#include "core/text.h"
#include "interrupt.h"
#include "keypose/load.h"
#include "keypose/name_text.h"
#include "keypose/result_json.h"  // synthetic_frames_json
#include "keypose/tpose.h"
#include "option_checks.h"

namespace keypose::cli {

namespace {

struct InfoOptions {
  std::vector<std::string> files;
  bool json = false;
  std::string skeleton;
  double fps = 0;  // 0: not given
  std::string animation;
};

// Rotation order of a joint as the axis letters in channel order ("ZYX"), empty without rotations.
std::string rotation_order(const Joint& j) {
  std::string order;
  for (ChannelType c : j.channels) {
    if (is_rotation(c)) order += static_cast<char>('X' + channel_axis(c));
  }
  return order;
}

Result<nlohmann::ordered_json> describe(const std::string& file, const LoadedMotion& loaded) {
  const Motion& m = loaded.motion;
  nlohmann::ordered_json j;
  // Names are bytes; the JSON (and the text printed from it) holds them as text (name_text).
  j["file"] = name_text(file);
  j["format"] = source_format_name(m.format);
  if (!loaded.skeleton_file.empty()) j["skeleton_file"] = name_text(loaded.skeleton_file.string());
  j["frames"] = m.frames;
  j["frame_time"] = m.frame_time;
  j["fps"] = m.fps();
  j["fps_defaulted"] = loaded.fps_defaulted;
  // The time from the first frame to the last, (frames - 1) x frame time: what players show
  // (three.js, Blender), the time of the last frame in the CSV of `extract` and the end of its glTF
  // animation. A single frame lasts 0 s.
  j["duration_s"] = m.frames == 0 ? 0.0 : static_cast<double>(m.frames - 1) * m.frame_time;
  j["channels"] = m.channels();
  j["joints"] = m.skeleton.joints.size();
  j["end_sites"] = m.skeleton.end_site_count();
  std::vector<std::string> names;
  std::vector<std::string> orders;
  for (const Joint& joint : m.skeleton.joints) {
    names.push_back(name_text(joint.name));
    const std::string o = rotation_order(joint);
    if (!o.empty() && std::find(orders.begin(), orders.end(), o) == orders.end()) orders.push_back(o);
  }
  j["joint_names"] = names;
  if (loaded.scene) {
    const SceneMotion& s = *loaded.scene;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < s.animations.size(); ++i)
      list.push_back({{"index", i},
                      {"name", s.animations[i].name},
                      {"duration_s", s.animations[i].duration_s},
                      {"channels", s.animations[i].channels}});
    j["animations"] = list;
    j["animation"] = s.animation;
    j["fps_from_file"] = s.fps_from_file;
    // 0 means the format states no unit (DirectX .x): null, not a unit of 0 cm.
    j["declared_cm_per_unit"] = s.declared_cm_per_unit > 0 ? nlohmann::ordered_json(s.declared_cm_per_unit)
                                                           : nlohmann::ordered_json(nullptr);
    j["declared_unit"] = s.declared_unit_note;
    j["declared_up"] = s.declared_up;
  }
  j["rotation_orders"] = orders;
  auto synthetic = detect_leading_synthetic_frames(m);
  if (!synthetic) {
    Error e = synthetic.error();
    e.file = file;
    return std::unexpected(e);
  }
  // The first t-pose among them: detect_tpose without a second pass.
  std::optional<std::size_t> tpose;
  for (const SyntheticFrame& s : *synthetic) {
    if (s.kind == SyntheticFrameKind::kTpose) {
      tpose = s.frame;
      break;
    }
  }
  std::vector<std::string> warnings;
  for (const Error& w : m.warnings) warnings.push_back(name_text(w.located_message()));
  j["warnings"] = warnings;
  j["tpose_frame"] = tpose ? nlohmann::ordered_json(*tpose) : nlohmann::ordered_json(nullptr);
  j["leading_synthetic_frames"] = nlohmann::ordered_json::parse(synthetic_frames_json(*synthetic));
  return j;
}

// Names from the file or the command line, made safe for a terminal (text::escape_controls):
// the JSON escapes them itself.
std::string shown(const nlohmann::ordered_json& j) { return text::escape_controls(j.get<std::string>()); }

void print_text(std::ostream& out, const nlohmann::ordered_json& j) {
  fmt::print(out, "file:         {}\n", shown(j["file"]));
  fmt::print(out, "format:       {}\n", j["format"].get<std::string>());
  if (j.contains("skeleton_file")) fmt::print(out, "skeleton:     {}\n", shown(j["skeleton_file"]));
  if (j.contains("animations")) {
    const auto chosen = j["animation"].get<std::size_t>();
    for (const auto& a : j["animations"]) {
      const auto i = a["index"].get<std::size_t>();
      fmt::print(out, "animation {}:  '{}' ({:.3f} s, {} channels){}\n", i, shown(a["name"]),
                 a["duration_s"].get<double>(), a["channels"].get<std::size_t>(),
                 i == chosen ? (j["animations"].size() > 1 && i == 0
                                    ? "  <- read (the first, by default; --animation "
                                      "NAME|INDEX picks another)"
                                    : "  <- read")
                             : "");
    }
    const auto& declared = j["declared_cm_per_unit"];
    fmt::print(out, "declared:     {} ({}), up {}\n",
               declared.is_null() ? std::string("no unit")
                                  : fmt::format("1 unit = {:.6g} cm", declared.get<double>()),
               shown(j["declared_unit"]), j["declared_up"].get<std::string>());
  }
  fmt::print(out, "frames:       {}\n", j["frames"].get<std::size_t>());
  fmt::print(out, "frame time:   {} s ({:.6g} fps{})\n", j["frame_time"].get<double>(),
             j["fps"].get<double>(), j["fps_defaulted"].get<bool>() ? ", default: the file states none" : "");
  const auto frames = j["frames"].get<std::size_t>();
  fmt::print(out, "duration:     {:.3f} s{}\n", j["duration_s"].get<double>(),
             frames == 0 ? std::string() : fmt::format(" (frame 0 to frame {})", frames - 1));
  fmt::print(out, "channels:     {}\n", j["channels"].get<std::size_t>());
  const auto end_sites = j["end_sites"].get<std::size_t>();
  fmt::print(out, "joints:       {} (and {} end site{})\n", j["joints"].get<std::size_t>(), end_sites,
             end_sites == 1 ? "" : "s");
  fmt::print(out, "rotation:     {}\n",
             fmt::join(j["rotation_orders"].get<std::vector<std::string>>(), ", "));
  fmt::print(out, "tpose_frame:  {}\n",
             j["tpose_frame"].is_null() ? std::string("null") : j["tpose_frame"].dump());
  std::vector<std::string> synthetic;
  for (const auto& s : j["leading_synthetic_frames"])
    synthetic.push_back(fmt::format("{} {}", s["frame"].get<std::size_t>(), s["kind"].get<std::string>()));
  fmt::print(out, "synthetic:    {}\n",
             synthetic.empty() ? std::string("none") : fmt::format("{}", fmt::join(synthetic, ", ")));
  for (const auto& w : j["warnings"]) fmt::print(out, "warning:      {}\n", shown(w));
  std::vector<std::string> names;
  for (const auto& name : j["joint_names"]) names.push_back(shown(name));
  fmt::print(out, "joint names:  {}\n", fmt::join(names, ", "));
}

}  // namespace

void add_info_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Describe motion files: joints, channels, frames, T-pose");
  cmd->add_option("files", opts->files, "BVH or AMC files")->required();
  cmd->add_flag("--json", opts->json, "Print JSON: an object for one file, an array for several");
  cmd->add_option("--skeleton", opts->skeleton,
                  "ASF skeleton for AMC input (default: the subject's ASF beside it)");
  add_scene_input_options(*cmd, opts->fps, opts->animation);
  cmd->callback([opts, &ctx] {
    ctx.action = [opts, &ctx]() -> int {
      LoadOptions load;
      load.skeleton = opts->skeleton;
      if (opts->fps > 0) load.fps = opts->fps;
      load.animation = opts->animation;
      // Every file that reads is described; each one that does not is reported on stderr, and
      // then the exit code is 2 (bad input).
      nlohmann::ordered_json all = nlohmann::ordered_json::array();
      int code = kExitOk;
      for (const std::string& file : opts->files) {
        auto loaded = load_motion(file, load);
        if (!loaded) {
          code = report(ctx, loaded.error(), kExitBadInput);
          continue;
        }
        auto described = describe(file, *loaded);
        if (!described) {
          code = report(ctx, described.error(), kExitBadInput);
          continue;
        }
        all.push_back(std::move(*described));
      }
      if (all.empty()) return code;
      const OutputSection printing;  // Ctrl-C: what is printed is printed whole (interrupt.h)
      if (opts->json) {
        ctx.out << (opts->files.size() == 1 ? all[0] : all).dump(2) << '\n';
      } else {
        for (std::size_t i = 0; i < all.size(); ++i) {
          if (i > 0) ctx.out << '\n';
          print_text(ctx.out, all[i]);
        }
      }
      return code;
    };
  });
}

}  // namespace keypose::cli
