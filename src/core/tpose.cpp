#include "keypose/tpose.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace keypose {

namespace {
// RMS difference over rotation channels between two frames, in degrees.
double rotation_rms(const Motion& m, const std::vector<std::size_t>& columns, std::size_t a, std::size_t b) {
  const auto fa = m.frame(a);
  const auto fb = m.frame(b);
  double sum = 0;
  for (std::size_t c : columns) {
    const double d = fa[c] - fb[c];
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(columns.size()));
}

bool all_zero(const Motion& m, std::size_t f) {
  const auto row = m.frame(f);
  return std::all_of(row.begin(), row.end(), [](double v) { return v == 0.0; });
}

// Frame f is a T-pose in front of the capture that starts at frame c: root rotation zero, and the
// jump from f to c far above the usual step of the capture from c on.
bool is_tpose(const Motion& motion, const std::vector<std::size_t>& rotation_columns, std::size_t f,
              std::size_t c, const TposeOptions& options) {
  const Joint& root = motion.skeleton.joints.front();
  const auto row = motion.frame(f);
  for (std::size_t k = 0; k < root.channels.size(); ++k) {
    if (is_rotation(root.channels[k]) &&
        std::abs(row[root.first_channel + k]) > options.root_rotation_epsilon_deg)
      return false;
  }
  const double jump = rotation_rms(motion, rotation_columns, f, c);
  // Median of the following neighbour differences (up to 200 of them: enough to be robust).
  std::vector<double> steps;
  const std::size_t last = std::min<std::size_t>(motion.frames - 1, c + 200);
  for (std::size_t g = c; g < last; ++g) steps.push_back(rotation_rms(motion, rotation_columns, g, g + 1));
  if (steps.empty()) return false;
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return jump >= options.min_jump_deg && jump > options.jump_factor * *mid;
}
}  // namespace

const char* synthetic_frame_kind_name(SyntheticFrameKind kind) noexcept {
  return kind == SyntheticFrameKind::kAllZero ? "all-zero" : "t-pose";
}

Result<std::vector<SyntheticFrame>> detect_leading_synthetic_frames(const Motion& motion,
                                                                    const TposeOptions& options) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  std::vector<SyntheticFrame> out;
  if (motion.frames < 3 || motion.skeleton.joints.empty()) return out;
  std::vector<std::size_t> rotation_columns;
  for (const Joint& j : motion.skeleton.joints) {
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      if (is_rotation(j.channels[c])) rotation_columns.push_back(j.first_channel + c);
    }
  }
  // Two frames at least stay to be analysed (one step to measure the capture by).
  const std::size_t limit = std::min(options.max_leading_frames, motion.frames - 2);
  for (std::size_t f = 0; f < limit; ++f) {
    if (all_zero(motion, f)) {
      out.push_back({f, SyntheticFrameKind::kAllZero});
      continue;
    }
    if (rotation_columns.empty()) break;
    std::size_t c = f + 1;  // the capture candidate: the next frame that is not all-zero
    while (c + 1 < motion.frames && all_zero(motion, c)) ++c;
    if (c + 1 >= motion.frames || !is_tpose(motion, rotation_columns, f, c, options)) break;
    out.push_back({f, SyntheticFrameKind::kTpose});
  }
  return out;
}

Result<std::optional<std::size_t>> detect_tpose(const Motion& motion, const TposeOptions& options) {
  auto frames = detect_leading_synthetic_frames(motion, options);
  if (!frames) return std::unexpected(frames.error());
  for (const SyntheticFrame& s : *frames) {
    if (s.kind == SyntheticFrameKind::kTpose) return std::optional<std::size_t>(s.frame);
  }
  return std::optional<std::size_t>();
}

std::string synthetic_frames_text(const std::vector<SyntheticFrame>& frames) {
  const bool tpose_only = std::all_of(frames.begin(), frames.end(), [](const SyntheticFrame& s) {
    return s.kind == SyntheticFrameKind::kTpose;
  });
  std::vector<std::string> items;
  for (const SyntheticFrame& s : frames) {
    items.push_back(tpose_only ? fmt::format("{}", s.frame)
                               : fmt::format("{} {}", s.frame, synthetic_frame_kind_name(s.kind)));
  }
  return fmt::format("{}{}", fmt::join(items, ", "), tpose_only ? ", T-pose" : "");
}

}  // namespace keypose
