#pragma once
// One output path named twice (docs/cli.md, "Conventions"): `extract F -o x.json --csv ./x.json`
// would write the JSON and then replace it by the CSV, silently. Every command with several
// outputs refuses that before any work, with a usage error naming both options.

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/batch.h"
#include "keypose/error.h"

namespace keypose::cli {

/// One output of a command: the option that names it ("-o", "--csv") and the path as given.
/// An empty path is an output not asked for and is ignored.
struct NamedOutput {
  std::string_view option;
  std::string path;
};

/// kInvalidArgument (a usage error) when two of outputs name the same file (keypose::same_file,
/// io.h: links followed, the parent folder's real path + the name, so "x.json", "./x.json",
/// "$PWD/x.json" and "d/../x.json" clash, and so do a link and its target; or two names of one
/// existing file, hard links). The message
/// names both options and both paths: "-o x.json and --csv ./x.json name the same file".
Result<void> refuse_repeated_outputs(std::span<const NamedOutput> outputs);

/// batch: the files a run writes into outdir must all differ, and none may be an input. They are
/// each input's result NAME.json, error record NAME.error.json and, with gltf, NAME.glb
/// (BatchInput::name), and the summaries "summary" + suffix + ".csv" and ".json". Names clash
/// only for inputs given directly with unusual names (an input file named "summary" has the
/// result summary.json; "x.error" has the result x.error.json, the error record of "x"), and an
/// input given directly may lie in outdir (`batch out/summary.csv -o out`). kInvalidArgument
/// naming the input and the file.
Result<void> refuse_batch_output_clashes(const std::filesystem::path& outdir, const std::string& suffix,
                                         std::span<const BatchInput> inputs, bool gltf);

}  // namespace keypose::cli
