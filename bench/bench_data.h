#pragma once
// The benchmark corpus, shared by every bench program: the CMU BVH files of the data folder
// ($KEYPOSE_DATA_DIR, else ../shared/data beside the checkout), sorted so that every run and
// every program measures the same bytes in the same order.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

namespace keypose::bench {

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

}  // namespace keypose::bench
