// Option values (docs/cli.md, "Conventions"): an explicit "not given" value, NaN, an infinity or a
// negative whole number is a usage error (exit 1) naming the option, in every command that has
// the option (the extraction's options with the library's message, extract_options_from), and
// the shared options show the same range in every command's --help. Runs on the
// committed fixtures (no ../shared/data needed).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/cli_support.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kCanonical;

namespace fs = std::filesystem;

struct BadValue {
  std::vector<std::string> args;  // after "keypose"
  std::string message;            // the error line holds this
};

TEST(CliOptions, ExplicitBadValuesAreUsageErrors) {
  const fs::path dir = test::scratch_dir("cli_options_bad");
  const std::string svg = (dir / "k.svg").string();
  const std::string html = (dir / "r.html").string();
  const std::vector<BadValue> cases = {
      // --ratio 0 was taken as "not given" and gave the default keys with exit 0.
      {{"extract", kCanonical, "--ratio", "0"}, "--ratio must be in (0, 100] percent, got 0"},
      {{"extract", kCanonical, "--ratio", "100.5"}, "--ratio must be in (0, 100] percent, got 100.5"},
      {{"extract", kCanonical, "--ratio", "nan"}, "--ratio must be in (0, 100] percent, got nan"},
      {{"extract", kCanonical, "--keys", "1"}, "--keys: must be >= 2, got 1"},
      {{"extract", kCanonical, "--keys", "-1"}, "--keys: must be >= 2, got -1"},
      {{"extract", kCanonical, "--max-error", "0"}, "--max-error: must be positive and finite, got 0"},
      {{"extract", kCanonical, "--max-error", "nan"}, "--max-error: must be positive and finite, got nan"},
      {{"extract", kCanonical, "--max-error", "inf"}, "--max-error: must be positive and finite, got inf"},
      {{"extract", kCanonical, "--unit-cm", "0"}, "--unit-cm: must be positive and finite, got 0"},
      {{"extract", kCanonical, "--fps", "0"},
       "--fps: must be a frame rate in [1/3600, 1000000] fps (a frame time of 1e-06 s to 3600 s), got 0"},
      {{"extract", kCanonical, "--method", "optimal", "--objective", "position", "--max-segment", "0"},
       "--max-segment: must be >= 1, got 0"},
      {{"extract", kCanonical, "--method", "saliency", "--saliency-threshold", "nan"},
       "--saliency-threshold: must be >= 0 and finite, got nan"},
      {{"extract", kCanonical, "--method", "qpso", "--swarm-size", "0"}, "--swarm-size: must be >= 1, got 0"},
      {{"extract", kCanonical, "--method", "qpso", "--iterations", "0"}, "--iterations: must be >= 1, got 0"},
      // compare took --max-segment 0 (no check at all) and ignored --max-segment without the objective.
      {{"compare", kCanonical, "--objective", "position", "--max-segment", "0"},
       "--max-segment: must be >= 1, got 0"},
      {{"compare", kCanonical, "--max-segment", "5"}, "--max-segment applies to --objective position only"},
      {{"compare", kCanonical, "--keys", "-3"}, "--keys: must be >= 2, got -3"},
      {{"compare", kCanonical, "--unit-cm", "nan"}, "--unit-cm: must be positive and finite, got nan"},
      {{"render", kCanonical, "-o", svg, "--height", "nan"},
       "--height: must be a number in [10, 4000], got nan"},
      {{"render", kCanonical, "-o", svg, "--ratio", "0"}, "--ratio must be in (0, 100] percent, got 0"},
      {{"report", kCanonical, "-o", html, "--compare", "uniform", "--compare-keys", "5,1"},
       "--compare-keys: must be a whole number >= 2, got 1"},
      {{"batch", kCanonical, "-o", (dir / "out").string(), "--jobs", "0"},
       "--jobs: must be a whole number >= 1, got 0"},
      {{"batch", kCanonical, "-o", (dir / "out").string(), "--ratio", "0"},
       "--ratio must be in (0, 100] percent, got 0"},
      {{"convert", kCanonical, (dir / "c.glb").string(), "--unit-cm", "-2"},
       "--unit-cm: must be a number > 0, got -2"},
      {{"info", kCanonical, "--fps", "inf"},
       "--fps: must be a frame rate in [1/3600, 1000000] fps (a frame time of 1e-06 s to 3600 s), got inf"},
      {{"similarity", kCanonical, "--frames", "0,1", "--fps", "0"},
       "--fps: must be a frame rate in [1/3600, 1000000] fps (a frame time of 1e-06 s to 3600 s), got 0"},
  };
  for (const BadValue& c : cases) {
    const auto r = test::run_cli(c.args);
    std::string shown;
    for (const std::string& a : c.args) shown += a + " ";
    EXPECT_EQ(r.code, 1) << shown << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("keypose: error: " + c.message, 0), 0u) << shown << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << shown << "\n" << r.err;  // one line
    EXPECT_EQ(r.out, "") << shown;
  }
  EXPECT_FALSE(fs::exists(dir / "out")) << "batch refused before creating its folder";
  EXPECT_FALSE(fs::exists(dir / "c.glb"));
}

