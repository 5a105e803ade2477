// Messages say what is true in the user's terms (docs/cli.md, "Conventions"): every usage error
// from keypose's own checks ends with "(run 'keypose COMMAND --help' for usage)"; the unit line
// reads as English; standard input, render's temporary, CR-only ASF/AMC, an empty "Frame Time:",
// more joints than glTF holds (bad input, 2, from every command), and duplicate or NUL-holding
// joint names (refused, located; docs/formats.md, "Names"). Runs on the committed fixtures; the
// unit lines of the shared files need ../shared/data.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli/cli_support.h"
#include "keypose/units.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kCanonical;
using test::kFixtures;

namespace fs = std::filesystem;

struct UsageCase {
  std::vector<std::string> args;
  std::string message;  // the whole line after "keypose: error: ", before the ending
  std::string command;
};

TEST(CliMessages, UsageErrorsEndWithTheHelpHint) {
  const fs::path dir = test::scratch_dir("cli_messages_usage");
  const std::string glb = (dir / "a.glb").string();
  const std::vector<UsageCase> cases = {
      // The library's refusal (gltf_form_refusal) with --interp's values; the user who never typed
      // --interp linear is told that it is the default.
      {{"extract", kCanonical, "--write-gltf", glb},
       "glTF has no form for linear interpolation (Euler angles lerped per channel: no glTF sampler plays "
       "that): choose --interp slerp (LINEAR samplers) or --interp cubic (CUBICSPLINE samplers), so that the "
       "error reported is the error of what plays (--interp is linear when not given)",
       "extract"},
      {{"extract", kCanonical, "--interp", "linear", "--write-gltf", glb},
       "glTF has no form for linear interpolation (Euler angles lerped per channel: no glTF sampler plays "
       "that): choose --interp slerp (LINEAR samplers) or --interp cubic (CUBICSPLINE samplers), so that the "
       "error reported is the error of what plays",
       "extract"},
      {{"extract", kCanonical, "--gltf-original"}, "--gltf-original needs --write-gltf", "extract"},
      {{"extract", kCanonical, "--alpha", "2"}, "--alpha must be in (-1, 1), got 2", "extract"},
      {{"compare", kCanonical, "--max-segment", "5"},
       "--max-segment applies to --objective position only",
       "compare"},
      {{"batch", kCanonical, "-o", (dir / "b").string(), "--gltf"},
       "glTF has no form for linear interpolation (Euler angles lerped per channel: no glTF sampler plays "
       "that): choose --interp slerp (LINEAR samplers) or --interp cubic (CUBICSPLINE samplers), so that the "
       "error reported is the error of what plays (--interp is linear when not given)",
       "batch"},
  };
  for (const UsageCase& c : cases) {
    const auto r = test::run_cli(c.args);
    EXPECT_EQ(r.code, 1) << c.args[2];
    EXPECT_EQ(r.err,
              "keypose: error: " + c.message + " (run 'keypose " + c.command + " --help' for usage)\n");
  }
  // Bad input (2) and output failures (3) are no usage errors: no hint.
  const auto bad = test::run_cli({"info", (dir / "missing.bvh").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err.find("for usage"), std::string::npos) << bad.err;
}

TEST(CliMessages, UnitLinesReadAsEnglish) {
  UnitChoice u;
  u.cm_per_unit = 2.54 / 0.45;
  u.source = UnitSource::kDefault;
  u.reason = "no known joint set";
  u.rest_height_cm = 0;
  EXPECT_EQ(unit_line(u),
            "1 unit = 5.64444 cm (source: default, no known joint set; figure height not measured)");
  u.rest_height_cm = 150;
  EXPECT_EQ(unit_line(u), "1 unit = 5.64444 cm (source: default, no known joint set; figure 150 cm tall)");
  // The fixture's figure has no measurable height.
  const auto r = test::run_cli({"extract", kCanonical, "--method", "uniform", "--keys", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("; figure height not measured)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("0 cm tall"), std::string::npos) << r.out;
}

TEST(CliMessages, UnitLinesOfTheSharedFiles) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto inches = test::run_cli(
      {"extract", (data / "other" / "bvh_test1.bvh").string(), "--method", "uniform", "--keys", "2"});
  ASSERT_EQ(inches.code, 0) << inches.err;
  EXPECT_NE(inches.out.find(": 162.6 cm in inches; figure 162.6 cm tall)"), std::string::npos) << inches.out;
  const auto amc2bvh = test::run_cli({"extract", (data / "cmu-variants" / "amc2bvh" / "16_02.bvh").string(),
                                      "--method", "uniform", "--keys", "2"});
  ASSERT_EQ(amc2bvh.code, 0) << amc2bvh.err;
  EXPECT_NE(
      amc2bvh.out.find("(source: cmu-structure, joint set of the CMU ASF bones skeleton; figure 144.7 cm "
                       "tall)"),
      std::string::npos)
      << amc2bvh.out;
}

// The executable with standard input from a file: stderr and the exit code.
test::CliRun run_binary_with_stdin(const std::string& args, const fs::path& stdin_file, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + KEYPOSE_BINARY_PATH + "' " + args + " < '" +
                          stdin_file.string() + "' > /dev/null 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  test::CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = test::slurp(err);
  return r;
}

TEST(CliMessages, StandardInputInTheUsersTerms) {
  const fs::path dir = test::scratch_dir("cli_messages_stdin");
  const fs::path empty = dir / "empty";
  const fs::path text = dir / "text";
  std::ofstream(empty).flush();
  std::ofstream(text) << "1\nroot 0 0 0 0 0 0\n";
  auto r = run_binary_with_stdin("info - -", empty, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(
      r.err.find("keypose: error: <stdin>: standard input is empty (no BVH, and no AMC with its ASF file "
                 "given as the skeleton option)\n"),
      std::string::npos)
      << r.err;
  r = run_binary_with_stdin("info -", text, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(
      r.err,
      "keypose: error: <stdin>: standard input is not BVH (it does not start with HIERARCHY); AMC on "
      "standard input needs its ASF file given as the skeleton option (there is no folder to look for one "
      "in)\n");
  EXPECT_EQ(r.err.find("LoadOptions"), std::string::npos) << "a library field is not the user's term";
}

TEST(CliMessages, RenderNamesTheUsersOutputNotItsTemporary) {
  const fs::path dir = test::scratch_dir("cli_messages_render");
  const fs::path png = dir / "no-such-folder" / "k.png";
  const auto r =
      test::run_cli({"render", kCanonical, "-o", png.string(), "--method", "uniform", "--keys", "3"});
  EXPECT_EQ(r.code, 3);
  // The user's PNG is named, never a temporary of keypose's (render keeps none beside its output).
  EXPECT_EQ(r.err, "keypose: error: " + png.string() + ": cannot create a temporary file in " +
                       png.parent_path().string() + ": No such file or directory\n");
}

TEST(CliMessages, CrOnlyAsfAndAmcAreRead) {
  const fs::path dir = test::scratch_dir("cli_messages_cr");
  for (const char* name : {"tiny.asf", "tiny_01.amc"}) {
    std::string t = test::slurp(kFixtures / "asf_amc" / name);
    for (char& c : t)
      if (c == '\n') c = '\r';
    std::ofstream(dir / name, std::ios::binary) << t;
  }
  auto r = test::run_cli({"info", (dir / "tiny_01.amc").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"frames\": 5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"joint_names\": [\n    \"root\",\n    \"chest\",\n    \"head\"\n  ]"),
            std::string::npos)
      << r.out;
  // Errors are located on the right line: line 20 of the ASF ("length 10") spoiled.
  std::string asf = test::slurp(dir / "tiny.asf");
  asf.replace(asf.find("length 10"), 9, "length xx");
  std::ofstream(dir / "tiny.asf", std::ios::binary) << asf;
  r = test::run_cli({"info", (dir / "tiny_01.amc").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find((dir / "tiny.asf").string() + ":20:12: "), std::string::npos) << r.err;
}

TEST(CliMessages, EmptyFrameTimeIsMissingNotShort) {
  const fs::path dir = test::scratch_dir("cli_messages_frame_time");
  std::string bvh = test::slurp(kCanonical);
  bvh.replace(bvh.find("Frame Time: 0.0083333"), 21, "Frame Time:");
  const fs::path file = dir / "t.bvh";
  std::ofstream(file, std::ios::binary) << bvh;
  const auto r = test::run_cli({"info", file.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(
      r.err,
      "keypose: error: " + file.string() +
          ":23:12: the frame time is missing after 'Frame Time:' (seconds per frame, e.g. 0.0083333)\n");
}

TEST(CliMessages, MoreJointsThanGltfHoldsIsBadInputEverywhere) {
  const fs::path dir = test::scratch_dir("cli_messages_joints");
  const fs::path file = dir / "many.bvh";
  {
    std::ofstream out(file, std::ios::binary);
    out << "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
    for (int j = 0; j < 65535; ++j) out << "JOINT j" << j << "\n{\nOFFSET 0 1 0\nCHANNELS 0\n}\n";
    out << "}\nMOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0\n1 1 1\n";
  }
  const std::string message =
      ": the skeleton has 65536 joints, more than the 65535 a glTF skin of 16-bit joint "
      "indices holds\n";
  const fs::path glb = dir / "m.glb";
  auto r = test::run_cli({"convert", file.string(), glb.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "keypose: error: " + glb.string() + message);
  r = test::run_cli({"extract", file.string(), "--method", "uniform", "--keys", "2", "--interp", "slerp",
                     "--write-gltf", glb.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "keypose: error: " + glb.string() + message);
  r = test::run_cli({"batch", file.string(), "-o", (dir / "b").string(), "--method", "uniform", "--keys", "2",
                     "--interp", "slerp", "--gltf"});
  EXPECT_EQ(r.code, 2) << "an error row, not a failed write";
  EXPECT_TRUE(fs::exists(dir / "b" / "many.bvh.error.json")) << "the record --merge counts";
  EXPECT_FALSE(fs::exists(dir / "b" / "many.bvh.glb"));
}

TEST(CliMessages, DuplicateAndNulNamesAreRefusedLocated) {
  const fs::path dir = test::scratch_dir("cli_messages_names");
  std::string bvh = test::slurp(kCanonical);
  bvh.replace(bvh.find("JOINT Head"), 10, "JOINT Chest");
  const fs::path twice = dir / "twice.bvh";
  std::ofstream(twice, std::ios::binary) << bvh;
  auto r = test::run_cli({"info", twice.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "keypose: error: " + twice.string() +
                ":10:9: joint name \"Chest\" is used twice (first on line 6): every joint needs a name of "
                "its own\n");

  bvh = test::slurp(kCanonical);
  bvh.replace(bvh.find("JOINT Head"), 10, std::string("JOINT He\0ad", 11));
  const fs::path nul = dir / "nul.bvh";
  std::ofstream(nul, std::ios::binary) << bvh;
  // The reader stops at the NUL byte itself (no text format holds one), located at it.
  r = test::run_cli({"info", nul.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "keypose: error: " + nul.string() +
                ":10:11: a NUL byte (byte 194 of the input): a motion or skeleton file is text and holds "
                "none (nothing after it is read)\n");

  std::string asf = test::slurp(kFixtures / "asf_amc" / "tiny.asf");
  asf.replace(asf.find("name head"), 9, std::string("name he\0ad", 10));
  std::ofstream(dir / "tiny.asf", std::ios::binary) << asf;
  fs::copy_file(kFixtures / "asf_amc" / "tiny_01.amc", dir / "tiny_01.amc");
  r = test::run_cli({"info", (dir / "tiny_01.amc").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("tiny.asf:29:12: a NUL byte (byte 488 of the input)"), std::string::npos) << r.err;
}

// A promise per joint whose pattern matches no joint is refused by the extraction, which has the
// skeleton (bad input, 2), and named by the flag that gave it, not by the library's field
// (budget.joints[i], whose index runs over --joint-error's rules, then --joint-angle's).
TEST(CliMessages, AJointPatternThatMatchesNoJointNamesItsFlag) {
  const std::string joints =
      " matches no joint (glob on joint names, case counts; the joints: Hips, Chest, Head (3 joints))\n";
  auto r = test::run_cli({"extract", kCanonical, "--joint-error", "Hips=1", "--joint-error", "Nosuch*=1"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "keypose: error: " + kCanonical + ": --joint-error: the pattern \"Nosuch*\"" + joints);
  r = test::run_cli({"extract", kCanonical, "--joint-error", "Hips=1", "--joint-angle", "Chest=5",
                     "--joint-angle", "nosuch=5", "--json"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "keypose: error: " + kCanonical + ": --joint-angle: the pattern \"nosuch\"" + joints);
  EXPECT_EQ(r.out, "");
}

// batch's per-file error row and record name the option as the flag too: the library's job
// (run_batch_file) writes them, the field of the error (Error::field, budget.joints[0]: the --joint-error
// rules come first) named through BatchJobOptions::field_name, as extract names it.
TEST(CliMessages, ABatchRowNamesTheJointFlag) {
  const fs::path dir = test::scratch_dir("cli_messages_batch_joint");
  const auto r = test::run_cli({"batch", kCanonical, "-o", (dir / "out").string(), "--method", "greedy",
                                "--joint-angle", "Hips=5", "--joint-error", "Nosuch*=1"});
  EXPECT_EQ(r.code, 2) << r.err;
  const std::string message =
      kCanonical +
      ": --joint-error: the pattern \"Nosuch*\" matches no joint (glob on joint names, "
      "case counts; the joints: Hips, Chest, Head (3 joints))";
  EXPECT_NE(r.err.find("keypose: error: " + message + "\n"), std::string::npos) << r.err;
  const std::string csv = test::slurp(dir / "out" / "summary.csv");
  EXPECT_NE(csv.find(",error,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(": --joint-error: the pattern \"\"Nosuch*\"\" matches no joint"), std::string::npos)
      << csv;
  EXPECT_EQ(csv.find("budget.joints"), std::string::npos) << csv;
  const std::string record = test::slurp(dir / "out" / "canonical.bvh.error.json");
  EXPECT_NE(record.find(": --joint-error: the pattern \\\"Nosuch*\\\" matches no joint"), std::string::npos)
      << record;
}

}  // namespace
}  // namespace keypose
