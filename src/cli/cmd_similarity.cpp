// keypose similarity FILE --frames A,B,C: the cosine similarity matrix of the paper's Table 1.

#include <fmt/format.h>

#include <fmt/ostream.h>
#include <nlohmann/json.hpp>

#include <charconv>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "cli.h"
#include "extract_common.h"
#include "interrupt.h"
#include "keypose/features.h"
#include "keypose/load.h"
#include "keypose/name_text.h"
#include "option_checks.h"

namespace keypose::cli {

namespace {

struct SimilarityOptions {
  std::string file;
  std::string frames;
  std::vector<std::string> exclude;
  bool json = false;
  std::string skeleton;
  double fps = 0;
  std::string animation;
};

int run_similarity(Context& ctx, const SimilarityOptions& o) {
  std::vector<std::size_t> frames;
  for (const std::string& item : split_list(o.frames)) {
    std::size_t v = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (ec != std::errc{} || ptr != item.data() + item.size()) {
      return report(ctx, fmt::format("--frames: \"{}\" is not a frame index (0-based, file frames)", item),
                    kExitUsage);
    }
    frames.push_back(v);
  }
  if (frames.empty()) return report(ctx, "--frames: give at least one frame index", kExitUsage);
  LoadOptions load;
  load.skeleton = o.skeleton;
  if (o.fps > 0) load.fps = o.fps;
  load.animation = o.animation;
  auto loaded = load_motion(o.file, load);
  if (!loaded) return report(ctx, loaded.error(), kExitBadInput);
  const Motion& m = loaded->motion;
  FeatureOptions fo;
  fo.exclude_joints = o.exclude;
  auto similarity = similarity_matrix(m, frames, fo);
  if (!similarity) {
    Error e = similarity.error();
    e.file = o.file;
    return report(ctx, e, kExitBadInput);
  }
  const std::size_t n = frames.size();
  std::vector<std::vector<double>> matrix(n, std::vector<double>(n));
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) matrix[a][b] = similarity->at(a, b);
  const OutputSection printing;  // Ctrl-C: what is printed is printed whole (interrupt.h)
  if (o.json) {
    nlohmann::ordered_json j;
    j["file"] = name_text(o.file);  // names are bytes, JSON is text
    j["frames"] = frames;
    j["feature_dims"] = similarity->dims;
    j["feature_preset"] = similarity->preset;
    j["matrix"] = matrix;
    ctx.out << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print(ctx.out, "cosine similarity of the feature vectors ({} dims), file frames:\n", similarity->dims);
  fmt::print(ctx.out, "{:>8}", "frame");
  for (std::size_t f : frames) fmt::print(ctx.out, " {:>8}", f);
  fmt::print(ctx.out, "\n");
  for (std::size_t a = 0; a < n; ++a) {
    fmt::print(ctx.out, "{:>8}", frames[a]);
    for (std::size_t b = 0; b < n; ++b) fmt::print(ctx.out, " {:>8.4f}", matrix[a][b]);
    fmt::print(ctx.out, "\n");
  }
  return kExitOk;
}

}  // namespace

void add_similarity_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<SimilarityOptions>();
  CLI::App* cmd =
      app.add_subcommand("similarity", "Cosine similarity matrix of chosen frames (paper Table 1)");
  cmd->add_option("file", opts->file, "BVH or AMC file")->required();
  cmd->add_option("--frames", opts->frames, "File frame indices (0-based), A,B,C,D")->required();
  cmd->add_option("--exclude", opts->exclude, "Joints to drop from the feature vector, NAME,NAME")
      ->delimiter(',');
  cmd->add_flag("--json", opts->json, "Print JSON {\"frames\": [...], \"matrix\": [[...], ...]}");
  cmd->add_option("--skeleton", opts->skeleton, "ASF skeleton for AMC input");
  add_scene_input_options(*cmd, opts->fps, opts->animation);
  cmd->callback([opts, &ctx] { ctx.action = [opts, &ctx] { return run_similarity(ctx, *opts); }; });
}

}  // namespace keypose::cli
