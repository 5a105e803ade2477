// keypose batch INPUTS... -o OUTDIR: key frames of every motion under the inputs, one result JSON
// per motion (the JSON of `extract --json`) plus summary.csv and summary.json; and
// keypose batch --merge OUTDIR... -o DIR: one summary over the results of many runs or shards.
// docs/batch.md is the manual.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <ostream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "cli.h"
#include "extract_common.h"
#include "input_guard.h"
#include "interrupt.h"
#include "keypose/batch.h"
#include "keypose/gltf.h"
#include "keypose/gltf_export.h"
#include "keypose/io.h"
#include "keypose/name_text.h"
#include "keypose/result_json.h"
#include "keypose/version.h"
#include "option_checks.h"
#include "output_paths.h"
#include "progress.h"

namespace keypose::cli {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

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

constexpr const char* kErrorSuffix = ".error.json";

std::optional<Json> read_json(const fs::path& path) {
  auto text = read_file(path);
  if (!text) return std::nullopt;
  Json j = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

template <typename T>
std::optional<T> get(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return std::nullopt;
  return j[key].get<T>();
}

// What made a result (docs/batch.md, "Reruns"): the keypose version, the extraction options, the
// load options and --gltf. Written into every result as "run"; a rerun whose record differs from
// a result's is refused before any work unless --force.
std::string run_record(const ExtractOptions& options, const BatchCommandOptions& o) {
  Json r;
  r["keypose_version"] = kVersion;
  r["options"] = Json::parse(extract_options_json(options));
  r["load"] = {{"skeleton", name_text(o.extract.skeleton)},
               {"fps", o.extract.fps > 0 ? Json(o.extract.fps) : Json(nullptr)}};
  r["gltf"] = o.gltf;
  return r.dump();
}

// The first difference between two run records, for the message ("options.method: \"cosine\"
// here, \"uniform\" now").
std::string record_difference(const Json& was, const Json& now, const std::string& at = "") {
  if (was.is_object() && now.is_object()) {
    for (const auto& [key, value] : now.items()) {
      const std::string path = at.empty() ? key : at + "." + key;
      if (!was.contains(key)) return fmt::format("{}: missing in the result", path);
      if (auto d = record_difference(was[key], value, path); !d.empty()) return d;
    }
    return {};
  }
  if (was == now) return {};
  return fmt::format("{}: {} in the result, {} now", at, was.dump(), now.dump());
}

// The result at path when it holds a run record other than record: the difference, else empty
// (also when the file is missing or not a result: it is recomputed either way).
std::string stale_result(const fs::path& path, const Json& record) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return {};
  auto j = read_json(path);
  if (!j || !j->is_object() || !j->contains("key_count")) return {};
  if (!j->contains("run")) return "made by a keypose that did not record its options";
  return record_difference((*j)["run"], record);
}

// The identity of an input in a result's run record: "input" (the motion file) and, for an AMC,
// "skeleton_input" (its ASF, with its path). Hashes as 16 hex digits (a JSON number would lose
// bits beyond 2^53 in many readers).
Json identity_json(const InputIdentity& id) {
  return {{"size", id.size},
          {"mtime_ns", id.mtime_ns},
          {"content_hash", fmt::format("{:016x}", id.content_hash)}};
}

// True when the run record of a result names the identity `now` for its input, and, if it names
// a skeleton file, that file is still what it was. A result without them (an older keypose) is
// not known to be current.
bool input_unchanged(const Json& result, const std::optional<InputIdentity>& now) {
  if (!now || !result.is_object() || !result.contains("run")) return false;
  const Json& run = result["run"];
  if (!run.is_object() || !run.contains("input") || run["input"] != identity_json(*now)) return false;
  if (!run.contains("skeleton_input")) return true;
  const Json& sk = run["skeleton_input"];
  if (!sk.is_object() || !sk.contains("file") || !sk["file"].is_string()) return false;
  auto skeleton_now = input_identity(sk["file"].get<std::string>());
  if (!skeleton_now) return false;
  Json expected = identity_json(*skeleton_now);
  expected["file"] = sk["file"];  // as written: the identity, then the file
  return sk == expected;
}

// A run record without the fields that belong to one input: what must agree between the results
// of one summary (--merge).
Json options_of_record(Json record) {
  if (record.is_object()) {
    record.erase("input");
    record.erase("skeleton_input");
  }
  return record;
}

// Writes summary.csv and summary.json (with a shard's own suffix when sharded) into dir.
Result<void> write_summaries(const fs::path& dir, const std::vector<BatchRow>& rows,
                             const std::string& suffix) {
  if (auto r = write_file_atomic(dir / ("summary" + suffix + ".csv"), batch_summary_csv(rows)); !r) return r;
  return write_file_atomic(dir / ("summary" + suffix + ".json"), batch_summary_json(rows));
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

// Marks row as failed with error and writes the file's .error.json (what --merge counts).
void record_error(BatchRow& row, const Error& error, const fs::path& err_record) noexcept {
  const OutputSection writing;  // Ctrl-C: the record is written whole or not at all (interrupt.h)
  row.status = "error";         // before anything that allocates: out of memory, the row still says so
  try {
    row = batch_error_row(row.file, row.result, error.located_message(), row.time_ms);
    Json e;
    e["file"] = name_text(row.file);
    e["status"] = "error";
    e["error_code"] = error_code_name(error.code);
    e["message"] = name_text(row.error);
    // NOLINTNEXTLINE(bugprone-unused-return-value): best effort; the error is on stderr and in the summary
    (void)write_file_atomic(err_record, e.dump(2) + "\n");
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): nothing more can be done
    // Out of memory even for the record: the summary row still says "error".
  }
}

// The per-file job: skip an existing result, else load + extract + write atomically. Never
// throws (a bad_alloc on a hostile file becomes that file's error).
BatchRow run_one(const BatchInput& in, const fs::path& outdir, const BatchCommandOptions& o,
                 const Json& record, Workspace& workspace) {
  BatchRow row;
  row.file = in.path.string();
  row.result = in.name + ".json";
  const fs::path out = outdir / row.result;
  const fs::path err_record = outdir / (in.name + kErrorSuffix);
  try {
    std::error_code ec;
    // The input as it is now (size, time, hash): a result of other bytes is recomputed.
    std::optional<InputIdentity> identity;
    if (auto id = input_identity(in.path)) identity = *id;
    bool result_of_other_bytes = false;  // a result of other bytes is there
    if (!o.force && fs::exists(out, ec)) {
      if (auto text = read_file(out); text) {
        const Json existing = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
        auto done = batch_row_from_result(*text);
        if (done && input_unchanged(existing, identity)) {
          done->file = in.path.string();
          done->result = row.result;
          done->status = "skipped";
          return *done;
        }
        result_of_other_bytes = done.has_value();
      }
      // Not a result (cannot be half-written: writes are atomic, so someone else's file), or the
      // input changed since: redo it.
    }
    const auto start = std::chrono::steady_clock::now();
    auto run = load_and_extract(in.path.string(), o.extract, {}, &workspace);
    struct GiveBack {  // the run's buffers to the next file, on every return below
      Workspace& workspace;
      std::expected<ExtractRun, RunFailure>& result;
      ~GiveBack() {
        if (result) workspace.give_back(std::move(result->extraction));
      }
    } give_back{workspace, run};
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    fs::create_directories(out.parent_path(), ec);
    if (!run) {
      row.time_ms = ms;
      record_error(row, run.error().error, err_record);
      if (o.force || result_of_other_bytes)
        remove_quietly(out);  // a result of earlier bytes or options would mislead
      return row;
    }
    const Extraction& ex = run->extraction;
    Json file_record = record;
    if (identity) file_record["input"] = identity_json(*identity);
    if (!run->loaded.skeleton_file.empty()) {
      if (auto sk = input_identity(run->loaded.skeleton_file)) {
        Json j = identity_json(*sk);
        j["file"] = run->loaded.skeleton_file.string();
        file_record["skeleton_input"] = std::move(j);
      }
    }
    const std::string json = extraction_json(
        ex,
        {.indent = 2, .batch_time_ms = ms, .run_record = file_record.dump(), .gltf_record = std::nullopt});
    const std::vector<fs::path> inputs{in.path};
    auto output_failure = [&row](const Error& e) {
      row = batch_error_row(row.file, row.result, e.located_message(), row.time_ms);
      row.output_failed = true;
      return row;
    };
    if (auto refused = refuse_overwriting_inputs(out, inputs); !refused)
      return output_failure(refused.error());
    std::optional<std::string> glb;
    if (o.gltf) {
      // --unit-cm, else detected; the skeleton's up axis turned to glTF's +Y (gltf_export.h).
      auto exported = gltf_export(ex);
      if (!exported) return output_failure(exported.error());
      auto bytes =
          gltf_bytes(ex.analysed, ex.file_keys(), ex.reconstruct, exported->options, GltfContainer::kGlb);
      if (!bytes) {
        // More joints than glTF holds is this file's bad input (an error row and record, which
        // --merge counts), not a failed write.
        if (write_failure_exit_code(bytes.error()) == kExitBadInput) {
          record_error(row, bytes.error(), err_record);
          return row;
        }
        return output_failure(bytes.error());
      }
      glb = std::move(*bytes);
    }
    // The glTF and the JSON together or neither (io.h, OutputTransaction): a result that is there
    // (and so skipped next time) has its glTF.
    const OutputSection writing;  // Ctrl-C: this file's outputs are written whole or not at all (interrupt.h)
    OutputTransaction outputs_of_file;
    if (glb) {
      if (auto w = outputs_of_file.stage(outdir / (in.name + ".glb"), *glb); !w)
        return output_failure(w.error());
    }
    if (auto w = outputs_of_file.stage(out, json + "\n"); !w) return output_failure(w.error());
    if (auto w = outputs_of_file.commit(); !w) return output_failure(w.error());
    remove_quietly(err_record);
    return batch_row(ex, row.result, ms);
  } catch (const std::bad_alloc&) {
    // An error record as for any bad input, so that --merge counts this file as failed.
    record_error(row, Error{ErrorCode::kLimit, row.file, 0, 0, "out of memory processing the motion"},
                 err_record);
    return row;
  } catch (const std::exception& e) {
    record_error(row, Error{ErrorCode::kIo, row.file, 0, 0, e.what()}, err_record);
    return row;
  }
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

  // Results of other options or another version are never mixed into this run's summary.
  const std::string record = run_record(*options, o);
  const Json record_json = Json::parse(record);
  if (!o.force) {
    for (const BatchInput& in : mine) {
      const fs::path out = outdir / (in.name + ".json");
      if (auto d = stale_result(out, record_json); !d.empty()) {
        return report(
            ctx,
            fmt::format("{}: this result was made with other options or another keypose ({}); give --force "
                        "to recompute every result, or another output folder",
                        out.string(), d),
            kExitUsage);
      }
    }
  }

  std::vector<BatchRow> rows(mine.size());
  std::mutex io_mutex;  // errors and the progress bar share the error stream
  std::size_t failed = 0;
  const std::size_t jobs = o.jobs == 0 ? default_jobs() : o.jobs;
  // The jobs share --threads (default: the machine's CPUs), so that files extracted at once by
  // threaded selectors do not keep jobs x CPUs threads busy.
  BatchCommandOptions per_job = o;
  per_job.extract.threads =
      threads_per_job(o.extract.threads, std::min(jobs, std::max<std::size_t>(mine.size(), 1)));
  // One worker goes through the files in their sorted order; several take the largest first.
  std::vector<std::size_t> order(mine.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (jobs > 1) order = largest_first_order(mine);
  // One workspace per worker (workspace.h): each file reuses the buffers of the one before.
  std::vector<std::unique_ptr<Workspace>> idle_workspaces;
  idle_workspaces.reserve(jobs + 1);  // so that giving one back never allocates
  std::mutex workspace_mutex;
  auto lease_workspace = [&] {
    const std::lock_guard lock(workspace_mutex);
    if (idle_workspaces.empty()) return std::make_unique<Workspace>();
    auto w = std::move(idle_workspaces.back());
    idle_workspaces.pop_back();
    return w;
  };
  run_parallel(
      mine.size(), jobs,
      [&](std::size_t k) {
        const std::size_t i = order[k];
        std::unique_ptr<Workspace> workspace = lease_workspace();
        rows[i] = run_one(mine[i], outdir, per_job, record_json, *workspace);
        {
          const std::lock_guard lock(workspace_mutex);
          idle_workspaces.push_back(std::move(workspace));
        }
        if (rows[i].status == "error") {
          std::lock_guard lock(io_mutex);
          ++failed;
          show_stage(ctx, "");  // on a terminal the error line replaces the bar (redrawn after it)
          ctx.err << "keypose: error: " << rows[i].error << '\n';
        }
      },
      [&](std::size_t done) {
        if (!ctx.err_is_terminal) return;  // no lock taken for nothing
        std::lock_guard lock(io_mutex);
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
  std::map<std::string, BatchRow> by_result;  // sorted by result name; the first folder given wins
  std::optional<std::pair<std::string, Json>> first_record;  // the first result's run record
  for (const std::string& dir_text : o.inputs) {
    const fs::path dir = dir_text;
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      return report(ctx, fmt::format("{}: not a batch output folder", dir_text), kExitBadInput);
    std::vector<fs::path> files;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (it->is_regular_file() && name.ends_with(".json") && !name.starts_with(".") &&
          !is_batch_summary_file(it->path().lexically_relative(dir).generic_string()))
        files.push_back(it->path());
    }
    if (ec)
      return report(ctx, fmt::format("{}: cannot read folder: {}", dir_text, ec.message()), kExitBadInput);
    for (const fs::path& f : files) {
      const std::string rel = f.lexically_relative(dir).generic_string();
      const bool is_error = rel.ends_with(kErrorSuffix);
      const std::string result =
          is_error ? rel.substr(0, rel.size() - std::string_view(kErrorSuffix).size()) + ".json" : rel;
      BatchRow row;
      if (is_error) {
        auto j = read_json(f);
        if (!j) continue;
        row = batch_error_row(get<std::string>(*j, "file").value_or(""), result,
                              get<std::string>(*j, "message").value_or(""), std::nullopt);
      } else {
        auto text = read_file(f);
        if (!text) continue;
        auto done = batch_row_from_result(*text);
        if (!done) continue;
        // One summary holds results of one option set (the run record), unless --force.
        const Json j = Json::parse(*text, nullptr, false);
        const Json record = j.is_object() && j.contains("run") ? options_of_record(j["run"]) : Json(nullptr);
        if (!first_record) {
          first_record = {f.string(), record};
        } else if (!o.force && record != first_record->second) {
          const std::string d = record.is_null() || first_record->second.is_null()
                                    ? std::string("one was made by a keypose that did not record its options")
                                    : record_difference(first_record->second, record);
          return report(
              ctx,
              fmt::format("{} and {} were made with other options or keypose versions ({}); give --force "
                          "to merge them anyway",
                          first_record->first, f.string(), d),
              kExitUsage);
        }
        row = std::move(*done);
        row.status = "ok";
      }
      row.result = result;
      auto [pos, inserted] = by_result.try_emplace(result, row);
      // A result beats an error record of the same name (the file was fixed and rerun).
      if (!inserted && pos->second.status == "error" && row.status == "ok") pos->second = row;
    }
  }
  std::vector<BatchRow> rows;
  std::size_t failed = 0;
  for (auto& [name, row] : by_result) {
    failed += row.status == "error" ? 1 : 0;
    rows.push_back(std::move(row));
  }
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
  CLI::App* cmd = app.add_subcommand(
      "batch", "Extract key frames of every .bvh/.amc under the inputs: one JSON per motion plus summaries");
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
