#pragma once
// Internal to keypose: the stages of load_motion and extract_keys with their large buffers taken
// from a Workspace's spares (keypose/workspace.h) instead of allocated afresh. Each is the public
// function of the same stage with a workspace passed in (nullptr: allocate, what the public one
// does), so both give the same results to the bit. A spare is taken once the exact size is known,
// and what it held is never read: it is cleared (its capacity kept) and then written in full.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/contacts.h"
#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/motion.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/workspace.h"

namespace keypose::detail {

/// read_text_file (io.h) into storage (Workspace::take_text).
Result<std::string> read_text_file_into(const std::filesystem::path& path, std::size_t max_bytes,
                                        std::string&& storage);
/// parse_bvh (bvh.h) with the channel matrix in a spare of workspace (nullptr: allocated), taken
/// once the header has said how many values follow.
Result<Motion> parse_bvh_with(std::string_view text, std::string_view file_name,
                              const BvhReadOptions& options, Workspace* workspace);
/// slice_frames (reconstruct.h) with the slice's channel matrix in a spare of workspace.
Result<Motion> slice_frames_with(const Motion& motion, std::size_t first, std::size_t count,
                                 Workspace* workspace);
/// extract_features (features.h) with the matrix in a spare of workspace.
Result<FeatureMatrix> extract_features_with(const Motion& motion, std::span<const std::size_t> frames,
                                            const FeatureOptions& options, Workspace* workspace);
/// reconstruct (reconstruct.h) with the rebuilt channel matrix in a spare of workspace.
Result<Motion> reconstruct_with(const Motion& motion, std::span<const std::size_t> keys,
                                const ReconstructOptions& options, Workspace* workspace);
/// position_error (position_error.h) with the distances of every frame and joint (kept for the
/// percentile) in a spare of workspace, given back at the end.
Result<PositionError> position_error_with(const Motion& original, const Motion& reconstructed,
                                          const PositionErrorOptions& options, Workspace* workspace);

}  // namespace keypose::detail
