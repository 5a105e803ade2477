// A program outside the keypose tree, built against the installed package: every public header
// (through keypose.h) compiles, and the core and render libraries link.
#include <keypose/keypose.h>

#include <cstdio>
#include <cstring>

int main() {
  const char* text =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Yrotation Xrotation\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n5 1 2\n1 2 3\n";
  auto motion = keypose::parse_bvh(text, "inline.bvh");
  if (!motion) {
    std::puts(motion.error().located_message().c_str());
    return 1;
  }
  auto ex = keypose::extract_keys(*motion);  // features -> cosine -> reconstruction -> error
  if (!ex) {
    std::puts(ex.error().located_message().c_str());
    return 1;
  }
  auto svg = keypose::extraction_strip_svg(*ex);  // keypose_render
  std::printf("consumer read %zu frames, %zu keys, keypose %s\n", motion->frames, ex->selection.keys.size(),
              keypose::kVersion);
  return motion->frames == 2 && svg && std::strcmp(keypose::kVersion, KEYPOSE_EXPECTED_VERSION) == 0 ? 0 : 1;
}
