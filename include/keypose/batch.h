#pragma once
// Batch runs over whole datasets: finding the motion files under the inputs, naming one result
// per motion, splitting the list into shards for job arrays, and a thread pool that runs the
// per-file jobs, the per-file job itself (run_batch_file: load + extract_keys + writing the
// result, for `keypose batch` and keypose.dask alike), its run record and staleness rule, the merge
// of many runs, and the summary rows. docs/batch.md says how to run it on one machine or many.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/workspace.h"

namespace keypose {

/// One motion file of a batch.
struct BatchInput {
  std::filesystem::path path;  ///< the file, as found (input root joined with the relative path)
  /// Name of its result inside the output folder, without ".json": the input root's folder name
  /// followed by the path relative to that root ("cmu/02_01.bvh" for cmu/02_01.bvh found under
  /// the input "../shared/data/cmu"), or the file name for a file given directly. Unique in a
  /// batch: a clash (two roots with the same folder name) gets "-2", "-3" after the root name.
  std::string name;
};

/// The extensions a batch picks up in folders (any letter case): BVH, AMC (its ASF found beside
/// it) and the scene formats of read_scene (scene.h). The one list behind is_batch_motion_file and
/// what `keypose batch --help` names.
inline constexpr std::array<std::string_view, 7> kBatchMotionExtensions = {".bvh", ".amc", ".fbx", ".gltf",
                                                                           ".glb", ".dae", ".x"};

/// True for the extensions of kBatchMotionExtensions, any letter case.
bool is_batch_motion_file(const std::filesystem::path& path);

/// The motion files of a batch, sorted deterministically: inputs in the order given; inside a
/// folder (searched recursively, symbolic links to folders not followed) by the byte order of the
/// relative path with '/' separators. A file given directly is taken whatever its extension (a
/// wrong one fails later, in its own job). A file reached twice (through two inputs) is kept once,
/// at its first place. kIo when an input does not exist or a folder cannot be read.
Result<std::vector<BatchInput>> discover_inputs(std::span<const std::filesystem::path> inputs);

/// `--shard I/N`: this run takes the files at sorted positions p with p mod N == I, so the N
/// shards I = 0..N-1 of the same inputs partition them exactly, and their sizes differ by at most
/// one. Every shard must be given the same inputs (the same sorted list).
struct Shard {
  std::size_t index = 0;  ///< I, 0-based, < count
  std::size_t count = 1;  ///< N >= 1
};

/// The inputs of one shard, in their sorted order.
std::vector<BatchInput> select_shard(std::span<const BatchInput> all, Shard shard);

/// The order in which parallel workers take the inputs: largest file first (ties and files whose
/// size cannot be read, counted as 0 bytes, keep their sorted order). With the longest jobs
/// started first, the last to finish is a short one, so the workers end close together (a
/// dataset's largest file takes ~15 % of the CMU batch; taken last it would run alone). The
/// results and summaries keep the sorted order whatever the order of work.
std::vector<std::size_t> largest_first_order(std::span<const BatchInput> inputs);

/// The number of threads a batch uses by default: the machine's CPUs, at least 1.
std::size_t default_jobs() noexcept;

/// The threads (ExtractOptions::threads) each of `jobs` files extracted at once may use, so that
/// together they keep at most `threads` busy (0: the machine's CPUs): threads / jobs, at least 1
/// (every job has its own thread).
std::size_t threads_per_job(std::size_t threads, std::size_t jobs) noexcept;

/// Runs job(i) for every i in [0, count) on `jobs` threads (1 runs them on the calling thread,
/// in order), each index exactly once. When fewer threads can be started (the process is out of
/// threads or memory), the jobs run on those that did, or in order on the calling thread. While they run,
/// tick(done) is called on the calling thread about every tick_ms milliseconds and once at the end with done
/// == count (for a progress bar); tick may be empty. job must not throw (catch inside it), and must be safe
/// to run concurrently for different indices. Returns when every job has finished.
void run_parallel(std::size_t count, std::size_t jobs, const std::function<void(std::size_t)>& job,
                  const std::function<void(std::size_t)>& tick = {}, unsigned tick_ms = 200);

/// What a batch result records of the file it was made from, so that a rerun recomputes a file
/// whose content changed since (docs/batch.md, "Reruns"): size, modification time and a hash of
/// the bytes. Two identities differ when any of the three does (a file touched is recomputed too).
struct InputIdentity {
  std::uint64_t size = 0;          ///< bytes
  std::int64_t mtime_ns = 0;       ///< modification time, nanoseconds since 1970 (st_mtim)
  std::uint64_t content_hash = 0;  ///< content_hash of the bytes
  bool operator==(const InputIdentity&) const = default;
};

/// A fast 64-bit hash of bytes (not cryptographic: it tells a changed file from an unchanged one,
/// it does not resist an attacker who chooses both contents): four lanes of 8-byte words, each
/// multiplied and rotated, then the tail byte by byte and a final mix, so that every input bit
/// changes about half of the output bits. Stable across runs and machines (little-endian words).
std::uint64_t content_hash(std::string_view bytes) noexcept;

/// The identity of the file at path, read in chunks (memory does not grow with the file): its
/// size and modification time from fstat, its content_hash. kIo when it cannot be read.
Result<InputIdentity> input_identity(const std::filesystem::path& path);

/// One line of a batch summary (summary.csv, summary.json).
struct BatchRow {
  std::string file;    ///< the input file as found
  std::string result;  ///< result path relative to the output folder
  std::string status;  ///< "ok" (computed now), "skipped" (the result was there), "error"
  std::optional<std::size_t> frames;
  std::optional<std::size_t> keys;
  std::optional<double> ratio_pct;
  std::optional<double> paper_E;
  std::optional<double> position_mean_cm;
  std::optional<double> position_max_cm;
  /// error.foot_slide: the rebuilt feet's mean horizontal speed on contact frames (cm/s) and the
  /// largest contact error (cm); unset when no feet were found.
  std::optional<double> slide_cm_per_s;
  std::optional<double> max_contact_error_cm;
  std::optional<double> time_ms;  ///< load + extract, milliseconds
  std::string error;              ///< the located message, for "error"
  bool output_failed = false;     ///< the result could not be written (exit 3)
};

/// The numbers of an extraction as a summary row (status "ok").
BatchRow batch_row(const Extraction& ex, std::string result, double time_ms);

/// The row of a file whose job failed (status "error"): its located message (Error::located_message)
/// and the time spent, when it was measured.
BatchRow batch_error_row(std::string file, std::string result, std::string message,
                         std::optional<double> time_ms);

/// One row as summary.json lists it under "results", on one line: {"file", "result", "status",
/// "frames", "keys", "ratio_pct", "paper_E", "position_mean_cm", "position_max_cm",
/// "slide_cm_per_s", "max_contact_error_cm", "time_ms", "error"} (the CSV's columns, in its
/// order; null where the CSV field is empty). What keypose.dask returns per file.
std::string batch_row_json(const BatchRow& row);

/// The numbers of a result JSON written earlier (extraction_json with batch_time_ms), for a
/// result that is skipped or merged; nullopt when the text is not such a result.
std::optional<BatchRow> batch_row_from_result(std::string_view json_text);

/// How run_batch_file runs each file of a batch, and what it writes.
struct BatchJobOptions {
  ExtractOptions extract;  ///< every file's extraction (threads: a job's share, threads_per_job)
  LoadOptions load;        ///< the ASF of an AMC, a frame rate (every file of the batch alike)
  /// The output folder: NAME.json (the result: extract's JSON with "run", the run record and the
  /// input's identity), NAME.error.json for a file that failed, NAME.glb with `glb`
  /// (BatchInput::name). Empty: nothing is read or written and no result is skipped, the row
  /// only (keypose.dask).
  std::filesystem::path output_dir;
  /// Recompute a result that is already there for the same input bytes (else it is skipped,
  /// status "skipped"), and allow results of another run record (check_batch_results_current).
  bool recompute = false;
  /// The GLB written beside each result (gltf_export.h: extraction_glb); empty: none. A refusal
  /// other than kIo (more joints than glTF indexes) is the file's error, kIo a failed write.
  std::function<Result<std::string>(const Extraction&)> glb;
  /// Runs the writes of one job (its result and glTF together, or its error record): the CLI
  /// holds Ctrl-C back meanwhile, so that they are whole or not there. Empty: they just run.
  std::function<void(const std::function<void()>& writes)> around_writes;
  /// A front-end's name for the option field of a file's error (Error::field: an ExtractOptions
  /// field, "budget.joints[0]"), written in its row and error record: the CLI's flag
  /// (`--joint-error`), Python's keyword (`joint_error`), through settings_field_of
  /// (extract_settings.h). Empty: the library's name.
  std::function<std::string(std::string_view field)> field_name;
};

/// What made a batch's results (docs/batch.md, "Reruns"), one line of JSON: {"keypose_version",
/// "options" (extract_options_json), "load": {"skeleton", "fps"}, "gltf"}. Every result holds it
/// as "run", with the identity of its input ("input", "skeleton_input" for an AMC's ASF).
std::string batch_run_record(const BatchJobOptions& options);

/// The staleness rule: a result in options.output_dir for one of inputs whose run record differs
/// from batch_run_record(options) is kMismatch, naming the result and the first difference
/// ("options.method: \"cosine\" in the result, \"uniform\" now"), before any work; results of
/// two runs are never mixed into one summary. Fine with options.recompute, or no output folder.
Result<void> check_batch_results_current(std::span<const BatchInput> inputs, const BatchJobOptions& options);

/// The per-file job of a batch: with an output folder, a result already there for the input's
/// current bytes (InputIdentity) is skipped (its row, status "skipped"); else the file is loaded
/// (with workspace's buffers, given back after) and extracted, and its result (and glTF) written
/// atomically, or its error record. The row: batch_row (status "ok", time_ms load + extract), or
/// batch_error_row with the located message (output_failed when a write failed). Never throws:
/// out of memory on a hostile file is that file's error. Safe to run concurrently for different
/// inputs with one workspace per thread.
BatchRow run_batch_file(const BatchInput& input, const BatchJobOptions& options,
                        Workspace& workspace) noexcept;

/// A batch: run_batch_file for every input on `jobs` workers (0: default_jobs()), each with a
/// workspace of its own, the largest files first (largest_first_order, with one job too: a
/// workspace sized by the first file fits every later one); the rows in the inputs' order.
/// options.extract.threads is what the whole batch may keep busy (0: the machine's CPUs): each
/// file gets threads_per_job's share. finished(row) runs on the worker after each file (under no
/// lock: it must be safe to call concurrently), tick as run_parallel's; both may be empty.
std::vector<BatchRow> run_batch_files(std::span<const BatchInput> inputs, BatchJobOptions options,
                                      std::size_t jobs,
                                      const std::function<void(const BatchRow&)>& finished = {},
                                      const std::function<void(std::size_t)>& tick = {});

/// True for the summary files of a run at the top of an output folder (summary.csv,
/// summary.json, summary.shard-I-of-N.json and .csv), which are not results; a result whose name
/// merely starts with "summary" (cmu/summary_walk.bvh.json) is one.
bool is_batch_summary_file(std::string_view relative_path);

/// One summary's rows from the results and error records under the output folders of many runs
/// or shards, sorted by result name; a result beats an error record of the same name, the first
/// folder given wins otherwise. kIo for a folder that is not one or cannot be read; kMismatch
/// when two results hold different run records (their input identities aside), unless
/// mixed_records.
Result<std::vector<BatchRow>> merge_batch_results(std::span<const std::filesystem::path> folders,
                                                  bool mixed_records);

/// summary.csv: file,result,status,frames,keys,ratio_pct,paper_E,position_mean_cm,
/// position_max_cm,slide_cm_per_s,max_contact_error_cm,time_ms,error (RFC 4180 quoting).
std::string batch_summary_csv(std::span<const BatchRow> rows);
/// summary.json: {"files", "ok", "skipped", "failed", "results": [...]}.
std::string batch_summary_json(std::span<const BatchRow> rows);

}  // namespace keypose
