#pragma once
// Foot contacts found in the source motion, and how much the feet slide: where a reduced motion
// fails its users first (feet that drift while they should stand). docs/algorithms.md, "Foot
// contacts and sliding", gives the rules and where the defaults come from.

#include <cstddef>
#include <string>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// Thresholds of the contact rule and of the foot skating ratio, in centimetres and seconds.
struct ContactOptions {
  /// A foot joint is low enough when it lies within height_cm of its lowest height in the clip
  /// (along the up axis). 5 cm: the contact height of the foot skating ratio of Karunratanakul
  /// et al. (GMD, ICCV 2023). >= 0.
  double height_cm = 5.0;
  /// ... and slow enough when its speed (3-D, central differences) is at most speed_cm_per_s.
  /// 20 cm/s: our choice (the speed of issue 27's measurement; a planted foot moves a few cm/s
  /// through marker noise, a swinging one a metre per second and more). >= 0.
  double speed_cm_per_s = 20.0;
  /// The foot skating ratio counts a step as skating when a low foot moves horizontally faster
  /// than this: 2.5 cm per frame at 20 fps, GMD's threshold. > 0.
  double skate_speed_cm_per_s = 50.0;
};

/// Every field finite and in range (the ranges above): kInvalidArgument naming the field.
Result<void> check_contact_options(const ContactOptions& options);

/// One stretch of frames on which a foot joint stands: frames first..last (inclusive), rows of
/// the motion given to detect_contacts.
struct ContactInterval {
  std::size_t joint = 0;  ///< index into skeleton.joints
  std::size_t first = 0;
  std::size_t last = 0;
  friend bool operator==(const ContactInterval&, const ContactInterval&) = default;
};

/// The feet of a skeleton and the frames they stand on.
struct Contacts {
  /// The foot joints, skeleton order: in each leg (a branch of the pelvis without the head, as
  /// the unit rule finds them, units.h), the joints named *foot*, *ankle* or *toe* (ASCII case
  /// ignored); a leg without such a name gives its deepest leaf joint and that joint's parent.
  std::vector<std::size_t> joints;
  std::size_t legs = 0;  ///< legs found
  int up_axis = 1;       ///< 0 x, 1 y, 2 z: figure_height's up axis (units.h)
  int up_sign = 1;
  std::string up_note;                     ///< how the up axis was found (figure_height's note)
  std::vector<double> floor_cm;            ///< per foot joint: its lowest height in the clip, cm
  std::vector<ContactInterval> intervals;  ///< by joint (skeleton order), then by first frame
  /// Per frame: true when some foot joint stands on it. frames entries.
  std::vector<bool> any_contact;
  std::size_t frames = 0;  ///< frames of the motion looked at
  ContactOptions options;  ///< the thresholds used
  double unit_cm = 0.0;    ///< centimetres per skeleton unit used

  /// Frames (counted once per joint) on which a foot joint stands.
  [[nodiscard]] std::size_t contact_frames() const noexcept;
};

/// The foot joints of a skeleton (Contacts::joints). kInvalidArgument when the skeleton fails
/// check_skeleton, and when there is no leg or no foot joint (the message names what was looked
/// for).
Result<std::vector<std::size_t>> find_foot_joints(const Skeleton& skeleton);

/// The contacts of motion (frame_time > 0 gives the speeds) with unit_cm centimetres per unit:
/// a foot joint stands on frame t when it lies within options.height_cm of its own lowest height
/// over the motion and moves at most options.speed_cm_per_s there. kInvalidArgument when the
/// motion fails check_motion, has fewer than 2 frames or frame_time <= 0, unit_cm <= 0, the
/// options fail check_contact_options, or no feet are found (find_foot_joints).
Result<Contacts> detect_contacts(const Motion& motion, double unit_cm, const ContactOptions& options = {});

/// How much the feet slide in a motion rebuilt from keys, against the source.
struct FootSlide {
  /// Mean horizontal speed (perpendicular to the up axis; forward differences, backward on the
  /// last frame) of the foot joints over their contact frames, cm/s: source and reconstruction.
  double source_cm_per_s = 0.0;
  double reconstruction_cm_per_s = 0.0;
  /// The largest distance between a reconstructed and a source foot joint on a contact frame, cm.
  double max_contact_error_cm = 0.0;
  /// The foot skating ratio (GMD): the share of frame steps t -> t+1 on which some foot joint lies
  /// within height_cm of its floor (the source's) on both frames and moves horizontally faster
  /// than skate_speed_cm_per_s. In [0, 1].
  double source_skating_ratio = 0.0;
  double reconstruction_skating_ratio = 0.0;
  std::size_t contact_frames = 0;  ///< Contacts::contact_frames()
};

/// The foot slide of reconstructed against source, at the contacts found in source. kMismatch
/// when the two motions differ in frames or channels or contacts were found on another frame
/// count; kInvalidArgument when a motion fails check_motion or frame_time <= 0.
Result<FootSlide> foot_slide(const Motion& source, const Motion& reconstructed, const Contacts& contacts);

}  // namespace keypose
