// keypose convert IN OUT.bvh: any motion keypose reads (BVH, ASF/AMC) written as BVH.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "cli.h"
#include "core/text.h"
#include "input_guard.h"
#include "interrupt.h"
#include "keypose/bvh.h"
#include "keypose/gltf.h"
#include "keypose/gltf_export.h"
#include "keypose/io.h"
#include "keypose/load.h"
#include "keypose/units.h"
#include "option_checks.h"

namespace keypose::cli {

namespace {

struct ConvertOptions {
  std::string input;
  std::string output;
  std::string skeleton;
  double fps = 0;  // 0: not given
  std::string animation;
  int decimals = 6;
  double unit_cm = 0;  // glTF output: centimetres per skeleton unit (0: detected, keypose/units.h)
};

// The whole motion as glTF: every frame a key, LINEAR samplers (docs/formats.md, "glTF output").
Result<void> write_motion_gltf(const LoadedMotion& loaded, const ConvertOptions& o) {
  const Motion& m = loaded.motion;
  std::vector<std::size_t> every(m.frames);
  for (std::size_t f = 0; f < every.size(); ++f) every[f] = f;
  auto unit = resolve_unit(loaded, o.unit_cm > 0 ? std::optional<double>(o.unit_cm) : std::nullopt);
  if (!unit) return std::unexpected(unit.error());
  // The skeleton's up axis turned to glTF's +Y, as extract --write-gltf does (gltf_export.h).
  auto exported = gltf_export(m, every, Interpolation::kSlerp, unit->cm_per_unit, 0);
  if (!exported) return std::unexpected(exported.error());
  ReconstructOptions slerp;
  slerp.interpolation = Interpolation::kSlerp;
  return write_gltf(m, every, slerp, exported->options, o.output);
}

std::string lower_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

int convert(Context& ctx, const ConvertOptions& o) {
  const bool gltf = gltf_container_for(o.output).has_value();
  if (lower_extension(o.output) != ".bvh" && !gltf) {
    return report(
        ctx, Error{ErrorCode::kInvalidArgument, o.output, 0, 0, "output must be a .bvh, .glb or .gltf file"},
        kExitUsage);
  }
  const bool amc_input = lower_extension(o.input) == ".amc";
  const bool scene_input = scene_format_of(o.input).has_value();
  if ((!amc_input && !o.skeleton.empty()) || (!amc_input && !scene_input && o.fps > 0)) {
    return report(
        ctx,
        Error{
            ErrorCode::kInvalidArgument, o.input, 0, 0,
            "--skeleton is for AMC input, --fps for AMC and FBX/glTF/Collada input (a BVH states its own frame time and skeleton)"},
        kExitBadInput);
  }
  LoadOptions load;
  load.skeleton = o.skeleton;
  if (o.fps > 0) load.fps = o.fps;
  load.animation = o.animation;
  // Refuse before reading, so that a mistyped command never costs a long read.
  std::vector<std::filesystem::path> inputs{o.input};
  if (!o.skeleton.empty()) inputs.emplace_back(o.skeleton);
  if (auto r = refuse_overwriting_inputs(o.output, inputs); !r) return report(ctx, r.error(), kExitUsage);
  auto loaded = load_motion(o.input, load);
  if (!loaded) return report(ctx, loaded.error(), kExitBadInput);
  if (!loaded->skeleton_file.empty()) {
    // The ASF found beside the AMC is an input too.
    const std::vector<std::filesystem::path> asf{loaded->skeleton_file};
    if (auto r = refuse_overwriting_inputs(o.output, asf); !r) return report(ctx, r.error(), kExitUsage);
  }
  for (const Error& w : loaded->motion.warnings)
    ctx.err << "keypose: warning: " << w.located_message() << '\n';
  const OutputSection writing;  // Ctrl-C: these outputs are written whole or not at all (interrupt.h)
  BvhWriteOptions write;
  write.decimals = o.decimals;
  if (auto r = gltf ? write_motion_gltf(*loaded, o) : write_bvh(loaded->motion, o.output, write); !r)
    return report(ctx, r.error(), write_failure_exit_code(r.error()));
  const Motion& m = loaded->motion;
  fmt::print(ctx.out, "wrote {}: {} frames, {} joints, {} channels, {:.6g} fps{}",
             text::escape_controls(o.output), m.frames, m.skeleton.joints.size(), m.channels(), m.fps(),
             loaded->fps_defaulted ? " (default: the input states none; --fps sets it)" : "");
  if (!loaded->skeleton_file.empty())
    fmt::print(ctx.out, ", skeleton {}", text::escape_controls(loaded->skeleton_file.string()));
  ctx.out << '\n';
  return kExitOk;
}

}  // namespace

void add_convert_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<ConvertOptions>();
  CLI::App* cmd =
      app.add_subcommand("convert", "Write a motion (BVH or ASF/AMC) as BVH, or as glTF 2.0 (.glb/.gltf)");
  cmd->add_option("input", opts->input, "BVH or AMC file")->required();
  cmd->add_option("output", opts->output,
                  "BVH, .glb or .gltf file to write (atomically; never one of the inputs)")
      ->required();
  cmd->add_option("--skeleton", opts->skeleton,
                  "ASF skeleton for AMC input (default: the subject's ASF beside it)");
  add_scene_input_options(*cmd, opts->fps, opts->animation);
  cmd->add_option("--decimals", opts->decimals,
                  "Digits after the decimal point in the BVH (0..17, default 6)")
      ->check(CLI::Range(0, 17));
  cmd->add_option(
         "--unit-cm", opts->unit_cm,
         "glTF output: centimetres per skeleton unit (default: detected from the file, docs/conventions.md \"Units\")")
      ->check(positive_finite());
  cmd->callback([opts, &ctx] { ctx.action = [opts, &ctx]() -> int { return convert(ctx, *opts); }; });
}

}  // namespace keypose::cli
