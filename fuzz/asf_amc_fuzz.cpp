// libFuzzer target for the ASF/AMC reader. The input is an ASF text, a NUL byte and an AMC text
// (scripts/fuzz.sh seeds it with such pairs from ../shared/data); without a NUL the whole input
// is tried both as an ASF and as an AMC of a small fixed skeleton. Whatever parse_asf, parse_amc
// and amc_to_motion return must be a consistent value or a located Error; never a crash, a hang
// or an out-of-bounds access (ASan + UBSan).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_checks.h"
#include "keypose/asf_amc.h"

namespace {

// A three-bone skeleton in CMU's layout, for AMC inputs that bring no ASF of their own.
constexpr std::string_view kSmallAsf =
    ":version 1.10\n:name fuzz\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n"
    ":documentation\n  fixed skeleton of the fuzz target\n"
    ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n    id 1\n    name lhipjoint\n    direction 0.6 -0.7 0.3\n    length 2.4\n"
    "    axis 0 0 0  XYZ\n  end\n"
    "  begin\n    id 2\n    name lfemur\n    direction 0.34 -0.93 0\n    length 7.1\n"
    "    axis 0 0 20  XYZ\n    dof rx ry rz\n    limits (-160.0 20.0)\n (-70.0 70.0)\n (-60.0 70.0)\n"
    "  end\n"
    "  begin\n    id 3\n    name ltibia\n    direction 0.34 -0.93 0\n    length 7.5\n"
    "    axis 0 0 20  XYZ\n    dof rx\n    limits (-10.0 170.0)\n  end\n"
    ":hierarchy\n  begin\n    root lhipjoint\n    lhipjoint lfemur\n    lfemur ltibia\n  end\n";

void check_amc(std::string_view text, const keypose::AsfSkeleton& skeleton) {
  keypose::AmcReadOptions options;
  options.max_frames = 100000;  // keeps a hostile frame count from taking the run's memory
  auto amc = keypose::parse_amc(text, "fuzz.amc", skeleton, options);
  if (!amc) {
    keypose::fuzz::check_error(amc.error(), text);
    return;
  }
  if (amc->values.size() != amc->frames * amc->width) keypose::fuzz::broken("AMC values != frames x width");
  if (amc->width != skeleton.amc_width()) keypose::fuzz::broken("AMC width differs from the skeleton's");
  auto motion = keypose::amc_to_motion(skeleton, *amc);
  if (!motion) return;  // e.g. no frames: amc_to_motion's own rejections carry no text position
  keypose::fuzz::check_motion(*motion);
  if (motion->frames != amc->frames) keypose::fuzz::broken("amc_to_motion changed the frame count");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  keypose::AsfReadOptions asf_options;
  asf_options.max_bones = 256;
  const std::size_t nul = input.find('\0');
  const std::string_view asf_text = nul == std::string_view::npos ? input : input.substr(0, nul);
  auto skeleton = keypose::parse_asf(asf_text, "fuzz.asf", asf_options);
  if (!skeleton) {
    keypose::fuzz::check_error(skeleton.error(), asf_text);
  } else {
    for (std::size_t i = 0; i < skeleton->bones.size(); ++i) {
      const int parent = skeleton->bones[i].parent;
      if (parent < -1 || (parent >= 0 && static_cast<std::size_t>(parent) >= i))
        keypose::fuzz::broken("ASF bone parent not before child");
      if (skeleton->bones[i].dofs.size() > 3) keypose::fuzz::broken("ASF bone with more than 3 dof");
    }
  }
  if (nul != std::string_view::npos) {
    if (skeleton) check_amc(input.substr(nul + 1), *skeleton);
    return 0;
  }
  static const auto small = keypose::parse_asf(kSmallAsf, "small.asf");
  if (!small) keypose::fuzz::broken("the fixed skeleton of the fuzz target does not parse");
  check_amc(input, *small);
  return 0;
}
