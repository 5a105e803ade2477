#pragma once
// How much a reconstruction lost.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "keypose/features.h"
#include "keypose/motion.h"

namespace keypose {

/// The paper's reconstruction error E = (1/n) sum_i |M1(i) - M2(i)|^2 over all channels of the n
/// frames (degrees^2 for rotations, skeleton units^2 for positions, summed).
double paper_error(const Motion& original, const Motion& reconstructed) noexcept;

/// The same E over the feature dimensions only.
double feature_error(const Motion& original, const Motion& reconstructed,
                     const FeatureMatrix& features) noexcept;

}  // namespace keypose
