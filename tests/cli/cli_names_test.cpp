// Names are bytes (docs/formats.md, "Names"): joint, bone and file names that are not UTF-8 go
// through every command and every output format that holds text (JSON, CSV, SVG, HTML, glTF) as
// the text of keypose::name_text, which every output must hold as strict UTF-8; the BVH writer
// keeps the bytes. The sweep: a BVH and an ASF/AMC whose names hold every byte 0x80-0xFF, in a
// file whose name holds them all too, through info, extract (--json --angles, -o, --csv,
// --write-gltf, --exclude), convert (.glb, .gltf, .bvh), render, report, compare, similarity and
// batch (run, rerun, --merge). Runs on the committed fixtures.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "cli/cli_support.h"
#include "keypose/load.h"
#include "keypose/name_text.h"
#include "test_support.h"

namespace keypose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Strict UTF-8 by code points (RFC 3629), written apart from the library's rule so that the two
// check each other: shortest forms only, no surrogates, nothing above U+10FFFF.
bool strict_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t more = 0;
    std::uint32_t cp = 0;
    if ((c & 0xE0U) == 0xC0U) {
      more = 1;
      cp = c & 0x1FU;
    } else if ((c & 0xF0U) == 0xE0U) {
      more = 2;
      cp = c & 0x0FU;
    } else if ((c & 0xF8U) == 0xF0U) {
      more = 3;
      cp = c & 0x07U;
    } else {
      return false;
    }
    if (i + more >= s.size()) return false;  // cut short
    for (std::size_t k = 1; k <= more; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if ((b & 0xC0U) != 0x80U) return false;
      cp = (cp << 6U) | (b & 0x3FU);
    }
    constexpr std::uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[more] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += more + 1;
  }
  return true;
}

// The bytes first..last in ascending order: no two of them form a UTF-8 sequence (a lead byte is
// always followed by a higher lead byte, never by a continuation byte).
std::string byte_run(unsigned first, unsigned last) {
  std::string s;
  for (unsigned b = first; b <= last; ++b) s += static_cast<char>(b);
  return s;
}

// Latin-1 -> UTF-8 byte by byte: the expected text of a name none of whose bytes is valid UTF-8.
std::string latin1(std::string_view bytes) {
  std::string out;
  for (const char ch : bytes) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x80) {
      out += ch;
    } else {
      out += static_cast<char>(0xC0U | (c >> 6U));
      out += static_cast<char>(0x80U | (c & 0x3FU));
    }
  }
  return out;
}

json parse_utf8(const std::string& text) {
  EXPECT_TRUE(strict_utf8(text));
  return json::parse(text);  // nlohmann refuses ill-formed UTF-8 in strings on its own too
}

// The JSON chunk of a .glb (12-byte header, then chunk length, type "JSON", the text).
std::string glb_json(const std::string& glb) {
  if (glb.size() < 20) return {};
  std::uint32_t length = 0;
  for (int k = 3; k >= 0; --k) length = (length << 8U) | static_cast<unsigned char>(glb[12 + k]);
  return glb.substr(20, length);
}

// The three joints of the sweep fixtures share the 128 high bytes between them.
const std::vector<std::string> kJoints = {"Hips_" + byte_run(0x80, 0xAA), "Chest_" + byte_run(0xAB, 0xD5),
                                          "Head_" + byte_run(0xD6, 0xFF)};

TEST(NameText, ValidUtf8IsKept) {
  for (const std::string s :
       {"", "Hips", "Knie_\xc3\xa4", "\xe2\x82\xac", "\xf0\x9f\x98\x80", "a\x01\x1b[b"}) {
    EXPECT_TRUE(is_valid_utf8(s)) << s;
    EXPECT_EQ(name_text(s), s);
  }
}

TEST(NameText, EveryHighByteAloneIsLatin1) {
  for (unsigned b = 0x80; b <= 0xFF; ++b) {
    const std::string raw = "x" + std::string(1, static_cast<char>(b)) + "y";
    EXPECT_FALSE(is_valid_utf8(raw)) << b;
    const std::string text = name_text(raw);
    EXPECT_EQ(text, latin1(raw)) << b;
    EXPECT_TRUE(strict_utf8(text)) << b;
    EXPECT_EQ(name_text(text), text) << "converting twice is converting once";
  }
  EXPECT_EQ(name_text("Bewegung_\xe4"), "Bewegung_\xc3\xa4");  // ä
}

