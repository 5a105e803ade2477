// Forward kinematics against an independent implementation: assimp's BVH importer (Debian's
// libassimp-dev), used only here, as a test oracle. assimp turns each joint's channels into one
// animation key per frame (position keys from the position channels, or the OFFSET when there
// are none; a rotation key built from the rotation channels in listed order), so the world
// transform of a node at frame f is parent_world * T(position key f) * R(rotation key f). We
// evaluate that here in double from assimp's keys and compare with keypose::world_positions.
//
// Tolerance: assimp stores keys in float (ai_real = float in the Debian build): each key value
// has a relative error up to 2^-24 ~ 6e-8, rotations are built in float (angles in radians,
// matrix, then quaternion), so a joint k bones from the root inherits ~k float roundings of
// the rotation times the distance to the root. The test asserts
//   |ours - assimp| <= 1e-5 * (1 + extent)   per coordinate,
// extent = the largest |coordinate| of that frame's joints (skeleton units; CMU files have
// extents of a few hundred units). That is ~100x the float epsilon scaled by the chain reach,
// and far below any real kinematics error (a swapped order or a wrong offset gives errors of
// the order of a bone length, 1..50 units). The measured maxima are printed per file.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/kinematics.h"
#include "test_support.h"

#ifdef KEYPOSE_HAVE_ASSIMP
#include <assimp/anim.h>
#include <assimp/cimport.h>
#include <assimp/scene.h>
#endif

namespace keypose {
namespace {

#ifdef KEYPOSE_HAVE_ASSIMP

// Row-major 4x4 (double), acting on column vectors like aiMatrix4x4.
struct M4 {
  double a[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
};

M4 mul(const M4& x, const M4& y) {
  M4 r;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = 0.0;
      for (int k = 0; k < 4; ++k) s += x.a[i][k] * y.a[k][j];
      r.a[i][j] = s;
    }
  }
  return r;
}

M4 from_ai(const aiMatrix4x4& m) {
  M4 r;
  for (unsigned i = 0; i < 4; ++i) {
    for (unsigned j = 0; j < 4; ++j) r.a[i][j] = static_cast<double>(m[i][j]);  // row i, column j
  }
  return r;
}

// T(t) * R(q), from assimp's float key values, in double.
M4 local_from_keys(const aiVector3D& t, const aiQuaternion& q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  M4 r;
  r.a[0][0] = 1 - 2 * (y * y + z * z);
  r.a[0][1] = 2 * (x * y - w * z);
  r.a[0][2] = 2 * (x * z + w * y);
  r.a[1][0] = 2 * (x * y + w * z);
  r.a[1][1] = 1 - 2 * (x * x + z * z);
  r.a[1][2] = 2 * (y * z - w * x);
  r.a[2][0] = 2 * (x * z - w * y);
  r.a[2][1] = 2 * (y * z + w * x);
  r.a[2][2] = 1 - 2 * (x * x + y * y);
  r.a[0][3] = t.x;
  r.a[1][3] = t.y;
  r.a[2][3] = t.z;
  return r;
}

struct OracleFrame {
  std::map<std::string, Vec3> joints;              // by node name
  std::map<std::string, std::vector<Vec3>> sites;  // end-site nodes, by parent joint name
};

class AssimpOracle {
 public:
  explicit AssimpOracle(const std::filesystem::path& path) : scene_(aiImportFile(path.string().c_str(), 0)) {
    if (scene_ == nullptr) return;
    if (scene_->mNumAnimations > 0) {
      const aiAnimation* anim = scene_->mAnimations[0];
      for (unsigned i = 0; i < anim->mNumChannels; ++i) {
        channels_[anim->mChannels[i]->mNodeName.C_Str()] = anim->mChannels[i];
      }
    }
  }
  ~AssimpOracle() {
    if (scene_ != nullptr) aiReleaseImport(scene_);
  }
  AssimpOracle(const AssimpOracle&) = delete;
  AssimpOracle& operator=(const AssimpOracle&) = delete;

  [[nodiscard]] bool ok() const { return scene_ != nullptr && scene_->mRootNode != nullptr; }
  [[nodiscard]] std::size_t channel_count() const { return channels_.size(); }
  [[nodiscard]] unsigned key_count() const {
    return channels_.empty() ? 0 : channels_.begin()->second->mNumRotationKeys;
  }

  OracleFrame evaluate(unsigned frame) const {
    OracleFrame out;
    walk(scene_->mRootNode, M4{}, frame, nullptr, out);
    return out;
  }

 private:
  void walk(const aiNode* node, const M4& parent, unsigned frame, const aiNode* parent_joint,
            OracleFrame& out) const {
    const std::string name = node->mName.C_Str();
    M4 local = from_ai(node->mTransformation);
    const auto it = channels_.find(name);
    const bool animated = it != channels_.end();
    if (animated) {
      const aiNodeAnim* ch = it->second;
      const unsigned pk = std::min(frame, ch->mNumPositionKeys - 1);
      const unsigned rk = std::min(frame, ch->mNumRotationKeys - 1);
      local = local_from_keys(ch->mPositionKeys[pk].mValue, ch->mRotationKeys[rk].mValue);
    }
    const M4 world = mul(parent, local);
    const Vec3 p{world.a[0][3], world.a[1][3], world.a[2][3]};
    if (animated) {
      out.joints[name] = p;
    } else if (parent_joint != nullptr && node->mNumChildren == 0) {
      out.sites[parent_joint->mName.C_Str()].push_back(p);  // an End Site node
    }
    for (unsigned i = 0; i < node->mNumChildren; ++i) {
      walk(node->mChildren[i], world, frame, animated ? node : parent_joint, out);
    }
  }

