#pragma once
// Shared helpers for the tests: where the real data is, the manifest, scratch folders and
// synthetic motions. Running the CLI in-process is tests/cli's alone (cli/cli_support.h), so
// that only the CLI's tests link the CLI.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "keypose/motion.h"

namespace keypose::test {

/// ../shared/data, or $KEYPOSE_DATA_DIR when set; nullopt when the folder or its manifest.tsv is
/// absent (so an empty folder skips the data-driven tests, and the fixture-only smoke suite runs).
inline std::optional<std::filesystem::path> data_dir() {
  const char* env = std::getenv("KEYPOSE_DATA_DIR");
  std::filesystem::path dir = env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR;
  if (!std::filesystem::is_regular_file(dir / "manifest.tsv")) return std::nullopt;
  return dir;
}

/// True in the sanitizer build (scripts/sanitize.sh compiles the tests with ASan): there ASan's
/// shadow memory makes peak memory meaningless and reserves terabytes of address space (no ulimit
/// -v), and the tests that only check outside clients leave them to the Release suite.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

/// Skips the test with a clear message when the real data is not there.
#define KEYPOSE_REQUIRE_DATA(var)                                                    \
  const auto var##_opt = ::keypose::test::data_dir();                                \
  if (!var##_opt) {                                                                  \
    GTEST_SKIP() << "real data folder not found (set KEYPOSE_DATA_DIR or check out " \
                    "../shared/data beside the repository)";                         \
  }                                                                                  \
  const std::filesystem::path var = *var##_opt

/// One row of ../shared/data/manifest.tsv. Numeric fields are nullopt where the manifest has "".
struct ManifestRow {
  std::string file;  ///< relative to the data folder
  std::string category;
  std::optional<long> frames;
  std::string frame_time;
  std::optional<long> channels;
  std::optional<long> joints;
  std::string eol;
};

inline std::vector<ManifestRow> read_manifest(const std::filesystem::path& dir) {
  std::vector<ManifestRow> rows;
  std::ifstream in(dir / "manifest.tsv");
  std::string line;
  std::getline(in, line);  // header
  auto number = [](const std::string& s) -> std::optional<long> {
    if (s.empty()) return std::nullopt;
    return std::stol(s);
  };
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, '\t')) cells.push_back(cell);
    if (cells.size() < 7) continue;
    rows.push_back(
        {cells[0], cells[1], number(cells[2]), cells[3], number(cells[4]), number(cells[5]), cells[6]});
  }
  return rows;
}

/// Manifest rows whose file ends with the extension (".bvh", ".amc", ".asf").
inline std::vector<ManifestRow> manifest_files(const std::filesystem::path& dir, const std::string& ext) {
  std::vector<ManifestRow> out;
  for (auto& row : read_manifest(dir)) {
    if (row.file.size() >= ext.size() && row.file.compare(row.file.size() - ext.size(), ext.size(), ext) == 0)
      out.push_back(row);
  }
  return out;
}

/// A fresh scratch folder under the temporary directory, named after the test program's process
/// (keypose_test_ID_NAME) so that two checkouts running the same tests at once do not share one.
/// ID is the process id of the first test process, handed to the processes it starts through
/// KEYPOSE_TEST_SCRATCH_ID: a "threadsafe" death test runs the test again in a new process, which
/// must find the same folders. The process that chose the ID removes the folders it made when it
/// exits, unless KEYPOSE_KEEP_TEST_FILES is set (to look at what a failing test wrote).
inline std::filesystem::path scratch_dir(const std::string& name) {
  struct Made {
    std::string id;
    bool owner = false;  // this process chose the id (and so cleans up)
    pid_t pid = ::getpid();
    std::vector<std::filesystem::path> dirs;
    Made() {
      const char* inherited = std::getenv("KEYPOSE_TEST_SCRATCH_ID");
      if (inherited != nullptr && *inherited != '\0') {
        id = inherited;
      } else {
        id = std::to_string(static_cast<long>(pid));
        owner = ::setenv("KEYPOSE_TEST_SCRATCH_ID", id.c_str(), 1) == 0;
      }
    }
    Made(const Made&) = delete;
    Made& operator=(const Made&) = delete;
    ~Made() {
      // A forked child (a "fast" death test) shares this object: only the owner itself cleans.
      if (!owner || ::getpid() != pid || std::getenv("KEYPOSE_KEEP_TEST_FILES") != nullptr) return;
      std::error_code ec;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
    }
  };
  static Made made;
  auto dir = std::filesystem::temp_directory_path() / ("keypose_test_" + made.id + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  made.dirs.push_back(dir);
  return dir;
}

/// The whole file as bytes, "" when it cannot be opened. Read through the stream buffer, not by
/// its size, so that FIFOs (io_faults_test) and /proc files (cli_signals_test) read whole.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Writes text to p as it is (binary: no line-end translation), replacing the file.
inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// text with the first occurrence of from replaced by to; a from that is not there fails the
/// test (and text comes back as it was).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// The distance between two points.
inline double dist(const Vec3& a, const Vec3& b) { return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z); }

