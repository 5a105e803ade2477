#include "keypose/motion.h"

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

const char* channel_name(ChannelType type) noexcept {
  return kChannelNames[static_cast<std::size_t>(type)];
}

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

}  // namespace keypose
