// Workspace (keypose/workspace.h): the buffers of reading and extracting reused from one file to
// the next give the same motions and extractions to the bit, and a file read again after the
// first takes no new buffer.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/huge_pages.h"
#include "keypose/load.h"
#include "keypose/pipeline.h"
#include "keypose/workspace.h"
#include "test_support.h"

namespace keypose {
namespace {

// Everything of an extraction that a stage with a workspace writes, compared exactly.
void expect_same(const Extraction& a, const Extraction& b, const std::string& file) {
  SCOPED_TRACE(file);
  EXPECT_EQ(a.analysed.frames, b.analysed.frames);
  EXPECT_EQ(a.analysed.values, b.analysed.values);
  EXPECT_EQ(a.features.rows, b.features.rows);
  EXPECT_EQ(a.features.dims, b.features.dims);
  EXPECT_EQ(a.features.values, b.features.values);
  EXPECT_EQ(a.selection.keys, b.selection.keys);
  EXPECT_EQ(a.reconstructed.values, b.reconstructed.values);
  EXPECT_EQ(a.paper_E, b.paper_E);
  EXPECT_EQ(a.feature_E, b.feature_E);
  ASSERT_TRUE(a.position && b.position);
  EXPECT_EQ(a.position->mean_cm, b.position->mean_cm);
  EXPECT_EQ(a.position->p95_cm, b.position->p95_cm);
  EXPECT_EQ(a.position->max_cm, b.position->max_cm);
  EXPECT_EQ(a.position->frame_mean_cm, b.position->frame_mean_cm);
  EXPECT_EQ(a.position->joint_max_cm, b.position->joint_max_cm);
  // The foot contacts and the slide, posed in the workspace's point spares.
  ASSERT_TRUE(a.contacts && b.contacts && a.foot_slide && b.foot_slide);
  EXPECT_EQ(a.contacts->floor_cm, b.contacts->floor_cm);
  EXPECT_EQ(a.contacts->any_contact, b.contacts->any_contact);
  EXPECT_EQ(a.contacts->contact_frames(), b.contacts->contact_frames());
  EXPECT_EQ(a.foot_slide->source_cm_per_s, b.foot_slide->source_cm_per_s);
  EXPECT_EQ(a.foot_slide->reconstruction_cm_per_s, b.foot_slide->reconstruction_cm_per_s);
  EXPECT_EQ(a.foot_slide->max_contact_error_cm, b.foot_slide->max_contact_error_cm);
  EXPECT_EQ(a.foot_slide->reconstruction_skating_ratio, b.foot_slide->reconstruction_skating_ratio);
}

TEST(Workspace, SameMotionsAndExtractionsAsWithout) {
  KEYPOSE_REQUIRE_DATA(data);
  // A longer take first, so the shorter ones after it get spares that held other values.
  const std::vector<std::string> files = {"cmu/02_04.bvh", "cmu/02_01.bvh", "cmu/09_02.bvh", "cmu/02_04.bvh"};
  Workspace workspace;
  for (const std::string& file : files) {
    const auto path = data / file;
    auto plain = load_motion(path);
    auto reused = load_motion(path, {}, workspace);
    ASSERT_TRUE(plain && reused) << file;
    EXPECT_EQ(plain->motion.frames, reused->motion.frames);
    EXPECT_EQ(plain->motion.values, reused->motion.values);
    auto a = extract_keys(*plain);
    auto b = extract_keys(*reused, {}, workspace);  // the copying path (Python's)
    ASSERT_TRUE(a && b) << file;
    expect_same(*a, *b, file);
    auto c = extract_keys(std::move(*reused), {}, workspace);  // the moving path (the CLI's)
    ASSERT_TRUE(c) << file;
    expect_same(*a, *c, file);
    workspace.give_back(std::move(*b));
    workspace.give_back(std::move(*c));
  }
}

TEST(Workspace, AFileReadAgainTakesNoNewBuffer) {
  KEYPOSE_REQUIRE_DATA(data);
  Workspace workspace;
  const auto path = data / "cmu/02_01.bvh";
  std::vector<std::size_t> counts;
  std::vector<std::size_t> bytes;
  for (int round = 0; round < 3; ++round) {
    auto loaded = load_motion(path, {}, workspace);
    ASSERT_TRUE(loaded);
    auto ex = extract_keys(std::move(*loaded), {}, workspace);
    ASSERT_TRUE(ex);
    workspace.give_back(std::move(*ex));
    counts.push_back(workspace.spare_count());
    bytes.push_back(workspace.spare_bytes());
  }
  // The channel matrix (analysed), the features, the reconstruction, the distances, the foot
  // contacts' two chains' positions (source and reconstruction; the chains are posed from the
  // motions' rows in place) and the p95's table of counts: the same seven buffers every round, so
  // no round after the first allocated one.
  EXPECT_EQ(counts, (std::vector<std::size_t>{7, 7, 7}));
  EXPECT_EQ(bytes[1], bytes[0]);
  EXPECT_EQ(bytes[2], bytes[0]);
  EXPECT_GT(bytes[0], std::size_t{344} * 96 * sizeof(double));  // at least the walk's 344 x 96 channels
}

TEST(Workspace, TakesTheSmallestSpareThatFitsAndKeepsTheLargest) {
  Workspace workspace;
  for (std::size_t n = 1; n <= Workspace::kMaxSpares + 3; ++n) {
    std::vector<double> v;
    v.reserve(n * 100);
    workspace.give_back(std::move(v));
  }
  workspace.give_back(std::vector<double>{});  // no storage: nothing kept
  EXPECT_EQ(workspace.spare_count(), Workspace::kMaxSpares);
  // The three smallest (100, 200, 300 values) were dropped; 450 values fit the 500 first.
  std::vector<double> taken = workspace.take_values(450);
  EXPECT_TRUE(taken.empty());
  EXPECT_EQ(taken.capacity(), std::size_t{500});  // reserve gave each exactly its n * 100
  EXPECT_EQ(workspace.spare_count(), Workspace::kMaxSpares - 1);
  // Nothing holds 10^6 values: a new buffer with that room, the spares left as they are.
  std::vector<double> fresh = workspace.take_values(1'000'000);
  EXPECT_GE(fresh.capacity(), std::size_t{1'000'000});
  EXPECT_EQ(workspace.spare_count(), Workspace::kMaxSpares - 1);
  EXPECT_EQ(workspace.take_values(1401).capacity(), std::size_t{1500});  // the largest spare
}

// The table of counts (kth_smallest's): zeros in the kept storage, one table kept, the largest.
TEST(Workspace, KeepsOneTableOfCountsTheLargest) {
  Workspace workspace;
  const std::size_t none = workspace.spare_bytes();  // the empty text buffer's inline room
  std::vector<std::uint32_t> table = workspace.take_counts(1000);
  EXPECT_EQ(table, std::vector<std::uint32_t>(1000, 0));
  EXPECT_EQ(workspace.spare_count(), std::size_t{0});
  table[7] = 3;
  const std::uint32_t* storage = table.data();
  workspace.give_back(std::move(table));
  EXPECT_EQ(workspace.spare_count(), std::size_t{1});
  EXPECT_EQ(workspace.spare_bytes(), none + std::size_t{1000} * sizeof(std::uint32_t));
  std::vector<std::uint32_t> again = workspace.take_counts(500);  // fits: the same storage, zeroed
  EXPECT_EQ(again.data(), storage);
  EXPECT_EQ(again, std::vector<std::uint32_t>(500, 0));
  EXPECT_EQ(workspace.spare_count(), std::size_t{0});
  std::vector<std::uint32_t> small(10, 1);
  workspace.give_back(std::move(again));
  workspace.give_back(std::move(small));  // smaller than the kept one: dropped
  EXPECT_EQ(workspace.spare_count(), std::size_t{1});
  EXPECT_EQ(workspace.spare_bytes(), none + std::size_t{1000} * sizeof(std::uint32_t));
  EXPECT_EQ(workspace.take_counts(2000).size(), std::size_t{2000});  // too small: a new table
  workspace.give_back(std::vector<std::uint32_t>{});                 // no storage: nothing kept
  EXPECT_EQ(workspace.spare_count(), std::size_t{0});
}

// A new buffer of 128 KB or more fills whole 2 MB huge pages but for malloc's header (64 bytes), so
// that glibc maps exactly whole huge pages for it (src/core/huge_pages.h); smaller ones are as asked.
TEST(Workspace, NewLargeBuffersFillWholeHugePages) {
  EXPECT_EQ(detail::huge_page_capacity(1000, sizeof(double)), std::size_t{1000});
  EXPECT_EQ(detail::huge_page_capacity(16'383, sizeof(double)), std::size_t{16'383});  // < 128 KB
  // 128 KB of doubles: one huge page, 2 MB - 64 bytes = 262 136 doubles; and 1 MB likewise.
  EXPECT_EQ(detail::huge_page_capacity(16'384, sizeof(double)), std::size_t{262'136});
  EXPECT_EQ(detail::huge_page_capacity(131'072, sizeof(double)), std::size_t{262'136});
  EXPECT_EQ(detail::huge_page_capacity(262'136, sizeof(double)), std::size_t{262'136});
  // One double more needs a second page: 4 MB - 64 bytes.
  EXPECT_EQ(detail::huge_page_capacity(262'137, sizeof(double)), std::size_t{524'280});
  // 24-byte points (Vec3): floor((4 MB - 64) / 24) = 174 760, at least the 100 000 asked.
  EXPECT_EQ(detail::huge_page_capacity(100'000, 24), std::size_t{174'760});
  Workspace workspace;
  EXPECT_EQ(workspace.take_values(300'000).capacity(), std::size_t{524'280});
  EXPECT_EQ(workspace.take_text(3'000'000).capacity(), std::size_t{4 * 1024 * 1024 - 64 - 1});
}

}  // namespace
}  // namespace keypose
