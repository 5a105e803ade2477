#pragma once
// Internal to src/select: uniform doubles from std::mt19937_64 bits, the same on every standard
// library (std::uniform_real_distribution is not), as kmeans.cpp converts them.

#include <random>

namespace keypose::detail {

/// Uniform in [0, 1).
inline double unit_random(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace keypose::detail
