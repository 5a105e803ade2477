#pragma once
// How much a reconstruction lost.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/motion.h"

namespace keypose {

/// The paper's reconstruction error E = (1/n) sum_i |M1(i) - M2(i)|^2 over all channels of the n
/// frames (degrees^2 for rotations, skeleton units^2 for positions, summed). kInvalidArgument when
/// a motion fails check_motion or has no frames; kMismatch when their frame or channel counts
/// differ.
Result<double> paper_error(const Motion& original, const Motion& reconstructed);

/// The term of each frame of the paper's E, |M1(i) - M2(i)|^2 over all channels: E is their mean
/// (the report's plot of it). Errors as paper_error.
Result<std::vector<double>> paper_error_per_frame(const Motion& original, const Motion& reconstructed);

/// The same E over the feature dimensions only. Errors as paper_error, and kInvalidArgument when
/// a feature column (features.columns[d].motion_column) is not a channel of the motions.
Result<double> feature_error(const Motion& original, const Motion& reconstructed,
                             const FeatureMatrix& features);

}  // namespace keypose
