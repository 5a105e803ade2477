#pragma once
// Shared by the selector tests of tests/select: the paper's E of linear interpolation between
// keys, computed directly, and the shape every selection must have.

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "keypose/motion.h"
#include "select/common/segment_cost.h"

namespace keypose::test {

/// E of linear interpolation between the keys (the paper's E, all channels), directly.
inline double linear_E(const Motion& m, const std::vector<std::size_t>& keys) {
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) s += detail::linear_segment_cost(m, keys[k], keys[k + 1]);
  return s / static_cast<double>(m.frames);
}

/// `count` keys, strictly increasing, from the first row to the last of `rows`.
inline void expect_valid(const std::vector<std::size_t>& keys, std::size_t rows, std::size_t count) {
  ASSERT_EQ(keys.size(), count);
  EXPECT_EQ(keys.front(), 0u);
  EXPECT_EQ(keys.back(), rows - 1);
  for (std::size_t i = 1; i < keys.size(); ++i) EXPECT_LT(keys[i - 1], keys[i]);
}

}  // namespace keypose::test
