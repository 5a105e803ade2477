#pragma once
// Small inputs written in the tests of tests/io, and of tests/cli where the same input goes
// through the command line: tiny BVH, ASF and glTF texts, each built here once.

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "keypose/scene.h"
#include "test_support.h"

namespace keypose::test {

/// A valid BVH of `frames` frames: a root with six channels and one joint with three, values
/// changing from frame to frame so that extract finds keys.
inline std::string small_bvh(int frames, const std::string& joint_name = "Spine") {
  std::string s =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
      "Yrotation\n\tJOINT " +
      joint_name +
      "\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 5 "
      "0\n\t\t}\n\t}\n}\nMOTION\nFrames: " +
      std::to_string(frames) + "\nFrame Time: 0.1\n";
  for (int f = 0; f < frames; ++f) {
    const int a = (f * 37) % 90;
    s += std::to_string(f) + " 1 2 " + std::to_string(a) + " " + std::to_string(-a) + " 3 " +
         std::to_string(a / 2) + " " + std::to_string(f % 7) + " 0\n";
  }
  return s;
}

/// Whether path itself (not what it links to) is a character device.
inline bool is_char_device(const char* path) {
  struct stat st{};
  return ::lstat(path, &st) == 0 && S_ISCHR(st.st_mode);
}

/// The number of '\n' in s: a one-line message has exactly one, at its end.
inline long lines(const std::string& s) { return static_cast<long>(std::count(s.begin(), s.end(), '\n')); }

/// A valid two-joint BVH of two frames; its line numbers are used by the tests that break it:
///  1 HIERARCHY / 2 ROOT Hips / 3 { / 4 OFFSET / 5 CHANNELS 6 / 6 JOINT Head / 7 { / 8 OFFSET /
///  9 CHANNELS 3 / 10 End Site / 11 { / 12 OFFSET / 13 } / 14 } / 15 } / 16 MOTION / 17 Frames /
/// 18 Frame Time / 19 frame 0 / 20 frame 1
inline const std::string kTwoJointBvh =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "\tJOINT Head\n"
    "\t{\n"
    "\t\tOFFSET 0 12 0\n"
    "\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 3 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0083333\n"
    "1 2 3 4 5 6 7 8 9\n"
    "-1 -2 -3 -4 -5 -6 -7 -8 -9\n";

/// kTwoJointBvh (or text) with the first occurrence of from replaced by to.
inline std::string edit_bvh(const std::string& from, const std::string& to, std::string text = kTwoJointBvh) {
  return replaced(std::move(text), from, to);
}

/// A valid two-bone ASF skeleton (line numbers in the comments); the tests break one thing at a time.
inline constexpr const char* kTwoBoneAsf =
    ":units\n"               // 1
    "  angle deg\n"          // 2
    ":bonedata\n"            // 3
    "  begin\n"              // 4
    "    name a\n"           // 5
    "    direction 0 1 0\n"  // 6
    "    length 1\n"         // 7
    "    axis 0 0 0 XYZ\n"   // 8
    "    dof rx ry rz\n"     // 9
    "  end\n"                // 10
    "  begin\n"              // 11
    "    name b\n"           // 12
    "    direction 1 0 0\n"  // 13
    "    length 2\n"         // 14
    "    axis 0 0 0 XYZ\n"   // 15
    "    dof rz\n"           // 16
    "  end\n"                // 17
    ":hierarchy\n"           // 18
    "  begin\n"              // 19
    "    root a\n"           // 20
    "    a b\n"              // 21
    "  end\n";               // 22

/// A one-channel BVH whose header claims `frames` frames at `frame_time` (its text as written),
/// followed by the values 0, 1, 2 on lines 14 to 16.
inline std::string one_channel_bvh(const std::string& frames, const std::string& frame_time) {
  return fmt::format(
      "HIERARCHY\nROOT Hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 1 Xrotation\n  End Site\n  {{\n    OFFSET 0 1 0\n"
      "  }}\n}}\nMOTION\nFrames: {}\nFrame Time: {}\n0\n1\n2\n",
      frames, frame_time);
}

/// RFC 4648 base64 of bytes, with padding (for glTF data: URIs).
inline std::string base64(const std::string& bytes) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const auto b = [&](std::size_t k) {
      return k < bytes.size() ? static_cast<unsigned char>(bytes[k]) : 0u;
    };
    const unsigned v = (b(i) << 16) | (b(i + 1) << 8) | b(i + 2);
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kDigits[v & 63] : '=';
  }
  return out;
}

/// Appends the bytes of v to s (a glTF buffer).
template <class T>
inline void put(std::string& s, const std::vector<T>& v) {
  s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

/// A two-joint glTF (hip at 1 m, knee 0.5 m below) with one animation per entry of `names`: three
/// keys at 0, 0.1 and 0.2 s turning the knee about X by 0, 45 and 90 degrees times (index + 1).
inline std::string two_joint_gltf(const std::vector<std::string>& names) {
  std::string bin;
  put(bin, std::vector<float>{0.0f, 0.1f, 0.2f});
  std::string accessors =
      R"({"bufferView":0,"componentType":5126,"count":3,"type":"SCALAR","min":[0],"max":[0.2]})";
  std::string views = R"({"buffer":0,"byteOffset":0,"byteLength":12})";
  std::string animations;
  for (std::size_t a = 0; a < names.size(); ++a) {
    std::vector<float> q;
    for (int k = 0; k < 3; ++k) {
      const double half = 0.5 * (45.0 * k * static_cast<double>(a + 1)) * std::numbers::pi / 180.0;
      q.insert(q.end(), {static_cast<float>(std::sin(half)), 0.0f, 0.0f, static_cast<float>(std::cos(half))});
    }
    const std::size_t offset = bin.size();
    put(bin, q);
    views += fmt::format(R"(,{{"buffer":0,"byteOffset":{},"byteLength":48}})", offset);
    accessors += fmt::format(R"(,{{"bufferView":{},"componentType":5126,"count":3,"type":"VEC4"}})", a + 1);
    animations += fmt::format(R"({}{{"name":"{}","samplers":[{{"input":0,"output":{}}}],)"
                              R"("channels":[{{"sampler":0,"target":{{"node":1,"path":"rotation"}}}}]}})",
                              a ? "," : "", names[a], a + 1);
  }
  return fmt::format(R"({{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],)"
                     R"("nodes":[{{"name":"hip","translation":[0,1,0],"children":[1]}},)"
                     R"({{"name":"knee","translation":[0,-0.5,0]}}],)"
                     R"("buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],)"
                     R"("bufferViews":[{}],"accessors":[{}],"animations":[{}]}})",
                     bin.size(), base64(bin), views, accessors, animations);
}

/// parse_scene on text in memory, named "t".
inline Result<SceneMotion> parse_text(const std::string& text, SceneFormat format,
                                      const SceneReadOptions& o = {}) {
  return parse_scene(std::span<const char>(text.data(), text.size()), format, "t", o);
}
}  // namespace keypose::test
