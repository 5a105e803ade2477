#pragma once
// The benchmark corpus, shared by every bench program: the CMU BVH files of the data folder
// ($KEYPOSE_DATA_DIR, else ../shared/data beside the checkout), sorted so that every run and
// every program measures the same bytes in the same order.

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "keypose/load.h"
#include "keypose/motion.h"
#include "keypose/pipeline.h"
#include "keypose/reconstruct.h"

namespace keypose::bench {

/// The file name in the data folder's cmu/.
inline std::filesystem::path cmu_file(const std::string& name) {
  const char* env = std::getenv("KEYPOSE_DATA_DIR");
  return std::filesystem::path(env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR) / "cmu" /
         name;
}

/// The analysed frames (T-pose skipped) of the file name in the data folder's cmu/, read once per
/// program; exits naming the program when it cannot be read.
inline const Motion& analysed_cmu(const std::string& name, const char* program) {
  static std::map<std::string, Motion> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  const std::filesystem::path file = cmu_file(name);
  auto loaded = load_motion(file);
  if (!loaded) {
    std::fprintf(stderr, "%s: cannot read %s (set KEYPOSE_DATA_DIR)\n", program, file.c_str());
    std::exit(1);
  }
  const std::size_t first = first_analysed_frame(loaded->motion, false).value();
  return cache.emplace(name, slice_frames(loaded->motion, first, loaded->motion.frames - first).value())
      .first->second;
}

inline std::vector<std::filesystem::path> cmu_bvh_files() {
  namespace fs = std::filesystem;
  const char* env = std::getenv("KEYPOSE_DATA_DIR");
  const fs::path dir = fs::path(env != nullptr && *env != '\0' ? env : KEYPOSE_DEFAULT_DATA_DIR) / "cmu";
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  }
  // A benchmark over no data, or over part of it, would print rates that mean nothing.
  if (ec || files.empty()) {
    std::fprintf(stderr, "bench: no .bvh files in %s (set KEYPOSE_DATA_DIR)\n", dir.c_str());
    std::exit(1);
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// What the reference loop saw: the sum keeps the compiler from dropping the conversions.
struct NumberScan {
  double sum = 0.0;
  std::size_t numbers = 0;
};

/// The reference of every speed figure: skip white space, std::from_chars every number-like
/// token (a leading '+' skipped, as the reader accepts it), skip other words. No structure, no
/// positions, no checks, no allocation: the floor a text reader cannot go below on this machine.
/// read_bench and pipeline_bench both measure against this one loop.
inline NumberScan from_chars_reference(std::string_view text) noexcept {
  NumberScan scan;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p != end) {
    const char ch = *p;
    if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n') {
      ++p;
      continue;
    }
    if ((ch >= '0' && ch <= '9') || ch == '-' || ch == '.' || ch == '+') {
      double v = 0;
      const auto r = std::from_chars(ch == '+' ? p + 1 : p, end, v);
      if (r.ec == std::errc{}) {
        scan.sum += v;
        ++scan.numbers;
        p = r.ptr;
        continue;
      }
    }
    while (p != end && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') ++p;  // a word
  }
  return scan;
}

}  // namespace keypose::bench
