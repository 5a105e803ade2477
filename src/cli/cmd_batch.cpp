// keypose batch INPUTS... -o OUTDIR: key frames of every motion under the inputs, one result JSON
// per motion (the JSON of `extract --json`) plus summary.csv and summary.json; and
// keypose batch --merge OUTDIR... -o DIR: one summary over the results of many runs or shards.
// docs/batch.md is the manual.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "cli.h"
#include "extract_common.h"
#include "input_guard.h"
#include "interrupt.h"
#include "keypose/batch.h"
#include "keypose/gltf_export.h"
#include "keypose/io.h"
#include "keypose/workspace.h"
#include "option_checks.h"
#include "output_paths.h"
#include "progress.h"

namespace keypose::cli {

namespace {

namespace fs = std::filesystem;

struct BatchCommandOptions {
  std::vector<std::string> inputs;
  std::string outdir;
  std::size_t jobs = 0;  // 0: all cores
  bool force = false;
  std::string shard;
  bool merge = false;
  bool gltf = false;  // --gltf: NAME.glb beside each NAME.json
  ExtractCliOptions extract;
};

// Writes summary.csv and summary.json (with a shard's own suffix when sharded) into dir.
Result<void> write_summaries(const fs::path& dir, const std::vector<BatchRow>& rows,
                             const std::string& suffix) {
  if (auto r = write_file_atomic(dir / ("summary" + suffix + ".csv"), batch_summary_csv(rows)); !r) return r;
  return write_file_atomic(dir / ("summary" + suffix + ".json"), batch_summary_json(rows));
}

int run_batch(Context& ctx, const BatchCommandOptions& o) {
  auto options = to_extract_options(o.extract);
  if (!options) return report(ctx, options.error(), kExitUsage);
  if (!o.extract.pin.empty())
    return report(ctx, "--pin names frames of one motion; batch runs many (use extract per file)",
                  kExitUsage);
  if (auto ok = check_gltf_request(o.gltf ? "x.glb" : "", false, o.extract.interp); !ok)
    return report(ctx, ok.error(), kExitUsage);
  Shard shard;
  if (!o.shard.empty()) {
    auto s = parse_shard(o.shard);
    if (!s) return report(ctx, s.error(), kExitUsage);
    shard = *s;
  }
  std::vector<fs::path> roots(o.inputs.begin(), o.inputs.end());
  auto all = discover_inputs(roots);
  if (!all) return report(ctx, all.error(), kExitBadInput);
  const std::vector<BatchInput> mine = select_shard(*all, shard);
  const std::string suffix = shard.count > 1 ? fmt::format(".shard-{}-of-{}", shard.index, shard.count) : "";
  if (auto ok = refuse_batch_output_clashes(o.outdir, suffix, mine, o.gltf); !ok)
    return report(ctx, ok.error(), kExitUsage);
  const fs::path outdir = o.outdir;
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec || !fs::is_directory(outdir)) {
    // The reason of the call that failed; none failed when the path exists as something else.
    return report(ctx,
                  fmt::format("{}: cannot create the output folder: {}", o.outdir,
                              ec ? ec.message() : std::string("it exists and is not a folder")),
                  kExitOutput);
  }

  // What a killed run left: keypose's own temporaries of a process that is gone (io.h). A result
  // folder read-only or unreadable is found by the writes below.
  (void)remove_abandoned_temporaries(outdir);  // NOLINT(bugprone-unused-return-value)

  // The per-file job is the library's (run_batch_file, batch.h), as keypose.dask runs it.
  BatchJobOptions job;
  job.extract = *options;
  job.load = to_load_options(o.extract);
  job.output_dir = outdir;
  job.recompute = o.force;
  if (o.gltf) job.glb = extraction_glb;  // --unit-cm, else detected; the up axis turned to +Y
  // A file's error names the option it is about as the flag that gave it (`--joint-error`).
  job.field_name = [extract = job.extract](std::string_view field) { return flag_of_field(field, extract); };
  // Ctrl-C: each file's outputs are written whole or not at all (interrupt.h).
  job.around_writes = [](const std::function<void()>& writes) {
    const OutputSection writing;
    writes();
  };
  // Results of other options or another version are never mixed into this run's summary.
  if (auto current = check_batch_results_current(mine, job); !current) {
    return report(
        ctx, current.error().message + "; give --force to recompute every result, or another output folder",
        kExitUsage);
  }

