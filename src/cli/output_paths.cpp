// Refusing one output path named twice (output_paths.h).

#include "output_paths.h"

#include <fmt/format.h>

#include "input_guard.h"
#include "keypose/io.h"

#include <string>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

namespace keypose::cli {

namespace fs = std::filesystem;

Result<void> refuse_repeated_outputs(std::span<const NamedOutput> outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].path.empty()) continue;
    for (std::size_t k = i + 1; k < outputs.size(); ++k) {
      if (outputs[k].path.empty() || !same_file(outputs[i].path, outputs[k].path)) continue;
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("{} {} and {} {} name the same file: give each output its own path",
                              outputs[i].option, outputs[i].path, outputs[k].option, outputs[k].path));
    }
  }
  return {};
}

Result<void> refuse_batch_output_clashes(const fs::path& outdir, const std::string& suffix,
                                         std::span<const BatchInput> inputs, bool gltf) {
  // Every file the run may write, relative to outdir, and what it is.
  std::unordered_map<std::string, std::string> written;
  written.emplace("summary" + suffix + ".csv", "the summary");
  written.emplace("summary" + suffix + ".json", "the summary");
  for (const BatchInput& in : inputs) {
    const std::string input = in.path.string();
    std::vector<std::pair<std::string, std::string>> files = {
        {in.name + ".json", "the result of " + input},
        {in.name + ".error.json", "the error record of " + input}};
    if (gltf) files.emplace_back(in.name + ".glb", "the glTF of " + input);
    for (auto& [name, what] : files) {
      const std::string path = (outdir / name).string();
      if (auto [at, fresh] = written.emplace(fs::path(name).lexically_normal().generic_string(), what);
          !fresh) {
        return fail(ErrorCode::kInvalidArgument, input, 0, 0,
                    fmt::format("{} would be {} too ({}): rename the input or give it in a folder", what,
                                at->second, path));
      }
    }
  }
  // An input given directly inside the output folder must not be one of those files: compared as
  // written (a link there would be written through) and resolved.
  std::error_code ec;
  const fs::path out_as_written = fs::absolute(outdir, ec).lexically_normal();
  const fs::path out_resolved = output_identity(outdir);
  std::vector<fs::path> input_paths;
  for (const BatchInput& in : inputs) {
    input_paths.push_back(in.path);
    for (const fs::path& rel :
         {fs::absolute(in.path, ec).lexically_normal().lexically_relative(out_as_written),
          output_identity(in.path).lexically_relative(out_resolved)}) {
      if (rel.empty() || *rel.begin() == "..") continue;
      if (auto at = written.find(rel.generic_string()); at != written.end()) {
        return fail(ErrorCode::kInvalidArgument, in.path.string(), 0, 0,
                    fmt::format("this input would be replaced by {}: choose another -o folder", at->second));
      }
    }
  }
  // A summary left by an earlier run may be a link to an input: it would be written through.
  for (const char* ext : {".csv", ".json"}) {
    const fs::path summary = outdir / ("summary" + suffix + ext);
    if (auto ok = refuse_overwriting_inputs(summary, input_paths); !ok) return ok;
  }
  return {};
}

}  // namespace keypose::cli
