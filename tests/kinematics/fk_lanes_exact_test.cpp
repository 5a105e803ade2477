// The exact forward kinematics lanes (forward_kinematics_exact_lanes, fk_lanes_exact.cpp) and the
// foot contacts' chains posed with them (ChainPositions, src/metrics/posed_joints.h) give the
// scalar forward kinematics' numbers to the bit, sign of zero included (issue 27: the contacts,
// the slide and the contact error must not change in any digit).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/contacts.h"
#include "keypose/kinematics.h"
#include "kinematics/fk_kernels.h"
#include "metrics/posed_joints.h"
#include "test_support.h"

namespace keypose {
namespace {

constexpr std::size_t kLanes = detail::kFkWideLanes;

// How many coordinates of every joint of every frame differ in any bit between the exact lanes and
// the scalar forward_kinematics. Frames go into the lanes in blocks of 1 to kLanes (cycling), so
// that short blocks and their repeated last lane are covered too.
std::size_t exact_lane_mismatches(const Motion& motion) {
  const Skeleton& sk = motion.skeleton;
  const std::size_t nj = sk.joints.size();
  std::vector<double> out(nj * 3 * kLanes);
  std::vector<double> scratch(detail::fk_lanes_scratch_size(sk, kLanes));
  std::vector<Vec3> points(fk_point_count(sk));
  std::vector<Mat3> rot(nj);
  std::size_t mismatches = 0;
  std::size_t block = 1;
  for (std::size_t f0 = 0; f0 < motion.frames; f0 += block, block = block % kLanes + 1) {
    const std::size_t n = std::min(block, motion.frames - f0);
    std::array<const double*, kLanes> rows{};
    for (std::size_t l = 0; l < n; ++l) rows[l] = motion.frame(f0 + l).data();
    detail::forward_kinematics_exact_lanes(sk, std::span<const double* const>(rows.data(), n), out, scratch);
    for (std::size_t l = 0; l < kLanes; ++l) {
      detail::forward_kinematics(sk, motion.frame(f0 + std::min(l, n - 1)), points, rot);
      for (std::size_t j = 0; j < nj; ++j) {
        const double want[3] = {points[j].x, points[j].y, points[j].z};
        for (std::size_t a = 0; a < 3; ++a) {
          const double got = out[(j * 3 + a) * kLanes + l];
          mismatches += std::bit_cast<std::uint64_t>(got) != std::bit_cast<std::uint64_t>(want[a]) ? 1 : 0;
        }
      }
    }
  }
  return mismatches;
}

bool same_bits(const Vec3& a, const Vec3& b) {
  return std::bit_cast<std::uint64_t>(a.x) == std::bit_cast<std::uint64_t>(b.x) &&
         std::bit_cast<std::uint64_t>(a.y) == std::bit_cast<std::uint64_t>(b.y) &&
         std::bit_cast<std::uint64_t>(a.z) == std::bit_cast<std::uint64_t>(b.z);
}

// A root with positions and three rotations, a child and a grandchild at zero offsets, every
// combination of the angles where the lanes' arithmetic could part from the scalar one: the
// quadrant boundaries, -0 and +0, and angles past the fast reduction (1e16).
TEST(FkLanesExact, QuadrantsSignedZerosAndHugeAnglesToTheBit) {
  Motion m;
  const std::vector<ChannelType> rotations = {ChannelType::kZrotation, ChannelType::kXrotation,
                                              ChannelType::kYrotation};
  Joint root{.name = "root", .parent = -1, .offset = {}, .channels = {}, .first_channel = 0, .end_sites = {}};
  root.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
  root.channels.insert(root.channels.end(), rotations.begin(), rotations.end());
  Joint child{
      .name = "child", .parent = 0, .offset = {}, .channels = rotations, .first_channel = 6, .end_sites = {}};
  Joint tip{.name = "tip", .parent = 1, .offset = {}, .channels = {}, .first_channel = 9, .end_sites = {}};
  m.skeleton.joints = {root, child, tip};
  m.frame_time = 1.0 / 120;
  const std::array<double, 8> angles = {-0.0, 0.0, 90.0, -90.0, 180.0, 270.0, 45.0, 1e16};
  // The root at (-0, -0, -0): a sign of zero that a rotation gets wrong shows in the child's place.
  for (std::size_t a = 0; a < angles.size(); ++a) {
    for (std::size_t b = 0; b < angles.size(); ++b) {
      for (std::size_t c = 0; c < angles.size(); ++c) {
        for (std::size_t d = 0; d < angles.size(); ++d) {
          const double row[9] = {-0.0,      -0.0,      -0.0,      angles[a], angles[b],
                                 angles[c], angles[d], angles[c], -0.0};
          m.values.insert(m.values.end(), std::begin(row), std::end(row));
          ++m.frames;
        }
      }
    }
  }
  ASSERT_TRUE(check_motion(m, "m"));
  EXPECT_EQ(exact_lane_mismatches(m), 0U);
}

// Every frame of every shared BVH file (CMU, Daz with two Euler orders, the six-channel joints of
// the Bandai walk, Z-up): the exact lanes equal the scalar forward kinematics, and the foot
// chains the contacts pose equal world_positions on every foot joint, to the bit.
TEST(FkLanesExactData, EveryFrameOfEverySharedFileToTheBit) {
  KEYPOSE_REQUIRE_DATA(data);
  const auto rows = test::manifest_files(data, ".bvh");
  ASSERT_FALSE(rows.empty());
  std::size_t files_with_feet = 0;
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    auto motion = read_bvh(data / row.file);
    ASSERT_TRUE(motion.has_value()) << motion.error().message;
    EXPECT_EQ(exact_lane_mismatches(*motion), 0U);

    auto feet = find_foot_joints(motion->skeleton);
    if (!feet) continue;
    ++files_with_feet;
    auto chains = detail::ChainPositions::pose(*motion, *feet);
    ASSERT_TRUE(chains.has_value()) << chains.error().message;
    auto whole = world_positions(*motion);
    ASSERT_TRUE(whole.has_value()) << whole.error().message;
    const detail::PosedView chain_view = chains->view();
    const detail::PosedView whole_view = detail::every_joint(*motion, *whole);
    std::size_t differing = 0;
    for (std::size_t f = 0; f < motion->frames; ++f) {
      for (std::size_t j : *feet) differing += same_bits(chain_view.at(f, j), whole_view.at(f, j)) ? 0 : 1;
    }
    EXPECT_EQ(differing, 0U);
  }
  EXPECT_GE(files_with_feet, 30U);
}

}  // namespace
}  // namespace keypose