  std::mutex io_mutex;  // errors and the progress bar share the error stream
  std::size_t failed = 0;
  const std::vector<BatchRow> rows = run_batch_files(
      mine, job, o.jobs,
      [&](const BatchRow& row) {
        if (row.status != "error") return;
        const std::lock_guard lock(io_mutex);
        ++failed;
        show_stage(ctx, "");  // on a terminal the error line replaces the bar (redrawn after it)
        ctx.err << "keypose: error: " << row.error << '\n';
      },
      [&](std::size_t done) {
        if (!ctx.err_is_terminal) return;  // no lock taken for nothing
        const std::lock_guard lock(io_mutex);
        show_files_bar(ctx, done, mine.size(), failed);
      });
  finish_files_bar(ctx);

  const OutputSection writing;  // Ctrl-C before here: no summary; after: a whole one (interrupt.h)
  if (auto w = write_summaries(outdir, rows, suffix); !w) return report(ctx, w.error(), kExitOutput);
  std::size_t ok = 0;
  std::size_t skipped = 0;
  bool output_failed = false;
  for (const BatchRow& r : rows) {
    ok += r.status == "ok" ? 1 : 0;
    skipped += r.status == "skipped" ? 1 : 0;
    output_failed = output_failed || r.output_failed;
  }
  fmt::print(
      ctx.out, "batch: {} file{}{}: {} done, {} skipped (result already there), {} failed; summary in {}\n",
      mine.size(), mine.size() == 1 ? "" : "s",
      shard.count > 1 ? fmt::format(" (shard {}/{} of {})", shard.index, shard.count, all->size()) : "", ok,
      skipped, failed, (outdir / ("summary" + suffix + ".csv")).string());
  if (output_failed) return kExitOutput;
  return failed > 0 ? kExitBadInput : kExitOk;
}

// --merge: every result and error record under the given output folders, one summary.
int run_merge(Context& ctx, const BatchCommandOptions& o) {
  const std::vector<fs::path> folders(o.inputs.begin(), o.inputs.end());
  auto merged = merge_batch_results(folders, /*mixed_records=*/o.force);
  if (!merged) {
    if (merged.error().code == ErrorCode::kMismatch)
      return report(ctx, merged.error().message + "; give --force to merge them anyway", kExitUsage);
    return report(ctx, merged.error(), kExitBadInput);
  }
  const std::vector<BatchRow>& rows = *merged;
  std::size_t failed = 0;
  for (const BatchRow& row : rows) failed += row.status == "error" ? 1 : 0;
  std::error_code ec;
  fs::create_directories(o.outdir, ec);
  const OutputSection writing;  // Ctrl-C: the merged summary is written whole or not at all (interrupt.h)
  if (auto w = write_summaries(o.outdir, rows, ""); !w) return report(ctx, w.error(), kExitOutput);
  fmt::print(ctx.out, "batch --merge: {} results, {} failed; summary in {}\n", rows.size() - failed, failed,
             (fs::path(o.outdir) / "summary.csv").string());
  // As a batch run with failures: the summary is complete, but some motions have no result.
  return failed > 0 ? kExitBadInput : kExitOk;
}

}  // namespace

void add_batch_command(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<BatchCommandOptions>();
  std::string extensions;
  for (std::string_view ext : kBatchMotionExtensions)
    extensions += (extensions.empty() ? "" : " ") + std::string(ext);
  CLI::App* cmd = app.add_subcommand(
      "batch",
      fmt::format("Extract key frames of every motion file ({}) under the inputs: one JSON per motion "
                  "plus summaries",
                  extensions));
  cmd->add_option("inputs", opts->inputs,
                  "Files and folders (searched recursively); with --merge: batch output folders")
      ->required();
  cmd->add_option("-o,--output", opts->outdir, "Output folder (created if missing)")->required();
  cmd->add_option("-j,--jobs", opts->jobs, "Parallel jobs (default: all cores)")->check(whole_at_least(1));
  cmd->add_flag(
      "--force", opts->force,
      "Recompute results that are already in the output folder (needed when they were made with other "
      "options or another keypose version); with --merge: merge results of different options");
  cmd->add_option("--shard", opts->shard,
                  "Take only shard I of N (I/N, 0-based): file p of the sorted list if p mod N == I");
  cmd->add_flag("--merge", opts->merge,
                "Merge the results in the given output folders into one summary in -o");
  cmd->add_flag("--gltf", opts->gltf,
                "Also write NAME.glb, the keys as glTF 2.0 (with --interp slerp or cubic)");
  add_extract_options(*cmd, opts->extract);
  cmd->callback([opts, &ctx] {
    ctx.action = [opts, &ctx]() -> int {
      return opts->merge ? run_merge(ctx, *opts) : run_batch(ctx, *opts);
    };
  });
}

}  // namespace keypose::cli
