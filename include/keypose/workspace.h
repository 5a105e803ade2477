#pragma once
// The large buffers of reading and extracting a file, kept from one file to the next. A motion's
// buffers (file text, channel matrix, features, reconstruction, the position error's distances,
// the foot contacts' world positions)
// are 0.1-10 MB each; allocated afresh per file, glibc maps every one of them anew and unmaps it
// when freed, so each file pays page faults on all of its memory again (issue 29: 30 000 page
// faults for the 25 CMU files from Python, against 730 for the CLI with its malloc tuned). A
// Workspace holds them instead: load_motion (load.h) and extract_keys (pipeline.h) take their
// buffers from it, and whoever is done with a Motion or an Extraction gives it back. Nothing is
// global: a batch worker, a Python thread or a caller's loop owns one.

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "keypose/motion.h"

namespace keypose {

struct Extraction;

/// Spare buffers for the readers and the stages of extract_keys. Thread-safe: every call takes a
/// lock (a few per file), so a buffer may be given back from any thread (Python frees objects
/// where their last reference goes); extractions that share one workspace at the same time only
/// find fewer spares. What a buffer held before is never read: every stage writes all of its
/// output, so results do not depend on the workspace (tests/core/workspace_test.cpp).
class Workspace {
 public:
  /// Spares kept; a give_back beyond them drops the smallest. A file needs about five (channel
  /// matrix, analysed copy, features, reconstruction, distances), two files at once twice that.
  static constexpr std::size_t kMaxSpares = 12;

  Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;
  ~Workspace();

  /// An empty vector whose capacity holds at least n values: the smallest spare that does, else a
  /// new one (from 128 KB on: sized to whole 2 MB pages, on transparent huge pages where the system
  /// gives them, src/core/huge_pages.h).
  [[nodiscard]] std::vector<double> take_values(std::size_t n);
  /// Keeps the storage of values for a later take_values (values without storage are dropped).
  void give_back(std::vector<double>&& values) noexcept;
  /// The channel matrix of a motion that is no longer needed.
  void give_back(Motion&& motion) noexcept;
  /// The matrices of an extraction that is no longer needed: analysed, features, reconstructed.
  void give_back(Extraction&& extraction) noexcept;
  /// The readers' text buffer: empty, with room for at least bytes (the largest file read so far).
  [[nodiscard]] std::string take_text(std::size_t bytes);
  void give_back(std::string&& text) noexcept;
  /// World positions (the foot contacts' posed leg chains, contacts.h; with promises, the source
  /// and the reconstruction posed in full, pipeline.h), as take_values: the
  /// smallest spare with room for n points, else a new one. At most kMaxPointSpares are kept
  /// (foot_slide poses two chains at once).
  static constexpr std::size_t kMaxPointSpares = 2;
  [[nodiscard]] std::vector<Vec3> take_points(std::size_t n);
  void give_back(std::vector<Vec3>&& points) noexcept;
  /// A table of n zero counts (position_error's p95 selection, src/metrics/kth_smallest.h: 64 KB
  /// per call), in the kept table's storage when it has room; one table is kept, the largest.
  [[nodiscard]] std::vector<std::uint32_t> take_counts(std::size_t n);
  void give_back(std::vector<std::uint32_t>&& counts) noexcept;

  /// Spare buffers held (the counts table among them) and their bytes (for tests and benchmarks).
  [[nodiscard]] std::size_t spare_count() const;
  [[nodiscard]] std::size_t spare_bytes() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::vector<double>> spares_;      // capacity kMaxSpares + 1, so give_back never allocates
  std::vector<std::vector<Vec3>> point_spares_;  // capacity kMaxPointSpares + 1, likewise
  std::string text_;
  std::vector<std::uint32_t> counts_;
};

}  // namespace keypose
