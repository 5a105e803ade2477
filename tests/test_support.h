#pragma once
// Shared helpers for the tests: where the real data is, the manifest, and running the CLI
// in-process.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"

namespace keypose::test {

/// ../shared/data, or $KEYPOSE_DATA_DIR when set; nullopt when the folder is absent.
inline std::optional<std::filesystem::path> data_dir() {
  const char* env = std::getenv("KEYPOSE_DATA_DIR");
  std::filesystem::path dir = env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR;
  if (!std::filesystem::is_directory(dir)) return std::nullopt;
  return dir;
}

/// Skips the test with a clear message when the real data is not there.
#define KEYPOSE_REQUIRE_DATA(var)                                                          \
  const auto var##_opt = ::keypose::test::data_dir();                                      \
  if (!var##_opt) {                                                                        \
    GTEST_SKIP() << "real data folder not found (set KEYPOSE_DATA_DIR or check out "       \
                    "../shared/data beside the repository)";                               \
  }                                                                                        \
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
    rows.push_back({cells[0], cells[1], number(cells[2]), cells[3], number(cells[4]),
                    number(cells[5]), cells[6]});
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

/// Result of running the CLI in-process.
struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

inline CliRun run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "keypose");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out;
  std::ostringstream err;
  CliRun r;
  r.code = cli::run(static_cast<int>(argv.size()), argv.data(), out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

/// A fresh scratch folder under the test's temporary directory.
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("keypose_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace keypose::test
