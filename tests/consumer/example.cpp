// The program of docs/library.md: read a motion, extract its keys within an error budget, print E
// and the centimetre error, write the result JSON and an SVG strip of the key poses.
#include <keypose/keypose.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: example FILE.bvh|FILE.amc\n");
    return 1;
  }
  keypose::ExtractOptions options;                      // the paper's features and reconstruction
  options.method = "greedy";                            // any name of keypose::selectors()
  options.budget = keypose::KeyBudget::max_error(2.0);  // every joint within 2 cm on every frame
  auto ex = keypose::extract_file(argv[1], options);
  if (!ex) {
    std::fprintf(stderr, "%s\n", ex.error().located_message().c_str());
    return 2;
  }
  std::printf("%zu keys of %zu frames, E %.6g, position error mean %.3f cm, max %.3f cm (%s)\n",
              ex->selection.keys.size(), ex->analysed.frames, ex->paper_E, ex->position->mean_cm,
              ex->position->max_cm, keypose::unit_line(ex->unit).c_str());
  auto svg = keypose::extraction_strip_svg(*ex);
  if (!svg) return 2;
  for (auto ok : {keypose::write_file_atomic("result.json", keypose::extraction_json(*ex) + "\n"),
                  keypose::write_file_atomic("keys.svg", *svg)}) {
    if (!ok) {
      std::fprintf(stderr, "%s\n", ok.error().located_message().c_str());
      return 3;
    }
  }
  return 0;
}
