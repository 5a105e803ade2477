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
#include <new>
#include <memory>
#include <mutex>
#include <numeric>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <system_error>
#include <vector>

#include "cli.h"
#include "extract_common.h"
#include "keypose/batch.h"
#include "keypose/gltf.h"
#include "keypose/io.h"
#include "option_checks.h"
#include "output_paths.h"
#include "position_common.h"
#include "progress.h"
#include "interrupt.h"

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

// One line of the summary.
struct Row {
  std::string file;    // the input file as found
  std::string result;  // result path relative to the output folder
  std::string status;  // ok (computed now), skipped (result was there), error
  std::optional<std::size_t> frames;
  std::optional<std::size_t> keys;
  std::optional<double> ratio_pct;
  std::optional<double> paper_E;
  std::optional<double> position_mean_cm;
  std::optional<double> position_max_cm;
  std::optional<double> time_ms;
  std::string error;
  bool output_failed = false;  // the result could not be written (exit 3)
};

constexpr const char* kErrorSuffix = ".error.json";

template <typename T>
std::optional<T> get(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return std::nullopt;
  try {
    return j[key].get<T>();
  } catch (const Json::exception&) {
    return std::nullopt;
  }
}

// Fills the numbers of a row from a result JSON; false if it is not one.
bool fill_from_result(Row& row, const Json& j) {
  if (!j.is_object() || !j.contains("file") || !j.contains("key_count")) return false;
  row.file = get<std::string>(j, "file").value_or(row.file);
  row.frames = get<std::size_t>(j, "frames");
  row.keys = get<std::size_t>(j, "key_count");
  row.ratio_pct = get<double>(j, "compression_ratio_pct");
  if (j.contains("error")) {
    row.paper_E = get<double>(j["error"], "paper_E");
    row.position_mean_cm = get<double>(j["error"], "position_mean_cm");
    row.position_max_cm = get<double>(j["error"], "position_max_cm");
  }
  row.time_ms = get<double>(j, "batch_time_ms");
  return true;
}

std::optional<Json> read_json(const fs::path& path) {
  auto text = read_file(path);
  if (!text) return std::nullopt;
  Json j = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

template <typename T>
std::string csv_number(const std::optional<T>& v) {
  return v ? fmt::format("{}", *v) : std::string();
}

std::string summary_csv(const std::vector<Row>& rows) {
  std::string s =
      "file,result,status,frames,keys,ratio_pct,paper_E,position_mean_cm,position_max_cm,time_ms,error\n";
  for (const Row& r : rows) {
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(r.file), csv_field(r.result), r.status,
                     csv_number(r.frames), csv_number(r.keys), csv_number(r.ratio_pct), csv_number(r.paper_E),
                     csv_number(r.position_mean_cm), csv_number(r.position_max_cm), csv_number(r.time_ms),
                     csv_field(r.error));
  }
  return s;
}

template <typename T>
Json json_or_null(const std::optional<T>& v) {
  return v ? Json(*v) : Json(nullptr);
}

std::string summary_json(const std::vector<Row>& rows) {
  Json j;
  std::map<std::string, std::size_t> counts{{"ok", 0}, {"skipped", 0}, {"error", 0}};
  Json list = Json::array();
  for (const Row& r : rows) {
    ++counts[r.status];
    Json e;
    e["file"] = r.file;
    e["result"] = r.result;
    e["status"] = r.status;
    e["frames"] = json_or_null(r.frames);
    e["keys"] = json_or_null(r.keys);
    e["ratio_pct"] = json_or_null(r.ratio_pct);
    e["paper_E"] = json_or_null(r.paper_E);
    e["position_mean_cm"] = json_or_null(r.position_mean_cm);
    e["position_max_cm"] = json_or_null(r.position_max_cm);
    e["time_ms"] = json_or_null(r.time_ms);
    e["error"] = r.error.empty() ? Json(nullptr) : Json(r.error);
    list.push_back(std::move(e));
  }
  j["files"] = rows.size();
  j["ok"] = counts["ok"];
  j["skipped"] = counts["skipped"];
  j["failed"] = counts["error"];
  j["results"] = std::move(list);
  return j.dump(2) + "\n";
}

