#pragma once
// The motion model: a skeleton (joints, parent before child) and the raw channel matrix,
// exactly as the file states it. Everything else (rotations, world positions, features) is
// derived by later stages.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"

namespace keypose {

/// A 3-vector in skeleton units (for CMU files: 1/0.45 inch, see docs/conventions.md).
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  friend bool operator==(const Vec3&, const Vec3&) = default;
};

/// One of the six BVH channel kinds. Rotations are in degrees.
enum class ChannelType : std::uint8_t {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation
};

/// "Xposition" ... "Zrotation".
const char* channel_name(ChannelType type) noexcept;
/// Case-insensitive parse of a BVH channel name; nullopt if it is none of the six.
std::optional<ChannelType> parse_channel_name(std::string_view name) noexcept;
/// True for the three rotation channels.
constexpr bool is_rotation(ChannelType t) noexcept { return t >= ChannelType::kXrotation; }
/// Axis index 0 (x), 1 (y) or 2 (z) of a channel.
constexpr int channel_axis(ChannelType t) noexcept { return static_cast<int>(t) % 3; }

/// A joint of the hierarchy. Joints are stored parent before child (depth-first file order).
struct Joint {
  std::string name;
  int parent = -1;                    ///< index into Skeleton::joints, -1 for a root
  Vec3 offset;                        ///< OFFSET from the parent joint, skeleton units
  std::vector<ChannelType> channels;  ///< in file order (the order also defines Euler order)
  std::size_t first_channel = 0;      ///< column of channels[0] in the motion matrix
  std::vector<Vec3> end_sites;        ///< OFFSETs of End Site children, if any
};

/// The hierarchy.
struct Skeleton {
  std::vector<Joint> joints;

  /// Index of the joint with exactly this name, or nullopt.
  [[nodiscard]] std::optional<std::size_t> find(std::string_view name) const noexcept;
  /// Total number of channels (columns of the motion matrix).
  [[nodiscard]] std::size_t channel_count() const noexcept;
  /// Number of End Sites over all joints.
  [[nodiscard]] std::size_t end_site_count() const noexcept;
};

/// Which file format a Motion came from.
enum class SourceFormat : std::uint8_t { kBvh, kAsfAmc, kUnknown, kFbx, kGltf, kCollada, kDirectX };
/// "bvh", "asf/amc", "unknown", "fbx", "gltf", "collada", "x".
const char* source_format_name(SourceFormat f) noexcept;

/// A motion: skeleton, frame time and the frames x channels matrix (row-major, degrees for
/// rotations, skeleton units for positions), values exactly as read.
struct Motion {
  Skeleton skeleton;
  double frame_time = 0.0;     ///< seconds per frame
  std::size_t frames = 0;      ///< number of frames (rows)
  std::vector<double> values;  ///< frames * skeleton.channel_count() values
  SourceFormat format = SourceFormat::kUnknown;
  /// What the reader accepted but a user should know (e.g. surplus frames it ignored), located.
  std::vector<Error> warnings;

  /// Channels per frame (matrix width).
  [[nodiscard]] std::size_t channels() const noexcept;
  /// Row f of the matrix. Unchecked primitive (every stage reads rows through it, frame by
  /// frame): f < frames and a matrix of frames x channels values are the caller's to ensure;
  /// frame_at is the checked counterpart.
  [[nodiscard]] std::span<const double> frame(std::size_t f) const noexcept;
  [[nodiscard]] std::span<double> frame(std::size_t f) noexcept;
  /// Row f of the matrix, checked: kInvalidArgument unless f < frames and the motion passes
  /// check_motion.
  [[nodiscard]] Result<std::span<const double>> frame_at(std::size_t f) const;
  /// Frames per second, 1 / frame_time (0 if frame_time is 0).
  [[nodiscard]] double fps() const noexcept { return frame_time > 0 ? 1.0 / frame_time : 0.0; }
};

/// The frame times a capture can have, seconds (docs/formats.md, "Frame time"): from 1 µs (a
/// 1 MHz camera, beyond any motion capture system) to one hour (a time lapse). Outside them a
/// file is wrong, not a capture: key times would round to 0 or overflow in a glTF's float32.
inline constexpr double kMinFrameTime = 1e-6;
inline constexpr double kMaxFrameTime = 3600.0;

/// kInvalidArgument, the message starting with `name`, unless seconds lies in [kMinFrameTime,
/// kMaxFrameTime] (NaN and infinities are refused). Every reader and every Motion made from
/// numbers (Python's Motion(...), an AMC's frame rate) checks its frame time with it.
Result<void> check_frame_time(double seconds, std::string_view name);
/// The same range as a frame rate: kInvalidArgument, the message starting with `name`, unless fps
/// lies in [1 / kMaxFrameTime, 1 / kMinFrameTime] (an AMC's frame rate, LoadOptions::fps).
Result<void> check_frame_rate(double fps, std::string_view name);

/// The argument check of every public function that takes a skeleton: kInvalidArgument, the
/// message starting with `name`, unless every joint's parent is -1 or an earlier joint and every
/// joint's channels [first_channel, first_channel + channels.size()) lie within the
/// channel_count() columns of a frame.
Result<void> check_skeleton(const Skeleton& skeleton, std::string_view name);

/// The argument check of every public function that takes a motion: check_skeleton, then
/// kInvalidArgument unless values holds frames x skeleton.channel_count() numbers. O(joints).
Result<void> check_motion(const Motion& motion, std::string_view name);

/// The check of every function that reads two motions frame by frame together (a source and its
/// reconstruction: position_error, foot_slide, measure_joint_promises), after check_motion on
/// each: kMismatch naming both unless they have the same joints and channels, then the same
/// frames. O(1).
Result<void> check_same_shape(const Motion& a, std::string_view a_name, const Motion& b,
                              std::string_view b_name);

}  // namespace keypose
