#pragma once
// Invariants that every fuzz target checks on what a reader returns. A violation prints what
// broke and aborts, which libFuzzer reports as a crash with the input that caused it.

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose::fuzz {

[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

/// An Error has a message, and a position (when it has one) inside the text: line 1..lines+1,
/// column >= 1; "no position" is line 0 with column 0. Lines end at LF, and at a CR that no LF
/// follows (the ASF/AMC readers take a lone CR as a line end, docs/formats.md), so the bound holds
/// for either way of counting.
inline void check_error(const Error& e, std::string_view text) {
  if (e.message.empty()) broken("error without a message");
  if (e.line == 0) {
    if (e.column != 0) broken("column without a line");
    return;
  }
  if (e.column == 0) broken("line without a column");
  std::size_t lines = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool lone_cr = text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n');
    lines += text[i] == '\n' || lone_cr ? 1 : 0;
  }
  if (e.line > lines + 1) broken("error line beyond the end of the text");
  if (e.column > text.size() + 1) broken("error column beyond the end of the text");
  (void)e.located_message();
}

/// A Motion is self-consistent: parents before children, channel columns contiguous in joint
/// order, frames x channels values, all finite, positive finite frame time.
inline void check_motion(const Motion& m) {
  if (m.skeleton.joints.empty()) broken("motion without joints");
  std::size_t column = 0;
  for (std::size_t i = 0; i < m.skeleton.joints.size(); ++i) {
    const Joint& j = m.skeleton.joints[i];
    if (j.parent < -1 || (j.parent >= 0 && static_cast<std::size_t>(j.parent) >= i))
      broken("parent not before child");
    if (j.first_channel != column && !j.channels.empty()) broken("channel columns not contiguous");
    if (j.channels.size() > 6) broken("more than six channels");
    column += j.channels.size();
  }
  if (column != m.channels()) broken("channels() differs from the joints' channels");
  if (m.values.size() != m.frames * m.channels()) broken("values != frames x channels");
  if (!(m.frame_time > 0) || !std::isfinite(m.frame_time)) broken("frame time not positive");
  for (double v : m.values) {
    if (!std::isfinite(v)) broken("non-finite value");
  }
}

/// Two motions have the same skeleton (names, parents, channels, end sites), frames and frame time.
inline void check_same_structure(const Motion& a, const Motion& b) {
  if (a.frames != b.frames) broken("round trip changed the frame count");
  if (a.frame_time != b.frame_time) broken("round trip changed the frame time");
  if (a.skeleton.joints.size() != b.skeleton.joints.size()) broken("round trip changed the joint count");
  for (std::size_t i = 0; i < a.skeleton.joints.size(); ++i) {
    const Joint& x = a.skeleton.joints[i];
    const Joint& y = b.skeleton.joints[i];
    if (x.name != y.name) broken("round trip changed a joint name");
    if (x.parent != y.parent) broken("round trip changed a parent");
    if (x.channels != y.channels) broken("round trip changed the channels");
    if (x.end_sites.size() != y.end_sites.size()) broken("round trip changed the end sites");
  }
}

}  // namespace keypose::fuzz
