// A program outside the keypose tree, built against the installed package.
#include <keypose/bvh.h>

#include <cstdio>

int main() {
  const char* text =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Yrotation Xrotation\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 0 0\n1 2 3\n";
  auto motion = keypose::parse_bvh(text, "inline.bvh");
  if (!motion) {
    std::puts(motion.error().located_message().c_str());
    return 1;
  }
  std::printf("consumer read %zu frames\n", motion->frames);
  return motion->frames == 2 ? 0 : 1;
}
