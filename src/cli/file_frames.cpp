// The rebuilt motion in the file's frame numbering (file_frames.h).

#include "file_frames.h"

#include <fmt/format.h>

#include <iterator>

namespace keypose::cli {

Result<Motion> reconstruction_in_file_frames(const Motion& file, const Extraction& ex) {
  const Motion& rebuilt = ex.reconstructed;
  const std::size_t c = rebuilt.channels();
  if (file.frames != ex.frames_in_file || file.channels() != c ||
      ex.first_frame + rebuilt.frames != file.frames) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("the file's {} frames are needed to number the {} rebuilt frames from frame {}",
                            file.frames, rebuilt.frames, ex.first_frame));
  }
  Motion out;
  out.skeleton = rebuilt.skeleton;
  out.frame_time = rebuilt.frame_time;
  out.format = rebuilt.format;
  out.frames = file.frames;
  out.values.reserve(file.values.size());
  const auto skipped_end = file.values.begin() + static_cast<std::ptrdiff_t>(ex.first_frame * c);
  out.values.insert(out.values.end(), file.values.begin(), skipped_end);
  out.values.insert(out.values.end(), rebuilt.values.begin(), rebuilt.values.end());
  return out;
}

}  // namespace keypose::cli
