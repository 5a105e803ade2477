// Measures a motion rebuilt elsewhere (another tool's reduced and resampled export, e.g.
// Blender's Graph Editor Decimate: bench/blender_decimate.sh) against its source, as keypose
// measures its own reconstructions: the source's analysed frames (leading T-pose skipped, the
// same rows of the rebuilt file), the unit detected from the source, the position error in cm and
// the foot slide at the source's contacts. One JSON line on stdout.
//   build/ci/bench/measure_rebuilt SOURCE REBUILT
// The rebuilt file must hold the same joints in the same order and as many frames; exit 2 when
// either file cannot be read or they differ.

#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "keypose/contacts.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/units.h"

namespace {

int fail_with(const std::string& what) {
  std::fprintf(stderr, "measure_rebuilt: %s\n", what.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace keypose;
  if (argc != 3) {
    std::fprintf(stderr, "usage: measure_rebuilt SOURCE REBUILT\n");
    return 1;
  }
  auto source = load_motion(argv[1]);
  if (!source) return fail_with(source.error().message);
  auto rebuilt = load_motion(argv[2]);
  if (!rebuilt) return fail_with(rebuilt.error().message);
  const Skeleton& a = source->motion.skeleton;
  const Skeleton& b = rebuilt->motion.skeleton;
  if (a.joints.size() != b.joints.size()) return fail_with("the two files hold different joints");
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    if (a.joints[j].name != b.joints[j].name)
      return fail_with(fmt::format("joint {}: {} in the source, {} in the rebuilt file", j, a.joints[j].name,
                                   b.joints[j].name));
  }
  if (source->motion.frames != rebuilt->motion.frames)
    return fail_with(fmt::format("{} frames in the source, {} in the rebuilt file", source->motion.frames,
                                 rebuilt->motion.frames));
  auto first = first_analysed_frame(source->motion, false);
  if (!first) return fail_with(first.error().message);
  const std::size_t count = source->motion.frames - *first;
  auto src = slice_frames(source->motion, *first, count);
  auto reb = slice_frames(rebuilt->motion, *first, count);
  if (!src || !reb) return fail_with(!src ? src.error().message : reb.error().message);
  auto unit = resolve_unit(*source);
  if (!unit) return fail_with(unit.error().message);
  auto position = position_error(*src, *reb, {.unit_cm = unit->cm_per_unit, .angles = false});
  if (!position) return fail_with(position.error().message);
  auto contacts = detect_contacts(*src, unit->cm_per_unit);
  if (!contacts) return fail_with(contacts.error().message);
  auto slide = foot_slide(*src, *reb, *contacts);
  if (!slide) return fail_with(slide.error().message);
  std::printf(
      "{\"frames\": %zu, \"unit_cm\": %.6f, \"mean_cm\": %.4f, \"max_cm\": %.4f, \"p95_cm\": %.4f, "
      "\"source_slide_cm_per_s\": %.3f, \"rebuilt_slide_cm_per_s\": %.3f, \"max_contact_error_cm\": %.4f, "
      "\"rebuilt_skating_ratio\": %.4f}\n",
      count, unit->cm_per_unit, position->mean_cm, position->max_cm, position->p95_cm, slide->source_cm_per_s,
      slide->reconstruction_cm_per_s, slide->max_contact_error_cm, slide->reconstruction_skating_ratio);
  return 0;
}
