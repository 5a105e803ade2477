// libFuzzer target for the BVH reader: parse_bvh on arbitrary bytes must return a Motion whose
// invariants hold or a located Error, never crash, hang or read out of bounds (ASan + UBSan).
// A Motion that was read must also survive a write/read round trip with the same structure.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "fuzz_checks.h"
#include "keypose/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  keypose::BvhReadOptions options;
  options.max_depth = 256;  // deep enough for any real file, small enough to stay fast
  auto motion = keypose::parse_bvh(text, "fuzz.bvh", options);
  if (!motion) {
    keypose::fuzz::check_error(motion.error(), text);
    return 0;
  }
  keypose::fuzz::check_motion(*motion);

  // Round trip: what the writer makes of an accepted motion must be accepted again, with the same
  // skeleton, frame count and frame time. Skipped for huge outputs (the writer is linear).
  if (motion->frames <= 10000 && motion->values.size() <= 200000) {
    keypose::BvhWriteOptions write;
    write.decimals = 17;
    // A motion the reader accepted passes check_motion: the writer must take it.
    auto again_text = keypose::format_bvh(*motion, write);
    if (!again_text) {
      std::fprintf(stderr, "writer refused an accepted motion: %s\n",
                   again_text.error().located_message().c_str());
      std::abort();
    }
    auto again = keypose::parse_bvh(*again_text, "roundtrip.bvh", options);
    if (!again) {
      std::fprintf(stderr, "round trip rejected: %s\n", again.error().located_message().c_str());
      std::abort();
    }
    keypose::fuzz::check_same_structure(*motion, *again);
  }
  return 0;
}