/// motion with `count` all-zero frames inserted before frame `at`.
inline Motion with_zero_frames(const Motion& motion, std::size_t at, std::size_t count) {
  Motion m = motion;
  const std::size_t width = m.channels();
  m.values.insert(m.values.begin() + static_cast<std::ptrdiff_t>(at * width), count * width, 0.0);
  m.frames += count;
  return m;
}

/// The root position channels of frame f set to 0 (a T-pose "with zero root position").
inline void zero_root_position(Motion& m, std::size_t f) {
  const Joint& root = m.skeleton.joints.front();
  for (std::size_t c = 0; c < root.channels.size(); ++c) {
    if (!is_rotation(root.channels[c])) m.frame(f)[root.first_channel + c] = 0.0;
  }
}

/// A motion with no frames: a root with six channels (position, then ZXY rotation) and `chain`
/// rotating joints (ZXY) in a chain, bones 10 units along y, the last with an end site 5 units
/// further (frame_time 1/120 s).
inline Motion chain_skeleton(int chain) {
  Motion m;
  m.frame_time = 1.0 / 120.0;
  using C = ChannelType;
  m.skeleton.joints.push_back(
      {"root",
       -1,
       {},
       {C::kXposition, C::kYposition, C::kZposition, C::kZrotation, C::kXrotation, C::kYrotation},
       0,
       {}});
  for (int j = 0; j < chain; ++j) {
    m.skeleton.joints.push_back({"j" + std::to_string(j),
                                 j,
                                 {0, 10, 0},
                                 {C::kZrotation, C::kXrotation, C::kYrotation},
                                 6 + 3 * static_cast<std::size_t>(j),
                                 {}});
  }
  m.skeleton.joints.back().end_sites.push_back({0, 5, 0});
  return m;
}

/// A chain_skeleton(chain) motion of keys.back() + 1 frames whose frames are linear
/// interpolations (every channel) between random key poses at the frames `keys` (sorted, first 0,
/// values uniform in [-60, 60), seeded), so the keys are known and every other frame is
/// rebuilt exactly from its two neighbouring keys.
inline Motion keyed_motion(const std::vector<std::size_t>& keys, int chain, std::uint64_t seed) {
  Motion m = chain_skeleton(chain);
  const std::size_t c = m.skeleton.channel_count();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> value(-60.0, 60.0);
  std::vector<std::vector<double>> poses(keys.size(), std::vector<double>(c));
  for (auto& p : poses)
    for (double& v : p) v = value(rng);
  m.frames = keys.back() + 1;
  m.values.resize(m.frames * c);
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    for (std::size_t t = keys[k]; t <= keys[k + 1]; ++t) {
      const double w = static_cast<double>(t - keys[k]) / static_cast<double>(keys[k + 1] - keys[k]);
      for (std::size_t d = 0; d < c; ++d) m.values[t * c + d] = (1 - w) * poses[k][d] + w * poses[k + 1][d];
    }
  }
  return m;
}

}  // namespace keypose::test