TEST(NameText, InvalidSequencesAreReadByteByByte) {
  // Overlong '/', a surrogate, above U+10FFFF, a cut sequence, a stray continuation byte; the
  // valid euro sign between them stays as it is.
  EXPECT_EQ(name_text("\xc0\xaf"), latin1("\xc0\xaf"));
  EXPECT_EQ(name_text("\xed\xa0\x80"), latin1("\xed\xa0\x80"));
  EXPECT_EQ(name_text("\xf4\x90\x80\x80"), latin1("\xf4\x90\x80\x80"));
  EXPECT_EQ(name_text("\xe2\x82"), latin1("\xe2\x82"));
  EXPECT_EQ(name_text("\x80\xe2\x82\xac\xe2\x82"), latin1("\x80") + "\xe2\x82\xac" + latin1("\xe2\x82"));
  EXPECT_EQ(name_text(byte_run(0x80, 0xFF)), latin1(byte_run(0x80, 0xFF)));
  EXPECT_TRUE(strict_utf8(name_text(byte_run(0x80, 0xFF))));
}

class CliNames : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratch_dir(std::string("cli_names_") +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    const fs::path fixtures = fs::path(KEYPOSE_SOURCE_DIR) / "tests" / "fixtures";
    std::string bvh = test::slurp(fixtures / "bvh" / "canonical.bvh");
    replace(bvh, "ROOT Hips", "ROOT " + kJoints[0]);
    replace(bvh, "JOINT Chest", "JOINT " + kJoints[1]);
    replace(bvh, "JOINT Head", "JOINT " + kJoints[2]);
    bvh_ = dir_ / ("n_" + byte_run(0x80, 0xFF) + ".bvh");  // the file name holds every high byte too
    std::ofstream(bvh_, std::ios::binary) << bvh;
    std::string asf = test::slurp(fixtures / "asf_amc" / "tiny.asf");
    std::string amc = test::slurp(fixtures / "asf_amc" / "tiny_01.amc");
    for (std::string* t : {&asf, &amc}) {
      replace_all(*t, "chest", kJoints[1]);
      replace_all(*t, "head", kJoints[2]);
    }
    asf_ = dir_ / ("s_" + byte_run(0x80, 0xFF) + ".asf");
    amc_ = dir_ / ("s_" + byte_run(0x80, 0xFF) + "_01.amc");
    std::ofstream(asf_, std::ios::binary) << asf;
    std::ofstream(amc_, std::ios::binary) << amc;
  }

  static void replace(std::string& text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  static void replace_all(std::string& text, const std::string& from, const std::string& to) {
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
  }

  // The motions of the sweep with what their JSON must say: the file's text and the joint names'.
  struct Input {
    fs::path file;
    std::vector<std::string> extra;  // --skeleton for the AMC
    std::vector<std::string> joints;
  };
  [[nodiscard]] std::vector<Input> inputs() const {
    return {{bvh_, {}, {latin1(kJoints[0]), latin1(kJoints[1]), latin1(kJoints[2])}},
            {amc_, {"--skeleton", asf_.string()}, {"root", latin1(kJoints[1]), latin1(kJoints[2])}}};
  }

  static test::CliRun run(std::vector<std::string> args, const Input& in) {
    args.insert(args.end(), in.extra.begin(), in.extra.end());
    return test::run_cli(args);
  }

  fs::path dir_;
  fs::path bvh_;
  fs::path asf_;
  fs::path amc_;
};

TEST_F(CliNames, InfoJson) {
  for (const Input& in : inputs()) {
    const auto r = run({"info", in.file.string(), "--json"}, in);
    ASSERT_EQ(r.code, 0) << r.err;
    const json j = parse_utf8(r.out);
    EXPECT_EQ(j["file"], latin1(in.file.string()));
    EXPECT_EQ(j["joint_names"].get<std::vector<std::string>>(), in.joints);
    if (in.file == amc_) {
      EXPECT_EQ(j["skeleton_file"], latin1(asf_.string()));
    }
    // The text form prints the same text (a UTF-8 terminal shows the Latin-1 reading).
    const auto t = run({"info", in.file.string()}, in);
    ASSERT_EQ(t.code, 0) << t.err;
    EXPECT_TRUE(strict_utf8(t.out));
    EXPECT_NE(t.out.find(in.joints[2]), std::string::npos) << t.out;
  }
}

