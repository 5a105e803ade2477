#pragma once
// Batch runs over whole datasets: finding the motion files under the inputs, naming one result
// per motion, splitting the list into shards for job arrays, and a thread pool that runs the
// per-file jobs, and the summary rows. The per-file job (load + extract_keys + writing the result)
// is the CLI's (src/cli/cmd_batch.cpp); docs/batch.md says how to run it on one machine or many.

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
#include "keypose/pipeline.h"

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

/// True for the extensions a batch picks up in folders: .bvh and .amc, any letter case.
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

/// summary.csv: file,result,status,frames,keys,ratio_pct,paper_E,position_mean_cm,
/// position_max_cm,slide_cm_per_s,max_contact_error_cm,time_ms,error (RFC 4180 quoting).
std::string batch_summary_csv(std::span<const BatchRow> rows);
/// summary.json: {"files", "ok", "skipped", "failed", "results": [...]}.
std::string batch_summary_json(std::span<const BatchRow> rows);

}  // namespace keypose
