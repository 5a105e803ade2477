// Outputs that cannot be hijacked, confused or half-written (issue 26, items 4 to 7): temporaries
// created exclusively under unpredictable names (io.h, kTemporaryPrefix); one file named in two
// spellings is one output (output_identity); the outputs of one command all or nothing
// (OutputTransaction); batch reruns that notice a changed input and remove what a killed run
// left. Fixtures are written here or committed (tests/fixtures); nothing needs ../shared/data.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_support.h"
#include "keypose/batch.h"
#include "keypose/io.h"
#include "keypose/render.h"
#include "test_support.h"

namespace keypose {
namespace {

using test::kCanonical;
using test::write_text;

namespace fs = std::filesystem;
using Json = nlohmann::json;

// A valid BVH of `frames` frames whose values change from frame to frame; `twist` changes one
// digit of the last frame (the same size, other content).
std::string twistable_bvh(int frames, int twist = 0) {
  std::string s =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
      "Yrotation\n\tJOINT Spine\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd "
      "Site\n\t\t{\n\t\t\tOFFSET 0 5 0\n\t\t}\n\t}\n}\nMOTION\nFrames: " +
      std::to_string(frames) + "\nFrame Time: 0.1\n";
  for (int f = 0; f < frames; ++f) {
    const int a = (f * 37) % 90;
    const int last = f == frames - 1 ? twist : 0;
    s += std::to_string(f % 10) + " 1 2 " + std::to_string(a % 10) + " " + std::to_string(last) + " 3 " +
         std::to_string((a / 2) % 10) + " " + std::to_string(f % 7) + " 0\n";
  }
  return s;
}

// keypose's temporaries (by their name) anywhere under dir.
std::vector<fs::path> temporaries_under(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (temporary_owner(e.path().filename().string())) found.push_back(e.path());
  }
  return found;
}

// Runs the test from inside dir (relative spellings), back where it was at the end.
struct InFolder {
  fs::path before = fs::current_path();
  explicit InFolder(const fs::path& dir) { fs::current_path(dir); }
  InFolder(const InFolder&) = delete;
  InFolder& operator=(const InFolder&) = delete;
  ~InFolder() { fs::current_path(before); }
};

// A process id that no process has: a child that has exited and been reaped.
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return static_cast<long>(child);
}

std::string temporary_of(long pid) {
  char name[128];
  std::snprintf(name, sizeof name, ".keypose-%ld-%08x-0123456789abcdef.tmp", pid, temporary_host_tag());
  return name;
}

