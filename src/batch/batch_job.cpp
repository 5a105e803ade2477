// The per-file job of a batch, its run record, the staleness rule and the merge (keypose/batch.h):
// what `keypose batch` and keypose.dask run for every file, from one place.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "keypose/batch.h"
#include "keypose/io.h"
#include "keypose/load.h"
#include "keypose/name_text.h"
#include "keypose/result_json.h"
#include "keypose/version.h"
#include "keypose/workspace.h"

namespace keypose {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr std::string_view kErrorSuffix = ".error.json";

std::optional<Json> read_json(const fs::path& path) {
  auto text = read_file(path);
  if (!text) return std::nullopt;
  Json j = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

std::optional<std::string> get_string(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return std::nullopt;
  return j[key].get<std::string>();
}

// The first difference between two run records, for the message ("options.method: \"cosine\"
// in the result, \"uniform\" now").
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
// of one summary (merge_batch_results).
Json options_of_record(Json record) {
  if (record.is_object()) {
    record.erase("input");
    record.erase("skeleton_input");
  }
  return record;
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

// Runs writes inside the caller's write section (BatchJobOptions::around_writes), if any.
void in_write_section(const BatchJobOptions& options, const std::function<void()>& writes) {
  if (options.around_writes) {
    options.around_writes(writes);
  } else {
    writes();
  }
}

// Marks row as failed with error and, with an output folder, writes the file's .error.json (what
// merge_batch_results counts).
void record_error(BatchRow& row, const Error& error, const fs::path& err_record,
                  const BatchJobOptions& options) noexcept {
  row.status = "error";  // before anything that allocates: out of memory, the row still says so
  try {
    // The option field the error is about (Error::field) as the front-end's user named it.
    Error named = error;
    if (options.field_name && !named.field.empty()) named.field = options.field_name(named.field);
    row = batch_error_row(row.file, row.result, named.located_message(), row.time_ms);
    if (err_record.empty()) return;
    Json e;
    e["file"] = name_text(row.file);
    e["status"] = "error";
    e["error_code"] = error_code_name(error.code);
    e["message"] = name_text(row.error);
    const std::string text = e.dump(2) + "\n";
    // NOLINTNEXTLINE(bugprone-unused-return-value): best effort; the error is in the row and the summary
    in_write_section(options, [&] { (void)write_file_atomic(err_record, text); });
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): nothing more can be done
    // Out of memory even for the record: the summary row still says "error".
  }
}

// The job once the file's previous result (if any) is known not to be kept.
BatchRow extract_and_write(const BatchInput& in, const BatchJobOptions& options, const Json& record,
                           bool result_of_other_input, const std::optional<InputIdentity>& identity,
                           Workspace& workspace, BatchRow row) {
  const bool writes = !options.output_dir.empty();
  const fs::path out = writes ? options.output_dir / row.result : fs::path();
  const fs::path err_record =
      writes ? options.output_dir / (in.name + std::string(kErrorSuffix)) : fs::path();
  const auto start = std::chrono::steady_clock::now();
  auto loaded = load_motion(in.path, options.load, workspace);
  Result<Extraction> run = loaded ? extract_keys(std::move(*loaded), options.extract, workspace)
                                  : Result<Extraction>(std::unexpected(loaded.error()));
  struct GiveBack {  // the run's buffers to the next file, on every return below
    Workspace& workspace;
    Result<Extraction>& result;
    ~GiveBack() {
      if (result) workspace.give_back(std::move(*result));
    }
  } give_back{workspace, run};
  row.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::error_code ec;
  if (writes) fs::create_directories(out.parent_path(), ec);  // a result in a subfolder, or its error record
  if (!run) {
    record_error(row, run.error(), err_record, options);
    if (writes && (options.recompute || result_of_other_input))
      remove_quietly(out);  // a result of earlier bytes or options would mislead
    return row;
  }
  const Extraction& ex = *run;
  if (!writes) return batch_row(ex, row.result, *row.time_ms);
  Json file_record = record;
  if (identity) file_record["input"] = identity_json(*identity);
  if (!loaded->skeleton_file.empty()) {
    if (auto sk = input_identity(loaded->skeleton_file)) {
      Json j = identity_json(*sk);
      j["file"] = loaded->skeleton_file.string();
      file_record["skeleton_input"] = std::move(j);
    }
  }
  const std::string json = extraction_json(ex, {.indent = 2,
                                                .batch_time_ms = row.time_ms,
                                                .run_record = file_record.dump(),
                                                .gltf_record = std::nullopt});
  auto output_failure = [&row](const Error& e) {
    row = batch_error_row(row.file, row.result, e.located_message(), row.time_ms);
    row.output_failed = true;
    return row;
  };
  if (same_file(out, in.path)) {  // never replace the file read (io.h, same_file: through links too)
    return output_failure(Error{ErrorCode::kInvalidArgument, out.string(), 0, 0,
                                fmt::format("refusing to overwrite the input file {}", in.path.string())});
  }
  std::optional<std::string> glb;
  if (options.glb) {
    auto bytes = options.glb(ex);
    if (!bytes) {
      // More joints than glTF holds is this file's bad input (an error row and record, which the
      // merge counts), not a failed write.
      if (bytes.error().code != ErrorCode::kIo) {
        record_error(row, bytes.error(), err_record, options);
        return row;
      }
      return output_failure(bytes.error());
    }
    glb = std::move(*bytes);
  }
  // The glTF and the JSON together or neither (io.h, OutputTransaction): a result that is there
  // (and so skipped next time) has its glTF.
  std::optional<Error> failed;
  in_write_section(options, [&] {
    OutputTransaction outputs_of_file;
    Result<void> w;
    if (glb) w = outputs_of_file.stage(options.output_dir / (in.name + ".glb"), *glb);
    if (w) w = outputs_of_file.stage(out, json + "\n");
    if (w) w = outputs_of_file.commit();
    if (!w) {
      failed = w.error();
      return;
    }
    remove_quietly(err_record);
  });
  if (failed) return output_failure(*failed);
  return batch_row(ex, row.result, *row.time_ms);
}

}  // namespace

bool is_batch_summary_file(std::string_view relative_path) {
  if (relative_path.find('/') != std::string_view::npos) return false;  // only at the top of the folder
  std::string_view name = relative_path;
  if (!name.starts_with("summary")) return false;
  name.remove_prefix(std::string_view("summary").size());
  if (name == ".json" || name == ".csv") return true;
  // ".shard-I-of-N.json" / ".csv" with decimal I and N
  constexpr std::string_view kShard = ".shard-";
  if (!name.starts_with(kShard)) return false;
  name.remove_prefix(kShard.size());
  auto digits = [&name] {
    std::size_t n = 0;
    while (n < name.size() && name[n] >= '0' && name[n] <= '9') ++n;
    name.remove_prefix(n);
    return n > 0;
  };
  if (!digits() || !name.starts_with("-of-")) return false;
  name.remove_prefix(4);
  if (!digits()) return false;
  return name == ".json" || name == ".csv";
}

std::string batch_run_record(const BatchJobOptions& options) {
  Json r;
  r["keypose_version"] = kVersion;
  r["options"] = Json::parse(extract_options_json(options.extract));
  r["load"] = {{"skeleton", name_text(options.load.skeleton.string())},
               {"fps", options.load.fps ? Json(*options.load.fps) : Json(nullptr)}};
  r["gltf"] = static_cast<bool>(options.glb);
  return r.dump();
}

Result<void> check_batch_results_current(std::span<const BatchInput> inputs, const BatchJobOptions& options) {
  if (options.recompute || options.output_dir.empty()) return {};
  const Json record = Json::parse(batch_run_record(options));
  for (const BatchInput& in : inputs) {
    const fs::path out = options.output_dir / (in.name + ".json");
    if (auto d = stale_result(out, record); !d.empty()) {
      return fail(ErrorCode::kMismatch, "", 0, 0,
                  fmt::format("{}: this result was made with other options or another keypose ({})",
                              out.string(), d));
    }
  }
  return {};
}

BatchRow run_batch_file(const BatchInput& in, const BatchJobOptions& options, Workspace& workspace) noexcept {
  BatchRow row;
  const fs::path err_record =
      options.output_dir.empty() ? fs::path() : options.output_dir / (in.name + std::string(kErrorSuffix));
  try {
    row.file = in.path.string();
    row.result = in.name + ".json";
    const Json record = Json::parse(batch_run_record(options));
    std::optional<InputIdentity> identity;
    bool result_of_other_input = false;  // a result of other bytes is there
    if (!options.output_dir.empty()) {
      // The input as it is now (size, time, hash): a result of other bytes is recomputed.
      if (auto id = input_identity(in.path)) identity = *id;
      const fs::path out = options.output_dir / row.result;
      std::error_code ec;
      if (!options.recompute && fs::exists(out, ec)) {
        if (auto text = read_file(out); text) {
          const Json existing = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
          auto done = batch_row_from_result(*text);
          if (done && input_unchanged(existing, identity)) {
            done->file = in.path.string();
            done->result = row.result;
            done->status = "skipped";
            return *done;
          }
          result_of_other_input = done.has_value();
        }
        // Not a result (cannot be half-written: writes are atomic, so someone else's file), or the
        // input changed since: redo it.
      }
    }
    return extract_and_write(in, options, record, result_of_other_input, identity, workspace, row);
  } catch (const std::bad_alloc&) {
    // An error record as for any bad input, so that the merge counts this file as failed.
    record_error(row, Error{ErrorCode::kLimit, row.file, 0, 0, "out of memory processing the motion"},
                 err_record, options);
    return row;
  } catch (const std::exception& e) {
    record_error(row, Error{ErrorCode::kIo, row.file, 0, 0, e.what()}, err_record, options);
    return row;
  }
}

std::vector<BatchRow> run_batch_files(std::span<const BatchInput> inputs, BatchJobOptions options,
                                      std::size_t jobs, const std::function<void(const BatchRow&)>& finished,
                                      const std::function<void(std::size_t)>& tick) {
  if (jobs == 0) jobs = default_jobs();
  // The jobs share options.extract.threads (0: the machine's CPUs), so that files extracted at
  // once by threaded selectors do not keep jobs x CPUs threads busy.
  options.extract.threads =
      threads_per_job(options.extract.threads, std::min(jobs, std::max<std::size_t>(inputs.size(), 1)));
  // The largest files first, for one worker too: its workspace's spares are then sized by the
  // first file and fit every later one. In the sorted order a larger file after a smaller one
  // missed the spares and took new buffers while the smaller ones stayed kept, so the workspace
  // held two files' worth (a --max-error batch with promises over the 25 CMU files: 53.0 MB
  // against 42.4; docs/results.md, "Whole processes").
  const std::vector<std::size_t> order = largest_first_order(inputs);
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
  std::vector<BatchRow> rows(inputs.size());
  run_parallel(
      inputs.size(), jobs,
      [&](std::size_t k) {
        const std::size_t i = order[k];
        std::unique_ptr<Workspace> workspace = lease_workspace();
        rows[i] = run_batch_file(inputs[i], options, *workspace);
        {
          const std::lock_guard lock(workspace_mutex);
          idle_workspaces.push_back(std::move(workspace));
        }
        if (finished) finished(rows[i]);
      },
      tick);
  return rows;
}

Result<std::vector<BatchRow>> merge_batch_results(std::span<const std::filesystem::path> folders,
                                                  bool mixed_records) {
  std::map<std::string, BatchRow> by_result;  // sorted by result name; the first folder given wins
  std::optional<std::pair<std::string, Json>> first_record;  // the first result's run record
  for (const fs::path& dir : folders) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      return fail(ErrorCode::kIo, "", 0, 0, fmt::format("{}: not a batch output folder", dir.string()));
    std::vector<fs::path> files;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (it->is_regular_file() && name.ends_with(".json") && !name.starts_with(".") &&
          !is_batch_summary_file(it->path().lexically_relative(dir).generic_string()))
        files.push_back(it->path());
    }
    if (ec)
      return fail(ErrorCode::kIo, "", 0, 0,
                  fmt::format("{}: cannot read folder: {}", dir.string(), ec.message()));
    for (const fs::path& f : files) {
      const std::string rel = f.lexically_relative(dir).generic_string();
      const bool is_error = rel.ends_with(kErrorSuffix);
      const std::string result = is_error ? rel.substr(0, rel.size() - kErrorSuffix.size()) + ".json" : rel;
      BatchRow row;
      if (is_error) {
        auto j = read_json(f);
        if (!j) continue;
        row = batch_error_row(get_string(*j, "file").value_or(""), result,
                              get_string(*j, "message").value_or(""), std::nullopt);
      } else {
        auto text = read_file(f);
        if (!text) continue;
        auto done = batch_row_from_result(*text);
        if (!done) continue;
        // One summary holds results of one option set (the run record), unless mixed_records.
        const Json j = Json::parse(*text, nullptr, false);
        const Json record = j.is_object() && j.contains("run") ? options_of_record(j["run"]) : Json(nullptr);
        if (!first_record) {
          first_record = {f.string(), record};
        } else if (!mixed_records && record != first_record->second) {
          const std::string d = record.is_null() || first_record->second.is_null()
                                    ? std::string("one was made by a keypose that did not record its options")
                                    : record_difference(first_record->second, record);
          return fail(ErrorCode::kMismatch, "", 0, 0,
                      fmt::format("{} and {} were made with other options or keypose versions ({})",
                                  first_record->first, f.string(), d));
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
  rows.reserve(by_result.size());
  for (auto& [name, row] : by_result) rows.push_back(std::move(row));
  return rows;
}

}  // namespace keypose
