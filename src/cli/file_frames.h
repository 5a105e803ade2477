#pragma once
// Outputs in the file's frame numbering (docs/cli.md, "Conventions": frame i of every output is
// file frame i). An extraction rebuilds the analysed frames only; the leading synthetic frames it
// skipped (the CMU T-pose, all-zero bind poses) are put back in front as they stand in the file.

#include "keypose/error.h"
#include "keypose/motion.h"
#include "keypose/pipeline.h"

namespace keypose::cli {

/// extract --write-reconstruction: the skipped leading frames [0, first_frame) of file, unchanged,
/// followed by ex.reconstructed, so that frame i of the result is file frame i and the result has
/// the file's frame count. file must be the motion ex was extracted from, with all its frames
/// (load_and_extract with RunNeeds::loaded_motion); kInvalidArgument when it is not.
Result<Motion> reconstruction_in_file_frames(const Motion& file, const Extraction& ex);

}  // namespace keypose::cli
