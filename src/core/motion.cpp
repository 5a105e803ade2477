#include "keypose/motion.h"

#include <fmt/format.h>

#include <array>
#include <cassert>
#include <cctype>

#include "text.h"

namespace keypose {

namespace {
constexpr std::array<const char*, 6> kChannelNames = {"Xposition", "Yposition", "Zposition",
                                                      "Xrotation", "Yrotation", "Zrotation"};

using text::iequals;
}  // namespace

const char* channel_name(ChannelType type) noexcept { return kChannelNames[static_cast<std::size_t>(type)]; }

std::optional<ChannelType> parse_channel_name(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kChannelNames.size(); ++i) {
    if (iequals(name, kChannelNames[i])) return static_cast<ChannelType>(i);
  }
  return std::nullopt;
}

std::optional<std::size_t> Skeleton::find(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return i;
  }
  return std::nullopt;
}

std::size_t Skeleton::channel_count() const noexcept {
  std::size_t n = 0;
  for (const auto& j : joints) n += j.channels.size();
  return n;
}

std::size_t Skeleton::end_site_count() const noexcept {
  std::size_t n = 0;
  for (const auto& j : joints) n += j.end_sites.size();
  return n;
}

const char* source_format_name(SourceFormat f) noexcept {
  switch (f) {
    case SourceFormat::kBvh: return "bvh";
    case SourceFormat::kAsfAmc: return "asf/amc";
    case SourceFormat::kFbx: return "fbx";
    case SourceFormat::kGltf: return "gltf";
    case SourceFormat::kCollada: return "collada";
    case SourceFormat::kDirectX: return "x";
    case SourceFormat::kUnknown: break;
  }
  return "unknown";
}

std::size_t Motion::channels() const noexcept {
  // O(1) on the hot path: the matrix width, once there are frames.
  return frames > 0 ? values.size() / frames : skeleton.channel_count();
}

std::span<const double> Motion::frame(std::size_t f) const noexcept {
  assert(f < frames);
  const std::size_t c = channels();
  return {values.data() + f * c, c};
}

std::span<double> Motion::frame(std::size_t f) noexcept {
  assert(f < frames);
  const std::size_t c = channels();
  return {values.data() + f * c, c};
}

Result<std::span<const double>> Motion::frame_at(std::size_t f) const {
  if (auto ok = check_motion(*this, "motion"); !ok) return std::unexpected(ok.error());
  if (f >= frames) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("frame {} is out of range: the motion has {} frames", f, frames));
  }
  return frame(f);
}

Result<void> check_skeleton(const Skeleton& skeleton, std::string_view name) {
  const std::size_t width = skeleton.channel_count();
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    if (joint.parent < -1 || (joint.parent >= 0 && static_cast<std::size_t>(joint.parent) >= j)) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("{}: joint {} (\"{}\") has parent {}, which is not -1 or an earlier joint",
                              name, j, joint.name, joint.parent));
    }
    // Written so that a huge first_channel cannot wrap around.
    if (joint.first_channel > width || joint.channels.size() > width - joint.first_channel) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("{}: joint {} (\"{}\") has channels {}..{}, outside the {} channels of a frame",
                              name, j, joint.name, joint.first_channel,
                              joint.first_channel + joint.channels.size(), width));
    }
  }
  return {};
}

Result<void> check_frame_time(double seconds, std::string_view name) {
  if (seconds >= kMinFrameTime && seconds <= kMaxFrameTime) return {};
  return fail(
      ErrorCode::kInvalidArgument, "", 0, 0,
      fmt::format("{} {} s is not a frame time a capture can have: keypose takes {} s (1 MHz) to {} s "
                  "(one frame an hour)",
                  name, seconds, kMinFrameTime, kMaxFrameTime));
}

Result<void> check_frame_rate(double fps, std::string_view name) {
  if (fps >= 1.0 / kMaxFrameTime && fps <= 1.0 / kMinFrameTime) return {};
  return fail(ErrorCode::kInvalidArgument, "", 0, 0,
              fmt::format("{} {} fps is not a frame rate a capture can have: keypose takes {:.6g} fps (one "
                          "frame an hour) to {:.0f} fps (1 MHz)",
                          name, fps, 1.0 / kMaxFrameTime, 1.0 / kMinFrameTime));
}

Result<void> check_motion(const Motion& motion, std::string_view name) {
  if (auto ok = check_skeleton(motion.skeleton, name); !ok) return ok;
  const std::size_t width = motion.skeleton.channel_count();
  if (width != 0 && motion.frames > motion.values.max_size() / width) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("{}: frames ({}) x channels ({}) is larger than any matrix", name, motion.frames, width));
  }
  if (motion.values.size() != motion.frames * width) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{}: values holds {} numbers, not frames x channels = {} x {}", name,
                            motion.values.size(), motion.frames, width));
  }
  return {};
}

Result<void> check_same_shape(const Motion& a, std::string_view a_name, const Motion& b,
                              std::string_view b_name) {
  if (a.channels() != b.channels() || a.skeleton.joints.size() != b.skeleton.joints.size()) {
    return fail(
        ErrorCode::kMismatch, "", 0, 0,
        fmt::format("{} and {} differ in skeleton: {} vs {} channels, {} vs {} joints", a_name, b_name,
                    a.channels(), b.channels(), a.skeleton.joints.size(), b.skeleton.joints.size()));
  }
  if (a.frames != b.frames) {
    return fail(
        ErrorCode::kMismatch, "", 0, 0,
        fmt::format("{} and {} differ in length: {} vs {} frames", a_name, b_name, a.frames, b.frames));
  }
  return {};
}

}  // namespace keypose