// A content hash as a result's run record writes it (16 hex digits).
std::string fmt_hash(std::uint64_t h) {
  char text[32];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

// ---- 4. Temporaries ----------------------------------------------------------------------------

TEST(Temporaries, OnlyKeyposesExactPatternNamesAnOwner) {
  const std::string mine = temporary_of(4711);
  auto owner = temporary_owner(mine);
  ASSERT_TRUE(owner);
  EXPECT_EQ(owner->pid, 4711);
  EXPECT_EQ(owner->host, temporary_host_tag());
  for (const char* other :
       {"x.json.tmp-keypose", ".x.json.tmp0123abcd", ".keypose-notes.tmp",
        ".keypose-12-0000000g-0123456789abcdef.tmp", ".keypose-12-00000000-0123456789abcde.tmp",
        ".keypose--00000000-0123456789abcdef.tmp", ".keypose-0-00000000-0123456789abcdef.tmp",
        "keypose-12-00000000-0123456789abcdef.tmp", ".keypose-12-00000000-0123456789abcdef.tmp.bak",
        ".keypose-12-00000000-0123456789ABCDEF.tmp"}) {
    EXPECT_FALSE(temporary_owner(other)) << other;
  }
}

TEST(Temporaries, AStagedOutputIsPrivateUntilItIsInPlaceWithTheUmasksMode) {
  const auto dir = test::scratch_dir("safety_mode");
  const mode_t old_mask = ::umask(027);
  {
    OutputTransaction t;
    ASSERT_TRUE(t.stage(dir / "out.json", "{}\n"));
    EXPECT_FALSE(fs::exists(dir / "out.json"));
    const auto staged = temporaries_under(dir);
    ASSERT_EQ(staged.size(), 1u);
    EXPECT_EQ(temporary_owner(staged[0].filename().string())->pid, static_cast<long>(::getpid()));
    EXPECT_TRUE(staged[0].filename().string().starts_with("."));  // hidden
    ASSERT_TRUE(t.commit());
  }
  ::umask(old_mask);
  EXPECT_EQ(test::slurp(dir / "out.json"), "{}\n");
  struct stat st{};
  ASSERT_EQ(::stat((dir / "out.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);  // 0666 under umask 027, not the temporary's 0600
  EXPECT_TRUE(temporaries_under(dir).empty());
}

// The attack: links and files at the old fixed names beside the output are never opened,
// followed or removed.
TEST(Temporaries, RenderFollowsNoLinkAndRemovesNoFileBesideItsOutput) {
  if (!have_rsvg_convert()) GTEST_SKIP() << "rsvg-convert not installed (Debian librsvg2-bin)";
  const auto dir = test::scratch_dir("safety_render_link");
  write_text(dir / "victim.txt", "precious\n");
  fs::create_symlink("victim.txt", dir / "x.png.svg.tmp-keypose");
  fs::create_symlink("victim.txt", dir / "x.png.tmp-keypose");
  write_text(dir / "OUT.tmp-keypose", "user file\n");
  auto r = test::run_cli({"render", kCanonical, "-o", (dir / "x.png").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(test::slurp(dir / "victim.txt"), "precious\n");
  for (const char* link : {"x.png.svg.tmp-keypose", "x.png.tmp-keypose"}) {
    EXPECT_TRUE(fs::is_symlink(dir / link)) << link;
    EXPECT_EQ(fs::read_symlink(dir / link), fs::path("victim.txt"));
  }
  EXPECT_EQ(test::slurp(dir / "OUT.tmp-keypose"), "user file\n");
  EXPECT_EQ(test::slurp(dir / "x.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_TRUE(temporaries_under(dir).empty());
  // An SVG and its PNG, the same way.
  fs::create_symlink("victim.txt", dir / "y.png.tmp-keypose");
  r = test::run_cli(
      {"render", kCanonical, "-o", (dir / "y.svg").string(), "--png", (dir / "y.png").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(test::slurp(dir / "victim.txt"), "precious\n");
  EXPECT_NE(test::slurp(dir / "y.svg").find("<svg"), std::string::npos);
  EXPECT_EQ(test::slurp(dir / "y.png").substr(0, 4), "\x89PNG");
}

// Four processes render to one PNG at once: each has its own temporary, every one succeeds, and
// the PNG is whole.
TEST(Temporaries, ConcurrentRendersOfOneOutputAllSucceed) {
  if (!have_rsvg_convert()) GTEST_SKIP() << "rsvg-convert not installed (Debian librsvg2-bin)";
  const auto dir = test::scratch_dir("safety_render_concurrent");
  std::string script;
  for (int i = 0; i < 4; ++i) {
    script += std::string("'") + KEYPOSE_BINARY_PATH + "' render '" + kCanonical + "' -o '" +
              (dir / "c.png").string() + "' >/dev/null 2>'" + (dir / ("err" + std::to_string(i))).string() +
              "'; echo $? > '" + (dir / ("rc" + std::to_string(i))).string() + "' &\n";
  }
  script += "wait\n";
  write_text(dir / "run.sh", script);
  ASSERT_EQ(std::system(("sh '" + (dir / "run.sh").string() + "'").c_str()), 0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(test::slurp(dir / ("rc" + std::to_string(i))), "0\n")
        << test::slurp(dir / ("err" + std::to_string(i)));
    EXPECT_EQ(test::slurp(dir / ("err" + std::to_string(i))), "");
  }
  EXPECT_EQ(test::slurp(dir / "c.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_TRUE(temporaries_under(dir).empty());
}

// ---- 5. One file, two spellings ----------------------------------------------------------------

TEST(OutputIdentity, EverySpellingOfOneFileIsOnePath) {
  const auto dir = test::scratch_dir("safety_identity");
  fs::create_directories(dir / "sub");
  fs::create_symlink(dir / "sub", dir / "via");
  const InFolder here(dir);
  const fs::path real = fs::canonical(dir) / "x.json";  // not there yet
  for (const fs::path& p : {fs::path("x.json"), fs::path("./x.json"), fs::path(dir / "x.json"),
                            fs::path("sub/../x.json"), fs::path("via/../x.json"), fs::path(".//x.json")}) {
    EXPECT_EQ(output_identity(p), real) << p;
    EXPECT_TRUE(same_file(p, "x.json")) << p;
  }
  EXPECT_FALSE(same_file("x.json", "sub/x.json"));
  EXPECT_EQ(output_identity("via/y.json"), fs::canonical(dir / "sub") / "y.json");
  write_text(dir / "a.json", "a");
  fs::create_hard_link(dir / "a.json", dir / "sub" / "b.json");
  EXPECT_TRUE(same_file("a.json", "sub/b.json"));  // one inode
}

TEST(OutputIdentity, ExtractAndRenderRefuseOneOutputInTwoSpellings) {
  const auto dir = test::scratch_dir("safety_spellings");
  fs::create_directories(dir / "sub");
  const InFolder here(dir);
  const std::string abs = (fs::current_path() / "x.json").string();
  const std::vector<std::vector<std::string>> cases = {
      {"extract", kCanonical, "-o", "x.json", "--csv", "./x.json"},
      {"extract", kCanonical, "-o", "x.json", "--csv", abs},
      {"extract", kCanonical, "-o", "x.json", "--csv", "sub/../x.json"},
      {"extract", kCanonical, "--interp", "slerp", "--write-gltf", "k.glb", "--write-keys", "./k.glb"},
      {"extract", kCanonical, "--write-keys", "k.bvh", "--write-reconstruction", "sub/../k.bvh"},
      {"render", kCanonical, "-o", "k.svg", "--png", "./k.svg"},
  };
  for (const auto& args : cases) {
    auto r = test::run_cli(args);
    EXPECT_EQ(r.code, 1) << args[3] << " " << args[5] << ": " << r.err;
    EXPECT_NE(r.err.find("name the same file"), std::string::npos) << r.err;
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(".")) ++entries;
    EXPECT_EQ(entries, 1u) << "only sub/: nothing written for " << args[5];
  }
  // An input named as an output in another spelling, also through a hard link.
  fs::copy_file(kCanonical, "in.bvh");
  fs::create_hard_link("in.bvh", "sub/hard.bvh");
  for (const std::string& out :
       {std::string("./in.bvh"), std::string("sub/../in.bvh"), std::string("sub/hard.bvh")}) {
    auto r = test::run_cli({"extract", "in.bvh", "--write-keys", out});
    EXPECT_EQ(r.code, 1) << out << ": " << r.err;
    EXPECT_NE(r.err.find("refusing to overwrite the input file"), std::string::npos) << r.err;
  }
  EXPECT_EQ(test::slurp("in.bvh"), test::slurp(kCanonical));
}

// ---- 6. All or nothing -------------------------------------------------------------------------

TEST(AllOrNothing, AFailedStageLeavesNoNewFile) {
  const auto dir = test::scratch_dir("safety_tx_stage");
  fs::create_directories(dir / "a_folder");
  write_text(dir / "old.json", "old\n");
  {
    OutputTransaction t;
    ASSERT_TRUE(t.stage(dir / "new.json", "new\n"));
    ASSERT_TRUE(t.stage(dir / "old.json", "replaced\n"));
    auto r = t.stage(dir / "a_folder", "x");
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("a directory"), std::string::npos) << r.error().message;
    auto twice = t.stage(dir / "sub" / ".." / "new.json", "again");
    ASSERT_FALSE(twice);
    EXPECT_EQ(twice.error().code, ErrorCode::kInvalidArgument);
  }  // not committed: the temporaries go
  EXPECT_FALSE(fs::exists(dir / "new.json"));
  EXPECT_EQ(test::slurp(dir / "old.json"), "old\n");
  EXPECT_TRUE(temporaries_under(dir).empty());
}

// A rename that fails after another has succeeded: the first output is undone (the old file back,
// a new one removed), and the message has the reason of the rename that failed.
TEST(AllOrNothing, AFailedRenameUndoesTheRenamesBeforeIt) {
  const auto dir = test::scratch_dir("safety_tx_commit");
  write_text(dir / "old.json", "old\n");
  OutputTransaction t;
  ASSERT_TRUE(t.stage(dir / "old.json", "replaced\n"));
  ASSERT_TRUE(t.stage(dir / "new.csv", "new\n"));
  ASSERT_TRUE(t.stage(dir / "late.bvh", "late\n"));
  // Between stage and commit, late.bvh becomes a folder that holds a file: no rename over it.
  fs::create_directories(dir / "late.bvh");
  write_text(dir / "late.bvh" / "inside", "x");
  auto r = t.commit();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().file, (dir / "late.bvh").string());
  EXPECT_NE(r.error().message.find("cannot rename: "), std::string::npos) << r.error().message;
  EXPECT_EQ(r.error().message.find("Success"), std::string::npos) << r.error().message;
  EXPECT_EQ(test::slurp(dir / "old.json"), "old\n");
  EXPECT_FALSE(fs::exists(dir / "new.csv"));
  EXPECT_TRUE(temporaries_under(dir).empty());
}

// The case through the CLI: the disk is full for the last output (/dev/full), or the last
// output is a folder: -o does not appear, and an old file keeps its content.
TEST(AllOrNothing, ExtractWritesAllItsOutputsOrNone) {
  const auto dir = test::scratch_dir("safety_tx_extract");
  fs::create_directories(dir / "a_folder");
  write_text(dir / "old.json", "old\n");
  const std::string in = kCanonical;
  if (::access("/dev/full", W_OK) == 0) {
    auto r = test::run_cli({"extract", in, "-o", (dir / "old.json").string(), "--csv",
                            (dir / "k.csv").string(), "--write-reconstruction", "/dev/full"});
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("/dev/full: write failed: No space left on device"), std::string::npos) << r.err;
    EXPECT_EQ(test::slurp(dir / "old.json"), "old\n");
    EXPECT_FALSE(fs::exists(dir / "k.csv"));
  }
  auto r = test::run_cli(
      {"extract", in, "-o", (dir / "new.json").string(), "--write-keys", (dir / "a_folder").string()});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_FALSE(fs::exists(dir / "new.json"));
  EXPECT_TRUE(temporaries_under(dir).empty());
  // And when all can be written, all are.
  r = test::run_cli({"extract", in, "-o", (dir / "old.json").string(), "--csv", (dir / "k.csv").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Json::parse(test::slurp(dir / "old.json")).contains("key_count"));
  EXPECT_EQ(test::slurp(dir / "k.csv").substr(0, 17), "key,frame,time_s\n");
}

TEST(AllOrNothing, RenderWritesItsSvgAndPngOrNeither) {
  if (!have_rsvg_convert()) GTEST_SKIP() << "rsvg-convert not installed (Debian librsvg2-bin)";
  const auto dir = test::scratch_dir("safety_tx_render");
  fs::create_directories(dir / "k.png");
  auto r = test::run_cli(
      {"render", kCanonical, "-o", (dir / "k.svg").string(), "--png", (dir / "k.png").string()});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_FALSE(fs::exists(dir / "k.svg"));
  EXPECT_TRUE(temporaries_under(dir).empty());
}

// ---- 7. batch: changed inputs, leftovers -----------------------------------------------------

std::map<std::string, std::string> statuses(const fs::path& summary_json) {
  std::map<std::string, std::string> out;
  const Json summary = Json::parse(test::slurp(summary_json));
  for (const auto& row : summary["results"])
    out[row["result"].get<std::string>()] = row["status"].get<std::string>();
  return out;
}

TEST(BatchInputs, TheContentHashIsStableAndSeesEveryByte) {
  const std::string text = twistable_bvh(40);
  EXPECT_EQ(content_hash(text), content_hash(std::string(text)));
  EXPECT_NE(content_hash(""), content_hash(std::string(1, '\0')));
  for (std::size_t i = 0; i < text.size(); i += 7) {  // one bit changed anywhere, tail included
    std::string changed = text;
    changed[i] = static_cast<char>(changed[i] ^ 1);
    EXPECT_NE(content_hash(changed), content_hash(text)) << i;
  }
  const auto dir = test::scratch_dir("safety_identity_file");
  write_text(dir / "m.bvh", text);
  auto id = input_identity(dir / "m.bvh");
  ASSERT_TRUE(id) << id.error().located_message();
  EXPECT_EQ(id->size, text.size());
  EXPECT_EQ(id->content_hash, content_hash(text));
  EXPECT_FALSE(input_identity(dir / "missing.bvh"));
}

TEST(BatchInputs, AChangedInputIsRecomputedAnUnchangedOneSkipped) {
  const auto dir = test::scratch_dir("safety_batch_changed");
  fs::create_directories(dir / "in");
  write_text(dir / "in" / "a.bvh", twistable_bvh(30));
  write_text(dir / "in" / "b.bvh", twistable_bvh(20));
  const std::string out = (dir / "out").string();
  auto r = test::run_cli({"batch", (dir / "in").string(), "-o", out, "--jobs", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  const Json first = Json::parse(test::slurp(dir / "out/in/a.bvh.json"));
  ASSERT_TRUE(first["run"].contains("input"));
  EXPECT_EQ(first["run"]["input"]["size"], twistable_bvh(30).size());

  r = test::run_cli({"batch", (dir / "in").string(), "-o", out, "--jobs", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(statuses(dir / "out/summary.json"),
            (std::map<std::string, std::string>{{"in/a.bvh.json", "skipped"}, {"in/b.bvh.json", "skipped"}}));

  // The same size, one digit changed, and the modification time put back: the hash tells.
  const fs::path a = dir / "in" / "a.bvh";
  struct stat before{};
  ASSERT_EQ(::stat(a.c_str(), &before), 0);
  const std::string twisted = twistable_bvh(30, 9);
  ASSERT_EQ(twisted.size(), twistable_bvh(30).size());
  write_text(a, twisted);
  const struct timespec times[2] = {before.st_atim, before.st_mtim};
  ASSERT_EQ(::utimensat(AT_FDCWD, a.c_str(), times, 0), 0);
  r = test::run_cli({"batch", (dir / "in").string(), "-o", out, "--jobs", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(statuses(dir / "out/summary.json"),
            (std::map<std::string, std::string>{{"in/a.bvh.json", "ok"}, {"in/b.bvh.json", "skipped"}}));
  const Json second = Json::parse(test::slurp(dir / "out/in/a.bvh.json"));
  EXPECT_EQ(second["run"]["input"]["content_hash"], fmt_hash(content_hash(twisted)));

  // More frames (the 344 that became 484): the result says the new count.
  write_text(a, twistable_bvh(48));
  r = test::run_cli({"batch", (dir / "in").string(), "-o", out, "--jobs", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(statuses(dir / "out/summary.json")["in/a.bvh.json"], "ok");
  EXPECT_EQ(Json::parse(test::slurp(dir / "out/in/a.bvh.json"))["frames_in_file"], 48);

  // Broken now: its error record, and no result of the bytes that are gone.
  write_text(a, "HIERARCHY\nROOT Hips\n{\n");
  r = test::run_cli({"batch", (dir / "in").string(), "-o", out, "--jobs", "1"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(statuses(dir / "out/summary.json")["in/a.bvh.json"], "error");
  EXPECT_FALSE(fs::exists(dir / "out/in/a.bvh.json"));
  EXPECT_TRUE(fs::exists(dir / "out/in/a.bvh.error.json"));
}

TEST(BatchInputs, ARerunRemovesOnlyTheTemporariesOfDeadKeyposeProcesses) {
  const auto dir = test::scratch_dir("safety_batch_leftovers");
  fs::create_directories(dir / "in");
  fs::create_directories(dir / "out" / "in");
  write_text(dir / "in" / "a.bvh", twistable_bvh(20));
  write_text(dir / "victim.txt", "precious\n");
  const long dead = dead_pid();
  const std::vector<fs::path> abandoned = {dir / "out" / temporary_of(dead),
                                           dir / "out" / "in" / temporary_of(dead)};
  for (const fs::path& p : abandoned) write_text(p, "half a result");
  // A live process's id, on a temporary written long before that process started: the id was
  // taken again, the writer is gone.
  const fs::path reused = dir / "out" / "in" / temporary_of(static_cast<long>(::getppid()));
  write_text(reused, "from 1970");
  const struct timespec long_ago[2] = {{1, 0}, {1, 0}};
  ASSERT_EQ(::utimensat(AT_FDCWD, reused.c_str(), long_ago, 0), 0);
  const std::vector<fs::path> kept = {
      dir / "out" / temporary_of(static_cast<long>(::getppid())),  // a live process's
      dir / "out" / "in" / "a.bvh.json.tmp-keypose",               // the user's
      dir / "out" / ".keypose-notes.tmp",
      dir / "out" / (".keypose-" + std::to_string(dead) + "-00000000-0123.tmp"),
  };
  for (const fs::path& p : kept) write_text(p, "keep me");
  char other_host[128];
  std::snprintf(other_host, sizeof other_host, ".keypose-%ld-%08x-0123456789abcdef.tmp", dead,
                temporary_host_tag() ^ 1u);
  write_text(dir / "out" / other_host, "another machine's");
  const fs::path link = dir / "out" / temporary_of(dead + 0x10000000L);
  fs::create_symlink(dir / "victim.txt", link);

  auto r = test::run_cli({"batch", (dir / "in").string(), "-o", (dir / "out").string(), "--jobs", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const fs::path& p : abandoned) EXPECT_FALSE(fs::exists(p)) << p;
  EXPECT_FALSE(fs::exists(reused));
  for (const fs::path& p : kept) EXPECT_EQ(test::slurp(p), "keep me") << p;
  EXPECT_EQ(test::slurp(dir / "out" / other_host), "another machine's");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(test::slurp(dir / "victim.txt"), "precious\n");
  EXPECT_TRUE(fs::exists(dir / "out/in/a.bvh.json"));
}

}  // namespace
}  // namespace keypose