// Writes summary.csv and summary.json (with a shard's own suffix when sharded) into dir.
Result<void> write_summaries(const fs::path& dir, const std::vector<Row>& rows, const std::string& suffix) {
  if (auto r = write_file_atomic(dir / ("summary" + suffix + ".csv"), summary_csv(rows)); !r) return r;
  return write_file_atomic(dir / ("summary" + suffix + ".json"), summary_json(rows));
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

// Marks row as failed with error and writes the file's .error.json (what --merge counts).
void record_error(Row& row, const Error& error, const fs::path& err_record) noexcept {
  const OutputSection writing;  // Ctrl-C: the record is written whole or not at all (interrupt.h)
  row.status = "error";
  try {
    row.error = error.located_message();
    Json e;
    e["file"] = row.file;
    e["status"] = "error";
    e["error_code"] = error_code_name(error.code);
    e["message"] = row.error;
    // NOLINTNEXTLINE(bugprone-unused-return-value): best effort; the error is on stderr and in the summary
    (void)write_file_atomic(err_record, e.dump(2) + "\n");
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): nothing more can be done
    // Out of memory even for the record: the summary row still says "error".
  }
}

// The per-file job: skip an existing result, else load + extract + write atomically. Never
// throws (a bad_alloc on a hostile file becomes that file's error).
Row run_one(const BatchInput& in, const fs::path& outdir, const BatchCommandOptions& o) {
  Row row;
  row.file = in.path.string();
  row.result = in.name + ".json";
  const fs::path out = outdir / row.result;
  const fs::path err_record = outdir / (in.name + kErrorSuffix);
  try {
    std::error_code ec;
    if (!o.force && fs::exists(out, ec)) {
      if (auto j = read_json(out); j && fill_from_result(row, *j)) {
        row.file = in.path.string();
        row.status = "skipped";
        return row;
      }
      // Not a result (cannot be half-written: writes are atomic, so someone else's file): redo it.
    }
    const auto start = std::chrono::steady_clock::now();
    auto run = load_and_extract(in.path.string(), o.extract);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    fs::create_directories(out.parent_path(), ec);
    if (!run) {
      row.time_ms = ms;
      record_error(row, run.error(), err_record);
      if (o.force) remove_quietly(out);  // a stale result of a file that now fails would mislead
      return row;
    }
    Json j = extraction_json(*run, position_stats(*run, run->unit.cm_per_unit, o.extract.angles));  // units
    j["batch_time_ms"] = ms;
    const OutputSection writing;  // Ctrl-C: this file's outputs are written whole or not at all (interrupt.h)
    const std::vector<fs::path> inputs{in.path};
    if (auto refused = refuse_overwriting_inputs(out, inputs); !refused) {
      row.status = "error";
      row.error = refused.error().located_message();
      row.output_failed = true;
      return row;
    }
    // The glTF before the JSON: a result that is there (and so skipped next time) has its glTF.
    if (o.gltf) {
      GltfOptions g;
      g.unit_cm = run->unit.cm_per_unit;  // --unit-cm, else detected
      g.first_frame = run->extraction.first_frame;
      const Extraction& ex = run->extraction;
      if (auto w = write_gltf(ex.analysed, ex.file_keys(), ex.reconstruct, g, outdir / (in.name + ".glb")); !w) {
        row.status = "error";
        row.error = w.error().located_message();
        row.output_failed = true;
        return row;
      }
    }
    if (auto w = write_file_atomic(out, j.dump(2) + "\n"); !w) {
      row.status = "error";
      row.error = w.error().located_message();
      row.output_failed = true;
      return row;
    }
    remove_quietly(err_record);
    fill_from_result(row, j);
    row.file = in.path.string();
    row.status = "ok";
    return row;
  } catch (const std::bad_alloc&) {
    // An error record as for any bad input, so that --merge counts this file as failed.
    record_error(row, Error{ErrorCode::kLimit, row.file, 0, 0, "out of memory processing the motion"}, err_record);
    return row;
  } catch (const std::exception& e) {
    record_error(row, Error{ErrorCode::kIo, row.file, 0, 0, e.what()}, err_record);
    return row;
  }
}