// The values at the edges are accepted: --ratio 100, --keys 2, --max-segment 1 (the optimum
// among key sets one frame apart: every frame a key).
TEST(CliOptions, ValuesAtTheEdgesAreAccepted) {
  auto r = test::run_cli({"extract", kCanonical, "--ratio", "100", "--method", "uniform", "--unit-cm", "1"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("key frames:   9 "), std::string::npos) << r.out;
  r = test::run_cli({"extract", kCanonical, "--keys", "2", "--method", "uniform", "--unit-cm", "1"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("keys:         0 8\n"), std::string::npos) << r.out;
  r = test::run_cli({"extract", kCanonical, "--method", "optimal", "--objective", "position", "--max-segment",
                     "1", "--ratio", "100", "--unit-cm", "1"});
  EXPECT_EQ(r.code, 0) << r.err;
}

// The line of `--help` that describes an option.
std::string help_line(const std::string& command, const std::string& option) {
  const auto r = test::run_cli({command, "--help"});
  const auto at = r.out.find("  " + option + " ");
  if (at == std::string::npos) return "";
  return r.out.substr(at, r.out.find('\n', at) - at);
}

// The type and range CLI11 prints after the option name, e.g. "UINT:INT>=2".
std::string shown_range(const std::string& command, const std::string& option) {
  const std::string line = help_line(command, option);
  if (line.empty()) return "missing";
  const auto start = line.find_first_not_of(' ', line.find(option) + option.size());
  return line.substr(start, line.find(' ', start) - start);
}

TEST(CliOptions, SharedOptionsShowOneRangeInEveryCommand) {
  // The range of --keys was shown as [2 - 18446744073709551615]; now the library's bound
  // (settings_range), which its check applies.
  EXPECT_EQ(shown_range("extract", "--keys"), "INT>=2");
  EXPECT_EQ(shown_range("extract", "--ratio"), "PCT");  // "PCT in (0, 100]"
  EXPECT_NE(help_line("extract", "--ratio").find("PCT in (0, 100]"), std::string::npos);
  EXPECT_EQ(shown_range("extract", "--max-error"), "NUM>0");
  EXPECT_EQ(shown_range("extract", "--contact-height"), "NUM>=0");
  EXPECT_EQ(shown_range("extract", "--threads"), "INT>=1");
  for (const char* option :
       {"--keys", "--unit-cm", "--fps", "--max-segment", "--keep-tpose", "--objective"}) {
    EXPECT_EQ(shown_range("compare", option), shown_range("extract", option)) << option;
  }
  EXPECT_EQ(help_line("compare", "--keep-tpose"), help_line("extract", "--keep-tpose"));
  for (const char* command : {"render", "report", "batch"}) {
    for (const char* option : {"--keys", "--ratio", "--max-error", "--unit-cm", "--fps"}) {
      EXPECT_EQ(help_line(command, option), help_line("extract", option)) << command << " " << option;
    }
  }
  EXPECT_EQ(shown_range("convert", "--fps"), "FLOAT:FPS");  // "FLOAT:FPS in [1/3600, 1000000]"
  EXPECT_EQ(shown_range("info", "--fps"), "FLOAT:FPS");
  EXPECT_EQ(shown_range("similarity", "--fps"), "FLOAT:FPS");
}

// The angle budget's rule is the library's (check_extract_options), its message with the flags'
// names (rename_fields, keypose/field_names.h).
TEST(CliOptions, AngleBudgetRuleIsTheLibrarys) {
  const std::string svg = (test::scratch_dir("cli_options_angle") / "keys.svg").string();
  for (const char* command : {"extract", "render"}) {
    std::vector<std::string> args{command, kCanonical, "--method", "greedy", "--max-angle", "10"};
    if (std::string(command) == "render") args.insert(args.end(), {"-o", svg});
    const auto r = test::run_cli(args);
    EXPECT_EQ(r.code, 1) << command;
    EXPECT_EQ(r.err,
              std::string("keypose: error: an angle budget (--max-angle) needs --method optimal, not greedy "
                          "(run 'keypose ") +
                  command + " --help' for usage)\n");
  }
  EXPECT_FALSE(std::filesystem::exists(svg));
  EXPECT_EQ(test::run_cli({"extract", kCanonical, "--method", "optimal", "--max-angle", "30"}).code, 0);
}

// The lines of `--help` from --fps to the end of the --animation line ("" when either is missing
// or --animation does not follow --fps).
std::string scene_input_block(const std::string& command) {
  const auto r = test::run_cli({command, "--help"});
  const auto fps = r.out.find("  --fps ");
  const auto animation = r.out.find("  --animation ");
  if (fps == std::string::npos || animation == std::string::npos || animation < fps) return "";
  return r.out.substr(fps, r.out.find('\n', animation) - fps);
}

TEST(CliOptions, SceneInputOptionsAreOneBlockInEveryCommand) {
  // add_scene_input_options: every command that reads motion files shows --fps and --animation
  // together, with the same help (the block was written five times and its order differed).
  const std::string expected =
      "  --fps FLOAT:FPS in [1/3600, 1000000]\n"
      "                              Frame rate: of AMC input (default 120, CMU); of the frame grid an FBX, glTF "
      "or Collada file is sampled on (default: the file's rate, else its key spacing)\n"
      "  --animation TEXT            FBX, glTF, Collada: the animation to read, by NAME or INDEX from 0 (default: "
      "the first; info lists them)";
  for (const char* command :
       {"extract", "render", "report", "batch", "compare", "info", "similarity", "convert"}) {
    EXPECT_EQ(scene_input_block(command), expected) << command;
  }
}

// Every value of an extraction's option out of its range reaches the library as typed (no CLI11
// check before it, no "not given" placeholder in between): the usage error is the library's
// message (extract_options_from), its field (Error::field) named as the flag.
TEST(CliOptions, EveryBadValueGetsTheLibrarysMessage) {
  const std::vector<BadValue> cases = {
      {{"--method", "optimal", "--max-angle", "0"}, "--max-angle: must be positive and finite, got 0"},
      {{"--max-contact-error", "-1"}, "--max-contact-error: must be positive and finite, got -1"},
      {{"--contact-height", "-1"}, "--contact-height: must be >= 0 and finite, got -1"},
      {{"--contact-speed", "nan"}, "--contact-speed: must be >= 0 and finite, got nan"},
      {{"--threads", "0"}, "--threads: must be >= 1, got 0"},
      {{"--threads", "-2"}, "--threads: must be >= 1, got -2"},
      {{"--keys", "0"}, "--keys: must be >= 2, got 0"},
      {{"--method", "afsa", "--swarm-size", "-1"}, "--swarm-size: must be >= 1, got -1"},
      {{"--method", "saliency", "--saliency-threshold", "-0.5"},
       "--saliency-threshold: must be >= 0 and finite, got -0.5"},
      {{"--unit-cm", "inf"}, "--unit-cm: must be positive and finite, got inf"},
      {{"--ratio", "-5"}, "--ratio must be in (0, 100] percent, got -5"},
      {{"--alpha", "1"}, "--alpha must be in (-1, 1), got 1"},
  };
  for (const BadValue& c : cases) {
    std::vector<std::string> args{"extract", kCanonical};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = test::run_cli(args);
    std::string shown;
    for (const std::string& a : c.args) shown += a + " ";
    EXPECT_EQ(r.code, 1) << shown;
    EXPECT_EQ(r.err, "keypose: error: " + c.message + " (run 'keypose extract --help' for usage)\n") << shown;
    EXPECT_EQ(r.out, "") << shown;
  }
  // CLI11 still parses the type: a word where a number belongs is its usage error.
  const auto r = test::run_cli({"extract", kCanonical, "--keys", "many"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--keys"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace keypose
