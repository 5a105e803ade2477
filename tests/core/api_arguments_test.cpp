// Every public function that takes indices, spans or two motions refuses bad arguments with a
// located Result (docs/architecture.md, "Argument checking"): one test per function feeds it each
// kind of bad argument that applies (sizes that disagree, an empty or malformed motion, keys
// unsorted, duplicated, out of range or without the first or last frame, key counts out of
// range), checks the code and that the message names the argument, then makes one good call and
// checks its value. Built and run under the sanitizer build too, where a read out of bounds fails.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/features.h"
#include "keypose/gltf.h"
#include "keypose/kinematics.h"
#include "keypose/metrics.h"
#include "keypose/motion.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"
#include "keypose/render.h"
#include "keypose/select.h"
#include "keypose/select_cited.h"
#include "keypose/select_extra.h"
#include "keypose/selectors.h"
#include "keypose/tpose.h"
#include "keypose/tsne.h"
#include "keypose/units.h"

namespace keypose {
namespace {

// A root with three position and three rotation channels and a child with three rotations and an
// End Site: 9 channels. Frame f: root at (f, 0, 0), child turned 10 f degrees about Z.
Motion two_joint_motion(std::size_t frames) {
  Motion m;
  Joint root;
  root.name = "Hips";
  root.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition,
                   ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  Joint child;
  child.name = "Spine";
  child.parent = 0;
  child.offset = {0.0, 10.0, 0.0};
  child.channels = {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  child.first_channel = 6;
  child.end_sites = {{0.0, 5.0, 0.0}};
  m.skeleton.joints = {root, child};
  m.frame_time = 1.0 / 30.0;
  m.frames = frames;
  for (std::size_t f = 0; f < frames; ++f) {
    const auto d = static_cast<double>(f);
    const std::vector<double> row = {d, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0 * d, 0.0, 0.0};
    m.values.insert(m.values.end(), row.begin(), row.end());
  }
  return m;
}

// The motion with one value too few: its matrix is not frames x channels.
Motion short_matrix(std::size_t frames) {
  Motion m = two_joint_motion(frames);
  m.values.pop_back();
  return m;
}

// A joint whose channels reach past the frame.
Motion bad_channels(std::size_t frames) {
  Motion m = two_joint_motion(frames);
  m.skeleton.joints[1].first_channel = 7;
  return m;
}

// A feature matrix of `rows` rows of the child's three rotation channels.
FeatureMatrix features_of(const Motion& m) {
  std::vector<std::size_t> frames(m.frames);
  for (std::size_t f = 0; f < m.frames; ++f) frames[f] = f;
  auto fm = extract_features(m, frames, {.exclude_joints = {}, .drop_root_translation = true});
  EXPECT_TRUE(fm.has_value());
  return fm.value();
}

FeatureMatrix short_features(const Motion& m) {
  FeatureMatrix fm = features_of(m);
  fm.values.pop_back();
  return fm;
}

// The result failed with `code` and a message that contains `word` (the argument's name).
template <typename T>
void expect_error(const Result<T>& r, ErrorCode code, std::string_view word, const char* what) {
  ASSERT_FALSE(r.has_value()) << what << ": accepted";
  EXPECT_EQ(r.error().code, code) << what << ": " << r.error().message;
  EXPECT_NE(r.error().message.find(word), std::string::npos)
      << what << ": \"" << r.error().message << "\" does not name " << word;
}

using Keys = std::vector<std::size_t>;

// The bad key lists of a motion of 5 frames, each with what check_keys names.
struct BadKeys {
  Keys keys;
  const char* word;
  const char* what;
};
std::vector<BadKeys> bad_keys_of_five() {
  return {{{}, "keys is empty", "no keys"},
          {{0, 3, 2, 4}, "not sorted", "unsorted"},
          {{0, 2, 2, 4}, "duplicate", "duplicate"},
          {{0, 2, 9}, "out of range", "out of range"},
          {{1, 2, 4}, "start at frame 0", "without frame 0"},
          {{0, 2, 3}, "end at the last frame", "without the last frame"}};
}

TEST(ApiArguments, CheckMotionAndSkeleton) {
  expect_error(check_motion(short_matrix(3), "original"), ErrorCode::kInvalidArgument, "original: values",
               "short matrix");
  expect_error(check_motion(bad_channels(3), "motion"), ErrorCode::kInvalidArgument, "channels", "channels");
  Skeleton loop = two_joint_motion(1).skeleton;
  loop.joints[1].parent = 1;
  expect_error(check_skeleton(loop, "skeleton"), ErrorCode::kInvalidArgument, "parent", "own parent");
  EXPECT_TRUE(check_motion(two_joint_motion(3), "motion").has_value());
  EXPECT_TRUE(check_motion(Motion{}, "motion").has_value());  // empty but well formed
}

TEST(ApiArguments, MotionFrameAt) {
  const Motion m = two_joint_motion(3);
  expect_error(m.frame_at(3), ErrorCode::kInvalidArgument, "frame 3", "frame past the end");
  expect_error(Motion{}.frame_at(0), ErrorCode::kInvalidArgument, "frame 0", "empty motion");
  expect_error(short_matrix(3).frame_at(0), ErrorCode::kInvalidArgument, "values", "short matrix");
  auto row = m.frame_at(2);
  ASSERT_TRUE(row.has_value());
  EXPECT_EQ(row->size(), 9U);
  EXPECT_EQ((*row)[6], 20.0);
}

TEST(ApiArguments, ForwardKinematics) {
  const Motion m = two_joint_motion(3);
  const std::vector<double> short_frame(8, 0.0);
  expect_error(forward_kinematics(m.skeleton, short_frame), ErrorCode::kInvalidArgument, "frame holds 8",
               "short frame");
  Pose pose;
  expect_error(forward_kinematics(m.skeleton, std::vector<double>(10, 0.0), pose),
               ErrorCode::kInvalidArgument, "frame holds 10", "long frame");
  expect_error(forward_kinematics(bad_channels(1).skeleton, m.frame(0)), ErrorCode::kInvalidArgument,
               "skeleton", "bad skeleton");
  auto good = forward_kinematics(m.skeleton, m.frame(1));
  ASSERT_TRUE(good.has_value());
  ASSERT_EQ(good->joints.size(), 2U);
  EXPECT_DOUBLE_EQ(good->joints[1].x, 1.0);
  EXPECT_DOUBLE_EQ(good->joints[1].y, 10.0);
  ASSERT_TRUE(forward_kinematics(m.skeleton, m.frame(0), pose).has_value());
  ASSERT_EQ(pose.end_sites.size(), 1U);
  EXPECT_DOUBLE_EQ(pose.end_sites[0].y, 15.0);
}

TEST(ApiArguments, WorldPositions) {
  const Motion m = two_joint_motion(4);
  const std::size_t p = fk_point_count(m.skeleton);  // 3
  std::vector<Mat3> scratch;
  std::vector<Vec3> out(2 * p);
  expect_error(world_positions(m, 3, 2, out, scratch), ErrorCode::kInvalidArgument, "first + count",
               "range past the end");
  expect_error(world_positions(m, 5, 0, std::span<Vec3>{}, scratch), ErrorCode::kInvalidArgument,
               "first + count", "first past the end");
  expect_error(world_positions(m, 0, static_cast<std::size_t>(-1), out, scratch), ErrorCode::kInvalidArgument,
               "first + count", "count that wraps");
  std::vector<Vec3> small(2 * p - 1);
  expect_error(world_positions(m, 1, 2, small, scratch), ErrorCode::kInvalidArgument, "out holds",
               "small out");
  expect_error(world_positions(short_matrix(4)), ErrorCode::kInvalidArgument, "values", "short matrix");
  std::vector<Vec3> all;
  expect_error(world_positions(bad_channels(4), all), ErrorCode::kInvalidArgument, "channels",
               "bad channels");
  ASSERT_TRUE(world_positions(m, 1, 2, out, scratch).has_value());
  EXPECT_DOUBLE_EQ(out[0].x, 1.0);  // root of frame 1
  EXPECT_DOUBLE_EQ(out[p].x, 2.0);  // root of frame 2
  auto flat = world_positions(m);
  ASSERT_TRUE(flat.has_value());
  EXPECT_EQ(flat->size(), 4 * p);
}

TEST(ApiArguments, LocalRotationsAndJointRotation) {
  const Motion m = two_joint_motion(3);
  std::vector<Quat> out;
  expect_error(local_rotations(short_matrix(3), out), ErrorCode::kInvalidArgument, "values", "short matrix");
  expect_error(joint_rotation(m, 2, 0), ErrorCode::kInvalidArgument, "joint 2", "joint out of range");
  expect_error(joint_rotation(m, 1, 3), ErrorCode::kInvalidArgument, "frame 3", "frame out of range");
  expect_error(joint_rotation(bad_channels(3), 1, 0), ErrorCode::kInvalidArgument, "channels",
               "bad channels");
  ASSERT_TRUE(local_rotations(m, out).has_value());
  ASSERT_EQ(out.size(), 6U);
  auto q = joint_rotation(m, 1, 2);  // 20 degrees about Z
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR(q->z, std::sin(10.0 * std::numbers::pi / 180.0), 1e-15);
  EXPECT_NEAR(out[5].z, q->z, 1e-15);
}

// No indices to check, but an axis outside 0..2 must not index outside the matrix: it is z.
TEST(ApiArguments, AxisRotationOfAnyAxis) {
  const Mat3 z = axis_rotation_matrix(2, 30.0);
  for (const int axis : {-7, -1, 3, 99}) {
    const Mat3 m = axis_rotation_matrix(axis, 30.0);
    for (std::size_t i = 0; i < 9; ++i) EXPECT_EQ(m.m[i], z.m[i]) << "axis " << axis;
    EXPECT_EQ(axis_rotation(axis, 30.0).z, axis_rotation(2, 30.0).z) << "axis " << axis;
  }
}

TEST(ApiArguments, PaperError) {
  const Motion a = two_joint_motion(5);
  expect_error(paper_error(a, two_joint_motion(4)), ErrorCode::kMismatch, "reconstructed", "fewer frames");
  Motion narrow = two_joint_motion(5);
  narrow.skeleton.joints[1].channels.pop_back();
  narrow.values.resize(5 * 8);
  expect_error(paper_error(a, narrow), ErrorCode::kMismatch, "channels", "fewer channels");
  expect_error(paper_error(Motion{}, Motion{}), ErrorCode::kInvalidArgument, "original has no frames",
               "empty");
  expect_error(paper_error(short_matrix(5), a), ErrorCode::kInvalidArgument, "original", "short original");
  expect_error(paper_error(a, short_matrix(5)), ErrorCode::kInvalidArgument, "reconstructed",
               "short rebuilt");
  Motion b = a;
  b.values[0] += 3.0;  // frame 0, root x: E = 9 / 5
  auto e = paper_error(a, b);
  ASSERT_TRUE(e.has_value());
  EXPECT_DOUBLE_EQ(*e, 9.0 / 5.0);
}

TEST(ApiArguments, FeatureError) {
  const Motion a = two_joint_motion(5);
  FeatureMatrix fm = features_of(a);
  expect_error(feature_error(a, two_joint_motion(6), fm), ErrorCode::kMismatch, "reconstructed",
               "more frames");
  expect_error(feature_error(Motion{}, Motion{}, fm), ErrorCode::kInvalidArgument, "no frames", "empty");
  FeatureMatrix wide = fm;
  wide.columns.push_back({.joint = 1, .channel = ChannelType::kXrotation, .motion_column = 9});
  expect_error(feature_error(a, a, wide), ErrorCode::kInvalidArgument, "motion_column",
               "column past the frame");
  Motion b = a;
  b.values[6] += 2.0;  // frame 0, child Z rotation (a feature); root x is not one
  b.values[9] += 5.0;  // frame 1, root x
  auto e = feature_error(a, b, fm);
  ASSERT_TRUE(e.has_value());
  EXPECT_DOUBLE_EQ(*e, 4.0 / 5.0);
}

TEST(ApiArguments, CheckKeys) {
  for (const BadKeys& bad : bad_keys_of_five()) {
    expect_error(check_keys(bad.keys, 5, "keys"), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  expect_error(check_keys(Keys{0, 5}, 5, "file_keys"), ErrorCode::kInvalidArgument, "file_keys", "named");
  EXPECT_TRUE(check_keys(Keys{0, 2, 4}, 5).has_value());
  EXPECT_TRUE(check_keys(Keys{0}, 1).has_value());
}

TEST(ApiArguments, Reconstruct) {
  const Motion m = two_joint_motion(5);
  for (const BadKeys& bad : bad_keys_of_five()) {
    expect_error(reconstruct(m, bad.keys), ErrorCode::kInvalidArgument, bad.word, bad.what);
    expect_error(reconstruct(m, bad.keys, {.interpolation = Interpolation::kCubic, .unwrap_angles = false}),
                 ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  expect_error(reconstruct(Motion{}, Keys{0}), ErrorCode::kInvalidArgument, "no frames", "empty motion");
  expect_error(reconstruct(short_matrix(5), Keys{0, 4}), ErrorCode::kInvalidArgument, "values",
               "short matrix");
  expect_error(reconstruct(bad_channels(5), Keys{0, 4},
                           {.interpolation = Interpolation::kSlerp, .unwrap_angles = false}),
               ErrorCode::kInvalidArgument, "channels", "bad channels");
  auto r = reconstruct(m, Keys{0, 4});
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(r->frame(2)[0], 2.0);   // root x, linear between 0 and 4
  EXPECT_DOUBLE_EQ(r->frame(3)[6], 30.0);  // child Z, linear
}

TEST(ApiArguments, SliceFrames) {
  const Motion m = two_joint_motion(5);
  expect_error(slice_frames(m, 3, 3), ErrorCode::kInvalidArgument, "first + count", "past the end");
  expect_error(slice_frames(m, 6, 0), ErrorCode::kInvalidArgument, "first + count", "first past the end");
  expect_error(slice_frames(m, 1, static_cast<std::size_t>(-1)), ErrorCode::kInvalidArgument, "first + count",
               "count that wraps");
  expect_error(slice_frames(short_matrix(5), 0, 1), ErrorCode::kInvalidArgument, "values", "short matrix");
  auto s = slice_frames(m, 2, 3);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->frames, 3U);
  EXPECT_DOUBLE_EQ(s->frame(0)[0], 2.0);
}

TEST(ApiArguments, Tangents) {
  const Motion m = two_joint_motion(5);
  const Joint& child = m.skeleton.joints[1];
  expect_error(rotation_tangent(m, child, 5), ErrorCode::kInvalidArgument, "frame 5", "frame out of range");
  expect_error(rotation_tangent(Motion{}, child, 0), ErrorCode::kInvalidArgument, "frame 0", "empty motion");
  Joint stranger = child;
  stranger.first_channel = 8;
  expect_error(rotation_tangent(m, stranger, 1), ErrorCode::kInvalidArgument, "channels",
               "joint past the frame");
  expect_error(channel_tangent(m, 9, 1), ErrorCode::kInvalidArgument, "column 9", "column out of range");
  expect_error(channel_tangent(m, 0, 7), ErrorCode::kInvalidArgument, "frame 7", "frame out of range");
  expect_error(channel_tangent(short_matrix(5), 0, 1), ErrorCode::kInvalidArgument, "values", "short matrix");
  auto d = channel_tangent(m, 6, 2);
  ASSERT_TRUE(d.has_value());
  EXPECT_DOUBLE_EQ(*d, 10.0);  // (30 - 10) / 2
  auto q = rotation_tangent(m, child, 0);
  ASSERT_TRUE(q.has_value());
  EXPECT_GT(q->z, 0.0);
}

TEST(ApiArguments, ExtractFeatures) {
  const Motion m = two_joint_motion(4);
  expect_error(extract_features(m, Keys{0, 4}), ErrorCode::kInvalidArgument, "frames[1] = 4",
               "frame past the end");
  expect_error(extract_features(short_matrix(4), Keys{0}), ErrorCode::kInvalidArgument, "values",
               "short matrix");
  expect_error(extract_features(bad_channels(4), Keys{0}), ErrorCode::kInvalidArgument, "channels",
               "bad channels");
  auto fm = extract_features(m, Keys{3, 1});
  ASSERT_TRUE(fm.has_value());
  EXPECT_EQ(fm->rows, 2U);
  EXPECT_EQ(fm->dims, 6U);  // the root's rotations and the child's; the root translation dropped
  EXPECT_DOUBLE_EQ(fm->row(0)[3], 30.0);
}

TEST(ApiArguments, CheckFeatures) {
  const Motion m = two_joint_motion(4);
  expect_error(check_features(short_features(m)), ErrorCode::kInvalidArgument, "features: values", "short");
  EXPECT_TRUE(check_features(features_of(m)).has_value());
}

TEST(ApiArguments, CosineSimilarity) {
  const std::vector<double> a = {1.0, 0.0, 0.0};
  const std::vector<double> b = {1.0, 1.0};
  expect_error(cosine_similarity(a, b), ErrorCode::kMismatch, "different sizes", "sizes differ");
  expect_error(cosine_similarity(std::span<const double>{}, a), ErrorCode::kMismatch, "a has 0", "empty a");
  auto c = cosine_similarity(a, std::vector<double>{0.0, 2.0, 0.0});
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(*c, 0.0);
}

TEST(ApiArguments, SimilarityToCurrentKey) {
  const Motion m = two_joint_motion(5);
  const FeatureMatrix fm = features_of(m);
  expect_error(similarity_to_current_key(fm, Keys{}), ErrorCode::kInvalidArgument, "key_rows", "no keys");
  expect_error(similarity_to_current_key(fm, Keys{1, 4}), ErrorCode::kInvalidArgument, "key_rows",
               "without row 0");
  expect_error(similarity_to_current_key(fm, Keys{0, 7}), ErrorCode::kInvalidArgument, "key_rows[1] = 7",
               "row out of range");
  expect_error(similarity_to_current_key(fm, Keys{0, 3, 3}), ErrorCode::kInvalidArgument, "sorted and unique",
               "duplicate");
  expect_error(similarity_to_current_key(short_features(m), Keys{0}), ErrorCode::kInvalidArgument, "features",
               "short features");
  auto s = similarity_to_current_key(fm, Keys{0, 4});
  ASSERT_TRUE(s.has_value());
  ASSERT_EQ(s->size(), 5U);
  EXPECT_EQ((*s)[0], 1.0);
  EXPECT_EQ((*s)[1], 0.0);  // row 0 is the zero vector: no common direction with row 1
}

// Every selector of the table, and the ones that take a key count directly, refuse key counts of
// 0, 1 and more than the frames, features whose matrix is short and motions that are malformed.
TEST(ApiArguments, SelectorsOnFeatures) {
  const Motion m = two_joint_motion(6);
  const FeatureMatrix fm = features_of(m);
  const FeatureMatrix bad = short_features(m);
  for (const std::size_t k : {std::size_t{0}, std::size_t{1}, std::size_t{7}}) {
    expect_error(select_cosine_count(fm, k), ErrorCode::kInvalidArgument, "key count", "cosine count");
    expect_error(select_uniform(fm.rows, k), ErrorCode::kInvalidArgument, "key count", "uniform");
    expect_error(select_curve(fm, k), ErrorCode::kInvalidArgument, "key count", "curve");
    expect_error(select_kmeans(fm, {.key_count = k, .seed = 1, .max_iterations = 10}),
                 ErrorCode::kInvalidArgument, "key count", "kmeans");
    expect_error(select_saliency(fm, k), ErrorCode::kInvalidArgument, "key count", "saliency");
    expect_error(select_afsa(fm, k), ErrorCode::kInvalidArgument, "key count", "afsa");
    expect_error(select_tsne(fm, k), ErrorCode::kInvalidArgument, "key count", "tsne");
  }
  expect_error(select_cosine(bad), ErrorCode::kInvalidArgument, "features", "cosine");
  expect_error(select_cosine_count(bad, 3), ErrorCode::kInvalidArgument, "features", "cosine count");
  expect_error(select_curve(bad, 3), ErrorCode::kInvalidArgument, "features", "curve");
  expect_error(select_kmeans(bad, {.key_count = 3, .seed = 1, .max_iterations = 10}),
               ErrorCode::kInvalidArgument, "features", "kmeans");
  expect_error(select_saliency(bad, 3), ErrorCode::kInvalidArgument, "features", "saliency");
  expect_error(select_afsa(bad, 3), ErrorCode::kInvalidArgument, "features", "afsa");
  expect_error(select_tsne(bad, 3), ErrorCode::kInvalidArgument, "features", "tsne");
  expect_error(select_cosine(FeatureMatrix{}), ErrorCode::kInvalidArgument, "at least 2 frames", "no rows");
  auto curve = select_curve(fm, 3);
  ASSERT_TRUE(curve.has_value());
  EXPECT_EQ(curve->keys.size(), 3U);
  EXPECT_EQ(curve->keys.front(), 0U);
  EXPECT_EQ(curve->keys.back(), 5U);
}

TEST(ApiArguments, SelectorsOnMotions) {
  const Motion m = two_joint_motion(6);
  const Motion bad = short_matrix(6);
  for (const std::size_t k : {std::size_t{0}, std::size_t{1}, std::size_t{7}}) {
    expect_error(select_greedy(m, k), ErrorCode::kInvalidArgument, "key count", "greedy");
    expect_error(select_optimal(m, k), ErrorCode::kInvalidArgument, "key count", "optimal");
    expect_error(select_optimal_position(m, k), ErrorCode::kInvalidArgument, "key count", "optimal position");
    expect_error(select_qpso(m, k), ErrorCode::kInvalidArgument, "key count", "qpso");
  }
  expect_error(select_greedy(bad, 3), ErrorCode::kInvalidArgument, "motion: values", "greedy");
  expect_error(select_optimal(bad, 3), ErrorCode::kInvalidArgument, "motion: values", "optimal");
  expect_error(select_optimal_position(bad, 3), ErrorCode::kInvalidArgument, "motion: values",
               "optimal position");
  expect_error(select_qpso(bad, 3), ErrorCode::kInvalidArgument, "motion: values", "qpso");
  expect_error(select_greedy(Motion{}, 2), ErrorCode::kInvalidArgument, "at least 2 frames", "empty motion");
  auto opt = select_optimal(m, 2);  // root x and child Z are linear in f: two keys rebuild exactly
  ASSERT_TRUE(opt.has_value());
  EXPECT_EQ(opt->keys, (Keys{0, 5}));
}

TEST(ApiArguments, SelectKeys) {
  const Motion m = two_joint_motion(6);
  const FeatureMatrix fm = features_of(m);
  const Motion shorter = two_joint_motion(5);
  expect_error(select_keys("uniform", SelectorInput(shorter, fm), 3), ErrorCode::kMismatch, "",
               "rows vs frames");
  for (const SelectorInfo& s : selectors()) {
    expect_error(select_keys(s.name, SelectorInput(m, fm), 1), ErrorCode::kInvalidArgument, "key count",
                 std::string(s.name).c_str());
    expect_error(select_keys(s.name, SelectorInput(m, fm), 9), ErrorCode::kInvalidArgument, "key count",
                 std::string(s.name).c_str());
  }
  auto u = select_keys("uniform", SelectorInput(m, fm), 2);
  ASSERT_TRUE(u.has_value());
  EXPECT_EQ(u->keys, (Keys{0, 5}));
}

TEST(ApiArguments, RdpSplitOrder) {
  const std::vector<double> points = {0, 0, 1, 1, 2, 0, 3, 1};  // 4 rows x 2 dims
  expect_error(rdp_split_order(points, 4, 3, 3), ErrorCode::kInvalidArgument, "points holds 8", "wrong size");
  expect_error(rdp_split_order(points, 8, 1, 9), ErrorCode::kInvalidArgument, "key count", "too many keys");
  expect_error(rdp_split_order(points, 4, 2, 1), ErrorCode::kInvalidArgument, "key count", "one key");
  expect_error(rdp_split_order(std::span<const double>{}, 0, 2, 2), ErrorCode::kInvalidArgument, "at least 2",
               "no rows");
  expect_error(rdp_split_order(points, static_cast<std::size_t>(1) << 62, 4, 2), ErrorCode::kInvalidArgument,
               "too large", "rows x dims wraps");
  auto keys = rdp_split_order(points, 4, 2, 4);
  ASSERT_TRUE(keys.has_value());
  EXPECT_EQ(*keys, (Keys{0, 1, 2, 3}));
}

TEST(ApiArguments, TsneEmbed) {
  const std::vector<double> points = {0, 0, 1, 1, 2, 0, 3, 1, 4, 0, 5, 1};  // 6 rows x 2 dims
  expect_error(tsne_embed(points, 6, 3), ErrorCode::kInvalidArgument, "points holds 12", "wrong size");
  expect_error(tsne_embed(points, 1, 12), ErrorCode::kInvalidArgument, "at least 2 points", "one row");
  expect_error(tsne_embed(points, static_cast<std::size_t>(1) << 62, 4), ErrorCode::kInvalidArgument,
               "points holds", "rows x dims wraps");
  TsneOptions few;
  few.iterations = 20;
  auto e = tsne_embed(points, 6, 2, few);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->xy.size(), 12U);
}

TEST(ApiArguments, PositionErrorAndObjective) {
  const Motion m = two_joint_motion(5);
  expect_error(position_error(m, two_joint_motion(4)), ErrorCode::kMismatch, "length", "fewer frames");
  expect_error(position_error(m, short_matrix(5)), ErrorCode::kInvalidArgument, "reconstructed: values",
               "short");
  expect_error(position_error(bad_channels(5), m), ErrorCode::kInvalidArgument, "original", "bad channels");
  expect_error(position_error(Motion{}, Motion{}), ErrorCode::kInvalidArgument, "no frames", "empty");
  for (const BadKeys& bad : bad_keys_of_five()) {
    expect_error(position_objective(m, bad.keys), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  expect_error(position_objective(Motion{}, Keys{0}), ErrorCode::kInvalidArgument, "no frames",
               "empty motion");
  expect_error(position_objective(short_matrix(5), Keys{0, 4}), ErrorCode::kInvalidArgument, "values",
               "short");
  Motion moved = m;
  moved.values[2 * 9] += 1.0;  // frame 2, root x: both joints 1 unit off
  auto e = position_error(m, moved, {.unit_cm = 1.0, .angles = false});
  ASSERT_TRUE(e.has_value());
  EXPECT_DOUBLE_EQ(e->max_cm, 1.0);
  auto objective = position_objective(m, Keys{0, 4});  // linear motion: linear keys rebuild it
  ASSERT_TRUE(objective.has_value());
  EXPECT_NEAR(*objective, 0.0, 1e-9);
}

TEST(ApiArguments, GltfBytes) {
  const Motion m = two_joint_motion(5);
  const ReconstructOptions slerp{.interpolation = Interpolation::kSlerp, .unwrap_angles = false};
  const GltfOptions options;
  for (const Keys& keys :
       {Keys{}, Keys{0, 3, 2, 4}, Keys{0, 2, 2, 4}, Keys{0, 2, 9}, Keys{1, 4}, Keys{0, 3}}) {
    expect_error(gltf_bytes(m, keys, slerp, options, GltfContainer::kGlb), ErrorCode::kInvalidArgument,
                 "keys", "bad keys");
  }
  expect_error(gltf_bytes(short_matrix(5), Keys{0, 4}, slerp, options, GltfContainer::kGlb),
               ErrorCode::kInvalidArgument, "values", "short matrix");
  auto glb = gltf_bytes(m, Keys{0, 4}, slerp, options, GltfContainer::kGlb);
  ASSERT_TRUE(glb.has_value());
  EXPECT_EQ(glb->substr(0, 4), "glTF");
}

// A joint whose parent is itself: the rest pose and forward kinematics would read a position
// not yet made (or past the joints, for a parent past the last).
Motion bad_parent(std::size_t frames) {
  Motion m = two_joint_motion(frames);
  m.skeleton.joints[1].parent = 5;
  return m;
}

// The three malformed motions every function that takes a motion refuses, with what it names.
struct BadMotion {
  Motion motion;
  const char* word;
  const char* what;
};
std::vector<BadMotion> bad_motions(std::size_t frames) {
  return {{short_matrix(frames), "motion: values", "short matrix"},
          {bad_channels(frames), "channels", "channels past the frame"},
          {bad_parent(frames), "parent", "bad parent"}};
}

TEST(ApiArguments, PoseTrack) {
  for (const BadMotion& bad : bad_motions(3)) {
    expect_error(pose_track(bad.motion), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  auto t = pose_track(two_joint_motion(3));
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->frames, 3U);
  EXPECT_EQ(t->points_per_frame, 3U);        // two joints and the End Site
  EXPECT_DOUBLE_EQ(t->frame(2)[0].x, 2.0);   // root of frame 2
  EXPECT_DOUBLE_EQ(t->frame(0)[2].y, 15.0);  // the End Site above the child
}

TEST(ApiArguments, MotionFacingAndResolveUp) {
  for (const BadMotion& bad : bad_motions(3)) {
    expect_error(motion_facing(bad.motion, UpAxis{}), ErrorCode::kInvalidArgument, bad.word, bad.what);
    expect_error(resolve_up(bad.motion, UpRequest::kY), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  auto f = motion_facing(two_joint_motion(3), UpAxis{});  // no left/right pairs: the rest pose
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->from_motion);
  EXPECT_EQ(f->turns, 0);
  auto up = resolve_up(two_joint_motion(3), UpRequest::kZ);
  ASSERT_TRUE(up.has_value());
  EXPECT_EQ(up->up, (UpAxis{2, 1}));
}

// The two-joint skeleton with arms on the spine, LeftArm along -X from its twin: the figure faces
// -Z (left x up), so it is turned half round to face the camera; the spine branches.
Skeleton armed_skeleton() {
  Skeleton s = two_joint_motion(1).skeleton;
  s.joints.push_back({"LeftArm", 1, {-5.0, 0.0, 0.0}, {}, 0, {}});
  s.joints.push_back({"RightArm", 1, {5.0, 0.0, 0.0}, {}, 0, {}});
  return s;
}

// The malformed skeletons every function on a skeleton alone refuses, with what it names: a
// joint its own parent (the side walk up the parents would never end), parents past the joints,
// after the child or below -1, channels past the frame, no joints at all.
struct BadSkeleton {
  Skeleton skeleton;
  const char* word;
  const char* what;
};
std::vector<BadSkeleton> bad_skeletons() {
  std::vector<BadSkeleton> out;
  const auto with_parent = [](std::size_t joint, int parent) {
    Skeleton s = armed_skeleton();
    s.joints[joint].parent = parent;
    return s;
  };
  out.push_back({with_parent(1, 1), "skeleton: joint 1 (\"Spine\") has parent 1", "own parent"});
  out.push_back(
      {with_parent(2, 9), "skeleton: joint 2 (\"LeftArm\") has parent 9", "parent past the joints"});
  out.push_back({with_parent(0, 1), "skeleton: joint 0 (\"Hips\") has parent 1", "parent after its child"});
  out.push_back({with_parent(3, -2), "skeleton: joint 3 (\"RightArm\") has parent -2", "parent below -1"});
  out.push_back(
      {bad_channels(1).skeleton, "skeleton: joint 1 (\"Spine\") has channels", "channels past the frame"});
  out.push_back({Skeleton{}, "skeleton: has no joints", "no joints"});
  return out;
}

TEST(ApiArguments, SkeletonAloneFunctions) {
  for (const BadSkeleton& bad : bad_skeletons()) {
    expect_error(detect_up_axis(bad.skeleton), ErrorCode::kInvalidArgument, bad.word, bad.what);
    expect_error(facing_turns(bad.skeleton, UpAxis{}), ErrorCode::kInvalidArgument, bad.word, bad.what);
    for (const UpRequest request : {UpRequest::kAuto, UpRequest::kY, UpRequest::kZ}) {
      expect_error(resolve_up(bad.skeleton, request), ErrorCode::kInvalidArgument, bad.word, bad.what);
    }
    expect_error(skeleton_bones(bad.skeleton), ErrorCode::kInvalidArgument, bad.word, bad.what);
    expect_error(centring_joint(bad.skeleton), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  const Skeleton s = armed_skeleton();
  auto up = detect_up_axis(s);  // 15 units tall along Y, the Spine's End Site on top
  ASSERT_TRUE(up.has_value());
  EXPECT_EQ(up->up, (UpAxis{1, 1})) << up->reason;
  EXPECT_TRUE(up->warning.empty()) << up->warning;
  auto turns = facing_turns(s, UpAxis{});
  ASSERT_TRUE(turns.has_value());
  EXPECT_EQ(*turns, 2);
  auto z = resolve_up(s, UpRequest::kZ);
  ASSERT_TRUE(z.has_value());
  EXPECT_EQ(z->up, (UpAxis{2, 1, 2}));  // still faces away once Z is turned to the drawn Y
  auto bones = skeleton_bones(s);
  ASSERT_TRUE(bones.has_value());
  const std::vector<Bone> expected = {{0, 1, BodySide::kCentre},
                                      {1, 2, BodySide::kLeft},
                                      {1, 3, BodySide::kRight},
                                      {1, 4, BodySide::kCentre}};
  ASSERT_EQ(bones->size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ((*bones)[i].from, expected[i].from) << i;
    EXPECT_EQ((*bones)[i].to, expected[i].to) << i;
    EXPECT_EQ((*bones)[i].side, expected[i].side) << i;
  }
  auto root = centring_joint(s);  // the spine: two arms and an End Site
  ASSERT_TRUE(root.has_value());
  EXPECT_EQ(*root, 1U);
}

TEST(ApiArguments, FigureHeight) {
  for (const BadMotion& bad : bad_motions(3)) {
    expect_error(figure_height(bad.motion), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  auto h = figure_height(two_joint_motion(3));  // no head: the rest pose's extent along +Y
  ASSERT_TRUE(h.has_value());
  EXPECT_DOUBLE_EQ(h->units, 15.0);
  EXPECT_TRUE(h->from_rest);
}

TEST(ApiArguments, DetectUnit) {
  UnitHints user_unit;
  user_unit.user_cm_per_unit = 2.0;
  for (const BadMotion& bad : bad_motions(3)) {
    expect_error(detect_unit(bad.motion), ErrorCode::kInvalidArgument, bad.word, bad.what);
    expect_error(detect_unit(bad.motion, user_unit), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  auto u = detect_unit(two_joint_motion(3), user_unit);
  ASSERT_TRUE(u.has_value());
  EXPECT_EQ(u->source, UnitSource::kUser);
  EXPECT_DOUBLE_EQ(u->rest_height_cm, 30.0);  // 15 units at 2 cm
}

TEST(ApiArguments, DetectLeadingSyntheticFrames) {
  for (const BadMotion& bad : bad_motions(5)) {
    expect_error(detect_leading_synthetic_frames(bad.motion), ErrorCode::kInvalidArgument, bad.word,
                 bad.what);
    expect_error(first_analysed_frame(bad.motion, true), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  const Motion m = two_joint_motion(5);  // frame 0 is all zero (a bind pose), frame 1 moves on
  auto s = detect_leading_synthetic_frames(m);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(*s, (std::vector<SyntheticFrame>{{0, SyntheticFrameKind::kAllZero}}));
  auto first = first_analysed_frame(m, false);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, 1U);
}

TEST(ApiArguments, DetectTpose) {
  for (const BadMotion& bad : bad_motions(5)) {
    expect_error(detect_tpose(bad.motion), ErrorCode::kInvalidArgument, bad.word, bad.what);
  }
  auto t = detect_tpose(two_joint_motion(5));  // frame 0 is all zero, not a t-pose
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(*t, std::nullopt);
}

TEST(ApiArguments, FormatAndWriteBvh) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("keypose_api_arguments_" + std::to_string(::getpid()) + ".bvh");
  for (const BadMotion& bad : bad_motions(3)) {
    expect_error(format_bvh(bad.motion), ErrorCode::kInvalidArgument, bad.word, bad.what);
    expect_error(write_bvh(bad.motion, path), ErrorCode::kInvalidArgument, bad.word, bad.what);
    EXPECT_FALSE(std::filesystem::exists(path)) << bad.what << ": written";
  }
  auto text = format_bvh(two_joint_motion(2), {.decimals = 1});
  ASSERT_TRUE(text.has_value());
  EXPECT_NE(text->find("Frames: 2\n"), std::string::npos);
  EXPECT_NE(text->find("1.0 0.0 0.0 0.0 0.0 0.0 10.0 0.0 0.0\n"), std::string::npos);  // frame 1
}

TEST(ApiArguments, LinePlotSvg) {
  LinePlot plot;
  plot.x = {0.0, 1.0, 2.0};
  plot.y = {1.0, 2.0};
  expect_error(line_plot_svg(plot), ErrorCode::kMismatch, "plot.y holds 2", "short y");
  plot.y.push_back(3.0);
  plot.more.push_back({.name = "more", .y = {1.0, 2.0, 3.0, 4.0}, .colour = ""});
  expect_error(line_plot_svg(plot), ErrorCode::kMismatch, "plot.more[0].y holds 4", "long more");
  plot.more[0].y.pop_back();
  auto svg = line_plot_svg(plot);
  ASSERT_TRUE(svg.has_value());
  EXPECT_NE(svg->find("data-series=\"more\""), std::string::npos);
}

TEST(ApiArguments, SimilarityPlotSvg) {
  const std::vector<double> sim = {1.0, 0.9, 0.8};
  expect_error(similarity_plot_svg(sim, Keys{0, 1}, Keys{0}, std::nullopt), ErrorCode::kMismatch,
               "file_frames", "fewer frames");
  expect_error(similarity_plot_svg(sim, Keys{5, 6, 7}, Keys{0, 3}, 0.95), ErrorCode::kInvalidArgument,
               "key_rows[1] = 3", "key row out of range");
  auto svg = similarity_plot_svg(sim, Keys{5, 6, 7}, Keys{0, 2}, 0.95);
  ASSERT_TRUE(svg.has_value());
  EXPECT_NE(svg->find("alpha = 0.95"), std::string::npos);
}

TEST(ApiArguments, PositionErrorPlotSvg) {
  const std::vector<double> mean = {0.0, 1.0, 0.0};
  const std::vector<double> max = {0.0, 2.0, 0.0};
  expect_error(position_error_plot_svg(mean, std::vector<double>{0.0, 2.0}, Keys{5, 6, 7}, Keys{0, 2}),
               ErrorCode::kMismatch, "frame_max_cm", "short max");
  expect_error(position_error_plot_svg(mean, max, Keys{5, 6, 7, 8}, Keys{0, 2}), ErrorCode::kMismatch,
               "file_frames", "long file_frames");
  expect_error(position_error_plot_svg(mean, max, Keys{5, 6, 7}, Keys{0, 9}), ErrorCode::kInvalidArgument,
               "key_rows[1] = 9", "key row out of range");
  auto svg = position_error_plot_svg(mean, max, Keys{5, 6, 7}, Keys{0, 2});
  ASSERT_TRUE(svg.has_value());
  EXPECT_NE(svg->find("data-series=\"max over joints\""), std::string::npos);
}

}  // namespace
}  // namespace keypose