TEST_F(CliNames, ExtractJsonCsvAndGltf) {
  std::vector<std::string> gltf_files;
  for (const Input& in : inputs()) {
    const std::string stem = in.file == bvh_ ? "b" : "a";
    const fs::path out = dir_ / (stem + "_\xe4.json");
    const fs::path csv = dir_ / (stem + "_\xe4.csv");
    const fs::path glb = dir_ / (stem + "_\xe4.glb");
    const fs::path gltf = dir_ / (stem + "_\xe4.gltf");
    const auto r = run({"extract", in.file.string(), "--json", "--angles", "--method", "uniform", "--keys",
                        "3", "--interp", "slerp", "-o", out.string(), "--csv", csv.string(), "--write-gltf",
                        glb.string(), "--exclude", kJoints[2]},
                       in);
    ASSERT_EQ(r.code, 0) << r.err;
    const json j = parse_utf8(r.out);
    EXPECT_EQ(j, parse_utf8(test::slurp(out))) << "-o holds what --json prints";
    EXPECT_EQ(j["file"], latin1(in.file.string()));
    EXPECT_EQ(j["excluded_joints"], json::array({in.joints[2]}));
    std::vector<std::string> angle_joints;
    for (const auto& a : j["error"]["joint_angles"]) angle_joints.push_back(a["joint"]);
    EXPECT_EQ(angle_joints, in.joints);
    EXPECT_NE(std::find(in.joints.begin(), in.joints.end(), j["error"]["worst_joint"]), in.joints.end());
    EXPECT_TRUE(strict_utf8(test::slurp(csv)));
    EXPECT_EQ(test::slurp(csv).substr(0, 17), "key,frame,time_s\n");

    const json doc = parse_utf8(glb_json(test::slurp(glb)));
    std::vector<std::string> nodes;
    for (std::size_t k = 0; k < in.joints.size(); ++k) nodes.push_back(doc["nodes"][k]["name"]);
    EXPECT_EQ(nodes, in.joints);
    gltf_files.push_back(glb.string());
    // convert: the glTF of every frame, in both containers.
    ASSERT_EQ(run({"convert", in.file.string(), glb.string() + ".all.glb"}, in).code, 0);
    const auto c = run({"convert", in.file.string(), gltf.string()}, in);
    ASSERT_EQ(c.code, 0) << c.err;
    EXPECT_EQ(parse_utf8(test::slurp(gltf))["nodes"][1]["name"], in.joints[1]);
    gltf_files.push_back(glb.string() + ".all.glb");
    gltf_files.push_back(gltf.string());
  }
#if !defined(__SANITIZE_ADDRESS__)
  // The Khronos validator over every glTF written (tests/gltf/check.mjs, as gltf_clients_test).
  const fs::path tools = fs::path(KEYPOSE_SOURCE_DIR) / "tests" / "gltf";
  if (std::system("command -v node >/dev/null 2>&1") != 0 ||
      !fs::is_directory(tools / "node_modules" / "gltf-validator")) {
    GTEST_SKIP() << "SKIP: node or tests/gltf/node_modules (gltf-validator) missing: run scripts/setup.sh";
  }
  const fs::path jobs = dir_ / "jobs.json";
  const fs::path answers = dir_ / "answers.json";
  // The job list is JSON, which cannot hold the files' own name bytes: ASCII-named copies.
  std::vector<std::string> copies;
  for (std::size_t i = 0; i < gltf_files.size(); ++i) {
    copies.push_back(
        (dir_ / ("validate_" + std::to_string(i) + fs::path(gltf_files[i]).extension().string())).string());
    fs::copy_file(gltf_files[i], copies.back());
  }
  std::ofstream(jobs) << json{{"validate", copies}}.dump();
  const std::string cmd = "cd '" + tools.string() + "' && node check.mjs '" + jobs.string() + "' '" +
                          answers.string() + "' > '" + (dir_ / "node.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::slurp(dir_ / "node.log");
  const json a = json::parse(test::slurp(answers));
  ASSERT_EQ(a["validate"].size(), gltf_files.size());
  for (const auto& v : a["validate"]) EXPECT_EQ(v["errors"], 0) << v.dump();
#endif
}

TEST_F(CliNames, ConvertToBvhKeepsTheBytes) {
  for (const Input& in : inputs()) {
    const fs::path out = dir_ / "kept.bvh";
    const auto r = run({"convert", in.file.string(), out.string()}, in);
    ASSERT_EQ(r.code, 0) << r.err;
    auto back = load_motion(out);
    ASSERT_TRUE(back) << back.error().located_message();
    ASSERT_EQ(back->motion.skeleton.joints.size(), 3u);
    EXPECT_EQ(back->motion.skeleton.joints[1].name, kJoints[1]) << "BVH holds bytes: no conversion";
    EXPECT_EQ(back->motion.skeleton.joints[2].name, kJoints[2]);
  }
}

TEST_F(CliNames, RenderReportCompareSimilarity) {
  for (const Input& in : inputs()) {
    const std::string file_text = latin1(in.file.filename().string());
    const fs::path svg = dir_ / "k_\xff.svg";
    auto r = run({"render", in.file.string(), "-o", svg.string(), "--method", "uniform", "--keys", "3"}, in);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string drawing = test::slurp(svg);
    EXPECT_TRUE(strict_utf8(drawing));
    EXPECT_NE(drawing.find(file_text.substr(0, 40)), std::string::npos) << "the title names the file as text";

    const fs::path html = dir_ / "r_\xff.html";
    r = run({"report", in.file.string(), "-o", html.string(), "--method", "uniform", "--keys", "3",
             "--interp", "slerp"},
            in);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string page = test::slurp(html);
    EXPECT_TRUE(strict_utf8(page));
    EXPECT_NE(page.find("<title>keypose report: " + file_text + "</title>"), std::string::npos);
    EXPECT_NE(page.find("\"file\":" + json(latin1(in.file.string())).dump()), std::string::npos)
        << "the embedded result JSON";

    r = run({"compare", in.file.string(), "--methods", "uniform,cosine", "--keys", "3", "--json"}, in);
    ASSERT_EQ(r.code, 0) << r.err;
    const json c = parse_utf8(r.out);
    EXPECT_EQ(c["file"], latin1(in.file.string()));
    for (const auto& row : c["methods"])
      EXPECT_NE(std::find(in.joints.begin(), in.joints.end(), row["worst"]["joint"]), in.joints.end());

    r = run({"similarity", in.file.string(), "--frames", "1,2,3", "--json"}, in);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(parse_utf8(r.out)["file"], latin1(in.file.string()));
  }
}

TEST_F(CliNames, BatchOverAFolderOfSuchNames) {
  const fs::path in = dir_ / "in";
  const fs::path out = dir_ / "out";
  fs::create_directories(in);
  fs::copy_file(bvh_, in / bvh_.filename());
  fs::copy_file(bvh_, in / "Bewegung_\xe4.bvh");
  std::ofstream(in / "kaputt_\xff.bvh") << "junk\n";  // an error row, located, with its record
  const std::vector<std::string> args = {"batch",    in.string(), "-o",     out.string(),
                                         "--method", "uniform",   "--keys", "3"};
  // Sorted by bytes, as batch sorts them: 'B' < 'k' < 'n'.
  const std::vector<std::string> names = {"Bewegung_\xe4.bvh", "kaputt_\xff.bvh", bvh_.filename().string()};
  std::vector<std::string> files;
  for (const std::string& n : names) files.push_back(latin1((in / n).string()));

  auto check_summary = [&](const fs::path& folder, const std::vector<std::string>& statuses) {
    const json s = parse_utf8(test::slurp(folder / "summary.json"));
    ASSERT_EQ(s["results"].size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(s["results"][i]["status"], statuses[i]) << i;
      EXPECT_EQ(s["results"][i]["result"], latin1("in/" + names[i] + ".json")) << i;
    }
    EXPECT_EQ(s["failed"], 1);
    EXPECT_NE(s["results"][1]["error"].get<std::string>().find("expected HIERARCHY"), std::string::npos);
    const std::string csv = test::slurp(folder / "summary.csv");
    EXPECT_TRUE(strict_utf8(csv));
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  };

  auto r = test::run_cli(args);
  ASSERT_EQ(r.code, 2) << r.err;  // one file failed
  check_summary(out, {"ok", "error", "ok"});
  const json first = parse_utf8(test::slurp(out / "summary.json"));
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(first["results"][i]["file"], files[i]);
  // Results and the error record under the files' own bytes, each strict UTF-8 JSON.
  EXPECT_EQ(parse_utf8(test::slurp(out / "in" / "Bewegung_\xe4.bvh.json"))["file"], files[0]);
  EXPECT_EQ(parse_utf8(test::slurp(out / "in" / "kaputt_\xff.bvh.error.json"))["file"], files[1]);
  EXPECT_EQ(parse_utf8(test::slurp(out / "in" / (bvh_.filename().string() + ".json")))["file"], files[2]);

  // A rerun skips the two results and fails the broken file again: the same rows.
  r = test::run_cli(args);
  ASSERT_EQ(r.code, 2) << r.err;
  check_summary(out, {"skipped", "error", "skipped"});
  const json again = parse_utf8(test::slurp(out / "summary.json"));
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(again["results"][i]["file"], files[i]);
    EXPECT_EQ(again["results"][i]["keys"], first["results"][i]["keys"]);
  }

  // --merge counts the broken file as failed, not as vanished.
  r = test::run_cli({"batch", "--merge", out.string(), "-o", (dir_ / "merged").string()});
  ASSERT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.out.find("batch --merge: 2 results, 1 failed"), std::string::npos) << r.out;
  const json merged = parse_utf8(test::slurp(dir_ / "merged" / "summary.json"));
  ASSERT_EQ(merged["results"].size(), 3u);
  EXPECT_EQ(merged["results"][1]["status"], "error");
  EXPECT_EQ(merged["results"][1]["file"], files[1]);
}

}  // namespace
}  // namespace keypose
