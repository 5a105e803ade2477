#pragma once
// Running the CLI in-process (cli::run, src/cli/cli.h) for the tests in tests/cli, the only
// executable that links keypose_cli; the stages' tests call the library.

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"

namespace keypose::test {

/// The committed fixtures (tests/fixtures), and the BVH the command-line cases run on most.
inline const std::filesystem::path kFixtures =
    std::filesystem::path(KEYPOSE_SOURCE_DIR) / "tests" / "fixtures";
inline const std::string kCanonical = (kFixtures / "bvh" / "canonical.bvh").string();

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

}  // namespace keypose::test