  const aiScene* scene_;
  std::map<std::string, const aiNodeAnim*> channels_;
};

void compare_file(const std::filesystem::path& data, const std::string& rel) {
  SCOPED_TRACE(rel);
  const auto path = data / rel;
  auto motion = read_bvh(path);
  ASSERT_TRUE(motion.has_value()) << motion.error().message;
  AssimpOracle oracle(path);
  ASSERT_TRUE(oracle.ok()) << "assimp could not import " << rel << ": " << aiGetErrorString();
  const Skeleton& sk = motion->skeleton;
  ASSERT_EQ(oracle.channel_count(), sk.joints.size());
  ASSERT_EQ(oracle.key_count(), motion->frames);

  const auto flat = world_positions(*motion).value();
  const std::size_t np = fk_point_count(sk);
  const std::size_t n = motion->frames;
  const std::vector<std::size_t> frames = {0, 1, n / 3, n / 2, (2 * n) / 3, n - 1};
  double worst = 0.0;
  double worst_extent = 0.0;
  std::size_t compared = 0;
  for (const std::size_t f : frames) {
    const OracleFrame ref = oracle.evaluate(static_cast<unsigned>(f));
    double extent = 0.0;
    for (std::size_t j = 0; j < np; ++j) {
      const Vec3& p = flat[f * np + j];
      extent = std::max({extent, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    }
    const double tol = 1e-5 * (1.0 + extent);
    auto check = [&](const Vec3& ours, const Vec3& theirs, const std::string& what) {
      const double e =
          std::max({std::abs(ours.x - theirs.x), std::abs(ours.y - theirs.y), std::abs(ours.z - theirs.z)});
      worst = std::max(worst, e);
      worst_extent = std::max(worst_extent, extent);
      ++compared;
      EXPECT_LE(e, tol) << what << " frame " << f << ": ours (" << ours.x << ", " << ours.y << ", " << ours.z
                        << ") assimp (" << theirs.x << ", " << theirs.y << ", " << theirs.z << ")";
    };
    std::size_t site = sk.joints.size();
    for (std::size_t j = 0; j < sk.joints.size(); ++j) {
      const Joint& joint = sk.joints[j];
      const auto it = ref.joints.find(joint.name);
      ASSERT_NE(it, ref.joints.end()) << "assimp has no node " << joint.name;
      check(flat[f * np + j], it->second, joint.name);
      const auto st = ref.sites.find(joint.name);
      const std::size_t want_sites = joint.end_sites.size();
      const std::size_t have_sites = st == ref.sites.end() ? 0 : st->second.size();
      ASSERT_EQ(have_sites, want_sites) << "end sites of " << joint.name;
      for (std::size_t e = 0; e < want_sites; ++e) {
        check(flat[f * np + site + e], st->second[e], joint.name + " End Site");
      }
      site += want_sites;
    }
  }
  EXPECT_EQ(compared, frames.size() * np);
  std::printf("[ oracle   ] %s: %zu points, max |ours - assimp| = %.3g units (frame extent <= %.4g)\n",
              rel.c_str(), compared, worst, worst_extent);
}

TEST(KinematicsOracle, Cmu02_01) {
  KEYPOSE_REQUIRE_DATA(data);
  compare_file(data, "cmu/02_01.bvh");
}
TEST(KinematicsOracle, XzyOrder) {
  KEYPOSE_REQUIRE_DATA(data);
  compare_file(data, "other/bvh_test1.bvh");
}
TEST(KinematicsOracle, YxzOrder) {
  KEYPOSE_REQUIRE_DATA(data);
  compare_file(data, "other/bvh_test2.bvh");
}
TEST(KinematicsOracle, ZxyOrder) {
  KEYPOSE_REQUIRE_DATA(data);
  compare_file(data, "other/Boxing_Toes.bvh");
}
TEST(KinematicsOracle, RotationChannelsFirst) {
  KEYPOSE_REQUIRE_DATA(data);
  compare_file(data, "other/rotation_first_root.bvh");
}
TEST(KinematicsOracle, DazTwoOrders) {
  KEYPOSE_REQUIRE_DATA(data);
  compare_file(data, "cmu-variants/daz/10_01.bvh");
}
// Every joint has 6 channels; the position values of the non-root joints equal their OFFSETs,
// so "replace" and "add" differ by a whole OFFSET (docs/conventions.md, Position channels).
TEST(KinematicsOracle, PositionChannelsOnEveryJoint) {
  KEYPOSE_REQUIRE_DATA(data);
  compare_file(data, "other/dataset-1_walk_normal_001.bvh");
}

#else

TEST(KinematicsOracle, Skipped) {
  GTEST_SKIP() << "assimp not found at configure time (install libassimp-dev, see "
                  "scripts/setup.sh): the oracle comparison did not run";
}

#endif

}  // namespace
}  // namespace keypose