int run_batch(Context& ctx, const BatchCommandOptions& o) {
  auto options = to_extract_options(o.extract);
  if (!options) return report(ctx, options.error(), kExitUsage);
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
    return report(ctx, fmt::format("{}: cannot create the output folder: {}", o.outdir, ec.message()), kExitOutput);
  }

  std::vector<Row> rows(mine.size());
  std::mutex io_mutex;  // errors and the progress bar share the error stream
  std::size_t failed = 0;
  const std::size_t jobs = o.jobs == 0 ? default_jobs() : o.jobs;
  // One worker goes through the files in their sorted order; several take the largest first.
  std::vector<std::size_t> order(mine.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (jobs > 1) order = largest_first_order(mine);
  run_parallel(
      mine.size(), jobs,
      [&](std::size_t k) {
        const std::size_t i = order[k];
        rows[i] = run_one(mine[i], outdir, o);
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
  for (const Row& r : rows) {
    ok += r.status == "ok" ? 1 : 0;
    skipped += r.status == "skipped" ? 1 : 0;
    output_failed = output_failed || r.output_failed;
  }
  fmt::print(ctx.out, "batch: {} file{}{}: {} done, {} skipped (result already there), {} failed; summary in {}\n",
             mine.size(), mine.size() == 1 ? "" : "s",
             shard.count > 1 ? fmt::format(" (shard {}/{} of {})", shard.index, shard.count, all->size()) : "",
             ok, skipped, failed, (outdir / ("summary" + suffix + ".csv")).string());
  if (output_failed) return kExitOutput;
  return failed > 0 ? kExitBadInput : kExitOk;
}

// --merge: every result and error record under the given output folders, one summary.
int run_merge(Context& ctx, const BatchCommandOptions& o) {
  std::map<std::string, Row> by_result;  // sorted by result name; the first folder given wins
  for (const std::string& dir_text : o.inputs) {
    const fs::path dir = dir_text;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return report(ctx, fmt::format("{}: not a batch output folder", dir_text), kExitBadInput);
    std::vector<fs::path> files;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (it->is_regular_file() && name.ends_with(".json") && !name.starts_with(".") &&
          !is_batch_summary_file(it->path().lexically_relative(dir).generic_string()))
        files.push_back(it->path());
    }
    if (ec) return report(ctx, fmt::format("{}: cannot read folder: {}", dir_text, ec.message()), kExitBadInput);
    for (const fs::path& f : files) {
      const std::string rel = f.lexically_relative(dir).generic_string();
      const bool is_error = rel.ends_with(kErrorSuffix);
      const std::string result =
          is_error ? rel.substr(0, rel.size() - std::string_view(kErrorSuffix).size()) + ".json" : rel;
      auto j = read_json(f);
      if (!j) continue;
      Row row;
      row.result = result;
      if (is_error) {
        row.status = "error";
        row.file = get<std::string>(*j, "file").value_or("");
        row.error = get<std::string>(*j, "message").value_or("");
      } else {
        if (!fill_from_result(row, *j)) continue;
        row.status = "ok";
      }
      auto [pos, inserted] = by_result.try_emplace(result, row);
      // A result beats an error record of the same name (the file was fixed and rerun).
      if (!inserted && pos->second.status == "error" && row.status == "ok") pos->second = row;
    }
  }
  std::vector<Row> rows;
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
  cmd->add_option("inputs", opts->inputs, "Files and folders (searched recursively); with --merge: batch output folders")
      ->required();
  cmd->add_option("-o,--output", opts->outdir, "Output folder (created if missing)")->required();
  cmd->add_option("-j,--jobs", opts->jobs, "Parallel jobs (default: all cores)")->check(whole_at_least(1));
  cmd->add_flag("--force", opts->force, "Recompute results that are already in the output folder");
  cmd->add_option("--shard", opts->shard, "Take only shard I of N (I/N, 0-based): file p of the sorted list if p mod N == I");
  cmd->add_flag("--merge", opts->merge, "Merge the results in the given output folders into one summary in -o");
  cmd->add_flag("--gltf", opts->gltf, "Also write NAME.glb, the keys as glTF 2.0 (with --interp slerp or cubic)");
  add_extract_options(*cmd, opts->extract);
  cmd->callback([opts, &ctx] {
    ctx.action = [opts, &ctx]() -> int { return opts->merge ? run_merge(ctx, *opts) : run_batch(ctx, *opts); };
  });
}

}  // namespace keypose::cli
