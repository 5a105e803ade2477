// keypose extract FILE: the paper's key frames of one motion, its reconstruction and error.

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "core/text.h"
#include "extract_common.h"
#include "file_frames.h"
#include "input_guard.h"
#include "interrupt.h"
#include "keypose/bvh.h"
#include "keypose/gltf.h"
#include "keypose/gltf_export.h"
#include "keypose/io.h"
#include "keypose/result_json.h"
#include "output_paths.h"
#include "progress.h"

namespace keypose::cli {

namespace {

struct ExtractCommandOptions {
  std::string file;
  ExtractCliOptions extract;
  bool json = false;
  std::string output;
  std::string csv;
  std::string write_keys;
  std::string write_reconstruction;
  std::string write_gltf;      // --write-gltf OUT.glb|OUT.gltf
  bool gltf_original = false;  // --gltf-original
};

// The keys as glTF, played as keypose rebuilt them (docs/formats.md, "glTF output"), with the
// run's unit (--unit-cm, else detected) and the skeleton's up axis turned to glTF's +Y.
Result<std::string> keys_gltf(const Extraction& ex, const GltfExport& exported,
                              const ExtractCommandOptions& o) {
  GltfOptions g = exported.options;
  g.include_original = o.gltf_original;
  auto container = gltf_container_for(o.write_gltf);
  if (!container) return std::unexpected(container.error());
  auto bytes = gltf_bytes(ex.analysed, ex.file_keys(), ex.reconstruct, g, *container);
  if (!bytes && bytes.error().file.empty()) {
    Error e = bytes.error();
    e.file = o.write_gltf;
    return std::unexpected(std::move(e));
  }
  return bytes;
}

std::string keys_csv(const Extraction& ex) {
  std::string s = "key,frame,time_s\n";
  for (std::size_t i = 0; i < ex.selection.keys.size(); ++i) {
    const std::size_t f = ex.file_frame(ex.selection.keys[i]);
    s += fmt::format("{},{},{}\n", i, f, static_cast<double>(f) * ex.analysed.frame_time);
  }
  return s;
}

// The key frames alone, as a BVH with the file's frame time (keys are not evenly spaced; the
// BVH holds the poses, the CSV holds where they are).
Motion key_motion(const Extraction& ex) {
  Motion m;
  m.skeleton = ex.analysed.skeleton;
  m.frame_time = ex.analysed.frame_time;
  m.format = ex.analysed.format;
  m.frames = ex.selection.keys.size();
  for (std::size_t k : ex.selection.keys) {
    const auto row = ex.analysed.frame(k);
    m.values.insert(m.values.end(), row.begin(), row.end());
  }
  return m;
}

void print_summary(std::ostream& out, const Extraction& ex) {
  using text::escape_controls;  // names from the file or the command line, safe for a terminal
  fmt::print(out, "file:         {}\n", escape_controls(ex.source_file));
  fmt::print(out, "frames:       {} analysed of {} in the file", ex.analysed.frames, ex.frames_in_file);
  if (!ex.skipped_frames.empty())  // "skipped frame 0, T-pose": a frame number, not a count
    fmt::print(out, " (skipped frame{} {})", ex.skipped_frames.size() == 1 ? "" : "s",
               synthetic_frames_text(ex.leading_synthetic));
  fmt::print(out, "\n");
  fmt::print(out, "features:     {} dims of {} channels, preset {}", ex.features.dims, ex.analysed.channels(),
             ex.features.preset.empty() ? std::string("(--exclude)") : ex.features.preset);
  if (!ex.features.excluded_joints.empty())
    fmt::print(out, ", excluded {}",
               escape_controls(fmt::format("{}", fmt::join(ex.features.excluded_joints, ", "))));
  fmt::print(out, "\n");
  std::vector<std::string> params;
  for (const auto& [name, value] : ex.selection.params) params.push_back(fmt::format("{}={}", name, value));
  fmt::print(out, "method:       {} ({})\n", ex.selection.method, fmt::join(params, ", "));
  fmt::print(out, "key frames:   {} ({:.2f} % of the analysed frames){}\n", ex.selection.keys.size(),
             ex.compression_ratio_pct(), ex.selection.last_key_added ? ", last frame added as a key" : "");
  fmt::print(out, "keys:         {}\n", fmt::join(ex.file_keys(), " "));
  fmt::print(out, "error E:      {:.6g} (all channels), {:.6g} (feature dims), {} interpolation\n",
             ex.paper_E, ex.feature_E, interpolation_name(ex.reconstruct.interpolation));
  if (ex.position) {
    const PositionError& p = *ex.position;
    fmt::print(out, "position:     mean {:.3f} cm, max {:.3f} cm (frame {}, {}) after forward kinematics\n",
               p.mean_cm, p.max_cm, ex.file_frame(p.worst.frame), escape_controls(p.worst.joint_name));
    if (ex.angles_measured) {
      // The joint with the largest angle, among those with rotation channels (skeleton order: the
      // first of equal ones).
      const Skeleton& sk = ex.analysed.skeleton;
      std::optional<std::size_t> worst;
      for (std::size_t j = 0; j < sk.joints.size(); ++j) {
        const bool rotates = std::any_of(sk.joints[j].channels.begin(), sk.joints[j].channels.end(),
                                         [](ChannelType c) { return is_rotation(c); });
        if (rotates && (!worst || p.joint_max_deg[j] > p.joint_max_deg[*worst])) worst = j;
      }
      fmt::print(out, "angles:       mean {:.3f} deg, max {:.3f} deg{} (local joint rotations)\n",
                 p.angle_mean_deg, p.angle_max_deg,
                 worst ? fmt::format(" ({})", escape_controls(sk.joints[*worst].name)) : std::string());
    }
  }
  if (!ex.joint_promises.empty() || ex.contact_promise_cm > 0.0) {
    // One line: each promise, its largest measured value and whether it is met.
    std::vector<std::string> kept;
    if (ex.contact_promise_cm > 0.0 && ex.foot_slide) {
      const double m = ex.foot_slide->max_contact_error_cm;
      kept.push_back(fmt::format("contacts <= {:g} cm: {:.3f} ({})", ex.contact_promise_cm, m,
                                 m <= ex.contact_promise_cm ? "met" : "NOT met"));
    }
    for (const JointPromiseKept& k : ex.joint_promises) {
      std::vector<std::string> parts;
      if (k.rule.max_error_cm > 0.0)
        parts.push_back(fmt::format("<= {:g} cm: {:.3f}", k.rule.max_error_cm, k.measured_max_cm));
      if (k.rule.max_angle_deg > 0.0)
        parts.push_back(fmt::format("<= {:g} deg: {:.3f}", k.rule.max_angle_deg, k.measured_max_deg));
      kept.push_back(fmt::format("{} ({} joint{}) {} ({})", escape_controls(k.rule.pattern), k.joints.size(),
                                 k.joints.size() == 1 ? "" : "s", fmt::join(parts, ", "),
                                 k.met ? "met" : "NOT met"));
    }
    fmt::print(out, "promises:     {}\n", fmt::join(kept, "; "));
  }
  if (!ex.contacts) {
    fmt::print(out, "contacts:     none ({})\n", escape_controls(ex.contacts_note));
    return;
  }
  const Contacts& c = *ex.contacts;
  std::vector<std::string> feet;
  for (std::size_t j : c.joints) {
    const auto n = std::count_if(c.intervals.begin(), c.intervals.end(),
                                 [j](const ContactInterval& i) { return i.joint == j; });
    feet.push_back(fmt::format("{} {}", escape_controls(ex.analysed.skeleton.joints[j].name), n));
  }
  fmt::print(
      out,
      "contacts:     {} frames in {} stretches ({}; within {:g} cm of the floor, at most {:g} cm/s, {}{} up)\n",
      c.contact_frames(), c.intervals.size(), fmt::join(feet, ", "), c.options.height_cm,
      c.options.speed_cm_per_s, c.up_sign < 0 ? '-' : '+', "XYZ"[c.up_axis]);
  if (ex.foot_slide) {
    const FootSlide& f = *ex.foot_slide;
    fmt::print(
        out,
        "foot slide:   {:.3f} cm/s rebuilt vs {:.3f} cm/s source on contact frames, max contact error {:.3f} cm, "
        "skating ratio {:.3f} vs {:.3f}\n",
        f.reconstruction_cm_per_s, f.source_cm_per_s, f.max_contact_error_cm, f.reconstruction_skating_ratio,
        f.source_skating_ratio);
  }
}

int run_extract(Context& ctx, const ExtractCommandOptions& o) {
  if (auto opts = to_extract_options(o.extract); !opts) return report(ctx, opts.error(), kExitUsage);
  // Refuse every output that names an input before doing any work.
  std::vector<std::filesystem::path> inputs{o.file};
  if (!o.extract.skeleton.empty()) inputs.emplace_back(o.extract.skeleton);
  for (const std::string* out : {&o.output, &o.csv, &o.write_keys, &o.write_reconstruction, &o.write_gltf}) {
    if (out->empty()) continue;
    if (auto ok = refuse_overwriting_inputs(*out, inputs); !ok) return report(ctx, ok.error(), kExitUsage);
  }
  const NamedOutput outputs[] = {{"-o", o.output},
                                 {"--csv", o.csv},
                                 {"--write-keys", o.write_keys},
                                 {"--write-reconstruction", o.write_reconstruction},
                                 {"--write-gltf", o.write_gltf}};
  if (auto ok = refuse_repeated_outputs(outputs); !ok) return report(ctx, ok.error(), kExitUsage);
  if (auto ok = check_gltf_request(o.write_gltf, o.gltf_original, o.extract.interp); !ok)
    return report(ctx, ok.error(), kExitUsage);
  // On a terminal: the library call runs the selection and then the position error (pipeline.h).
  ElapsedStage stage(ctx,
                     "keypose extract: selecting keys (" + o.extract.method + ") and measuring the error");
  // --write-reconstruction puts the skipped leading frames back in front (file_frames.h).
  auto run = load_and_extract(o.file, o.extract, {.loaded_motion = !o.write_reconstruction.empty()});
  stage.done();
  if (!run) return report(ctx, run.error().error, run.error().exit_code);
  if (!run->loaded.skeleton_file.empty()) {
    for (const std::string* out :
         {&o.output, &o.csv, &o.write_keys, &o.write_reconstruction, &o.write_gltf}) {
      if (out->empty()) continue;
      const std::filesystem::path asf[] = {run->loaded.skeleton_file};
      if (auto ok = refuse_overwriting_inputs(*out, asf); !ok) return report(ctx, ok.error(), kExitUsage);
    }
  }
  const Extraction& ex = run->extraction;
  std::optional<GltfExport> exported;
  ResultJsonOptions json_options;
  if (!o.write_gltf.empty()) {
    auto e = gltf_export(ex);
    if (!e) return report(ctx, e.error(), kExitBadInput);
    exported = std::move(*e);
    json_options.gltf_record = gltf_export_json(*exported, o.write_gltf);
  }
  const std::string json = extraction_json(ex, json_options);
  // Every output's content first; then each is staged beside its path and all are renamed into
  // place together: a failure leaves none of the new files and every old one as it was (io.h).
  std::vector<std::pair<const std::string*, std::string>> contents;
  if (!o.output.empty()) contents.emplace_back(&o.output, json + "\n");
  if (!o.csv.empty()) contents.emplace_back(&o.csv, keys_csv(ex));
  if (!o.write_keys.empty()) {
    auto text = format_bvh(key_motion(ex));
    if (!text) return report(ctx, text.error(), kExitOutput);
    contents.emplace_back(&o.write_keys, std::move(*text));
  }
  if (!o.write_reconstruction.empty()) {
    auto rebuilt = reconstruction_in_file_frames(run->loaded.motion, ex);
    if (!rebuilt) return report(ctx, rebuilt.error(), kExitBadInput);
    auto text = format_bvh(*rebuilt);
    if (!text) return report(ctx, text.error(), kExitOutput);
    contents.emplace_back(&o.write_reconstruction, std::move(*text));
  }
  if (!o.write_gltf.empty()) {
    auto bytes = keys_gltf(ex, *exported, o);
    if (!bytes) return report(ctx, bytes.error(), write_failure_exit_code(bytes.error()));
    contents.emplace_back(&o.write_gltf, std::move(*bytes));
  }
  const OutputSection writing;  // Ctrl-C: these outputs are written whole or not at all (interrupt.h)
  OutputTransaction outputs_of_extract;
  for (const auto& [path, content] : contents) {
    if (auto ok = outputs_of_extract.stage(*path, content); !ok) return report(ctx, ok.error(), kExitOutput);
  }
  if (auto ok = outputs_of_extract.commit(); !ok) return report(ctx, ok.error(), kExitOutput);
  if (o.json) {
    ctx.out << json << '\n';
  } else {
    print_summary(ctx.out, ex);
    print_unit(ctx.out, ex.unit);  // units
  }
  if (!ex.unit.warning.empty()) warn(ctx, o.file, ex.unit.warning);
  if (exported) {
    for (const std::string& w : exported->warnings) warn(ctx, o.write_gltf, w);
  }
  return kExitOk;
}

}  // namespace

void add_extract_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<ExtractCommandOptions>();
  CLI::App* cmd =
      app.add_subcommand("extract", "Key frames of a motion (the paper's cosine method by default)");
  cmd->add_option("file", opts->file, "BVH or AMC file")->required();
  add_extract_options(*cmd, opts->extract);
  cmd->add_flag("--json", opts->json, "Print the result as JSON (docs/cli.md)");
  cmd->add_option("-o,--output", opts->output, "Write the JSON result to this file");
  cmd->add_option("--csv", opts->csv, "Write the keys as CSV: key,frame,time_s (file frames)");
  cmd->add_option("--write-keys", opts->write_keys, "Write the key frames alone as a BVH");
  cmd->add_option(
      "--write-reconstruction", opts->write_reconstruction,
      "Write the motion rebuilt from the keys as a BVH, in the file's frames (skipped leading frames as "
      "in the file)");
  cmd->add_option(
      "--write-gltf", opts->write_gltf,
      "Write the keys as glTF 2.0 (.glb or .gltf) at their times, played with --interp slerp or cubic");
  cmd->add_flag("--gltf-original", opts->gltf_original,
                "--write-gltf: the original motion as a second animation");
  cmd->callback([opts, &ctx] { ctx.action = [opts, &ctx] { return run_extract(ctx, *opts); }; });
}

}  // namespace keypose::cli
