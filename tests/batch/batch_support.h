#pragma once
// The batch input folder that tests/batch and the command-line cases in tests/cli run on.

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "test_support.h"

namespace keypose::test {

/// A BVH cut off inside its hierarchy: a file the batch reports as failed.
inline constexpr const char* kBrokenBvh =
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xrotation Yrotation\n";

/// in/small/{09_02.bvh, rotation_first_root.bvh}, in/broken.bvh, in/other/bvh_test2.bvh.
struct BatchFixture {
  std::filesystem::path root;
  std::filesystem::path in;
};

/// The fixture in a fresh scratch folder `name`, copied from the real data folder.
inline std::optional<BatchFixture> make_batch_fixture(const std::filesystem::path& data,
                                                      const std::string& name) {
  namespace fs = std::filesystem;
  BatchFixture f;
  f.root = scratch_dir(name);
  f.in = f.root / "in";
  fs::create_directories(f.in / "small");
  fs::create_directories(f.in / "other");
  fs::copy_file(data / "cmu/09_02.bvh", f.in / "small/09_02.bvh");
  fs::copy_file(data / "other/rotation_first_root.bvh", f.in / "small/rotation_first_root.bvh");
  fs::copy_file(data / "other/bvh_test2.bvh", f.in / "other/bvh_test2.bvh");
  std::ofstream(f.in / "broken.bvh") << kBrokenBvh;
  std::ofstream(f.in / "notes.txt") << "not a motion\n";  // not picked up from a folder
  return f;
}

}  // namespace keypose::test
