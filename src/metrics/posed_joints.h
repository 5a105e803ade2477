#pragma once
// Internal to keypose: world positions posed once per extraction and read by every stage that
// needs them (issue 27): the source's leg chains posed for the contacts are the source's side of
// the foot slide; with promises, the source posed in full for the budget (ContactPromise::source)
// is what the contacts, the slide and the promises per joint read, and the reconstruction is
// posed in full once for the slide and the promises per joint. Everything here has the numbers of
// the scalar forward kinematics of world_positions (kinematics.h) to the bit, so that they are those
// of the public functions (detect_contacts, foot_slide, measure_joint_promises) and of the budgets'
// check of the contact promise (contact_promise.h): the leg chains are posed by the lanes built for
// that (forward_kinematics_exact_lanes, src/kinematics/fk_kernels.h).

#include <cstddef>
#include <span>
#include <vector>

#include "keypose/contacts.h"
#include "keypose/error.h"
#include "keypose/joint_promise.h"
#include "keypose/kinematics.h"
#include "keypose/motion.h"
#include "keypose/workspace.h"

namespace keypose::detail {

/// A view of posed joints: frame f's points start at positions[f * points]; joint j is point
/// slot[j], or point j when slot is empty (every joint posed, world_positions' layout).
struct PosedView {
  std::span<const Vec3> positions;
  std::size_t points = 0;
  std::span<const std::size_t> slot;

  [[nodiscard]] std::size_t slot_of(std::size_t j) const noexcept { return slot.empty() ? j : slot[j]; }
  [[nodiscard]] const Vec3& at(std::size_t f, std::size_t j) const noexcept {
    return positions[f * points + slot_of(j)];
  }
  /// Frame f's posed points, indexed by slot_of(j).
  [[nodiscard]] std::span<const Vec3> frame(std::size_t f) const noexcept {
    return positions.subspan(f * points, points);
  }
};

/// World positions of some joints on every frame, posed on the chains from the root to them
/// alone: a joint's position depends on its ancestors only (not on its own rotation, which the
/// chains' last joints skip), and forward kinematics computes each joint from its parent by the
/// same arithmetic whatever else the skeleton holds, so these are world_positions' values to the
/// bit, for the cost of the legs (11 of a CMU figure's 31 joints) and without the frames x
/// every-joint array (issue 29: those arrays were most of a warm extraction's page faults). Posed
/// eight frames at a time by forward_kinematics_exact_lanes, reading the motion's rows in place
/// (test FkLanesExactData.EveryFrameOfEverySharedFileToTheBit).
class ChainPositions {
 public:
  /// The chains of joints posed on motion (which has passed check_motion). The lanes' buffers and
  /// the positions are taken from workspace (nullptr: allocated; issue 29: a warm extraction then
  /// maps no new pages for them); the buffers go back at once, the positions with give_back_to.
  static Result<ChainPositions> pose(const Motion& motion, std::span<const std::size_t> joints,
                                     Workspace* workspace = nullptr);
  /// The positions' storage back to workspace (nullptr: nothing), when they are no longer read.
  void give_back_to(Workspace* workspace) noexcept;

  [[nodiscard]] PosedView view() const noexcept { return {positions_, points_, slot_}; }

 private:
  std::vector<std::size_t> slot_;  // the motion's joint -> its index in the chain (unposed: none)
  std::size_t points_ = 0;
  std::vector<Vec3> positions_;
};

/// Every joint of motion posed (world_positions' layout) as a view.
inline PosedView every_joint(const Motion& motion, std::span<const Vec3> positions) noexcept {
  return {positions, fk_point_count(motion.skeleton), {}};
}

/// detect_contacts reading the foot joints from posed (the motion's own positions, holding every
/// foot joint) when given; else it poses their chains itself (their storage from workspace) and,
/// when keep is given, leaves them there for foot_slide_posed, else gives them back.
Result<Contacts> detect_contacts_posed(const Motion& motion, double unit_cm, const ContactOptions& options,
                                       const PosedView* posed, ChainPositions* keep,
                                       Workspace* workspace = nullptr);

/// foot_slide reading the foot joints of source and reconstructed from src and rec when given
/// (each holding every foot joint of contacts); a null one is posed here, its storage from
/// workspace and given back.
Result<FootSlide> foot_slide_posed(const Motion& source, const Motion& reconstructed,
                                   const Contacts& contacts, const PosedView* src, const PosedView* rec,
                                   Workspace* workspace = nullptr);

/// measure_joint_promises reading the positions of source and reconstructed from src and rec when
/// given (every joint posed, world_positions' layout); a null one is posed here.
Result<std::vector<JointPromiseKept>> measure_joint_promises_posed(const Motion& source,
                                                                   const Motion& reconstructed,
                                                                   std::span<const JointPromise> rules,
                                                                   double unit_cm, const PosedView* src,
                                                                   const PosedView* rec);

}  // namespace keypose::detail
