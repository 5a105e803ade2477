#pragma once
// Test helper: reading a KeySelection's params by name (the selectors report their work and
// results there), shared by the optimal, exact-budget and pinned-keys tests.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "keypose/select.h"

namespace keypose::test {

/// The value of param `name`; a test failure (and -1) when the selection has none.
inline double param(const KeySelection& s, const std::string& name) {
  for (const auto& [k, v] : s.params)
    if (k == name) return v;
  ADD_FAILURE() << "no param " << name;
  return -1.0;
}

/// Whether the selection has param `name`.
inline bool has_param(const KeySelection& s, const std::string& name) {
  return std::any_of(s.params.begin(), s.params.end(), [&](const auto& p) { return p.first == name; });
}

}  // namespace keypose::test
