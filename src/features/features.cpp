// The paper's feature vector (Li et al., Sec. 2) and cosine similarity (Eq. 1).

#include "keypose/features.h"

#include "core/stage_storage.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

namespace keypose {

namespace {

std::vector<std::string> mixamo_minor(bool optional) {
  std::vector<std::string> out;
  for (const char* side : {"Left", "Right"}) {
    for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"}) {
      if (optional) {
        out.push_back(fmt::format("{}Hand{}4", side, finger));
      } else {
        for (int k = 1; k <= 3; ++k) out.push_back(fmt::format("{}Hand{}{}", side, finger, k));
      }
    }
    if (optional)
      out.push_back(fmt::format("{}Toe_End", side));
    else
      out.push_back(fmt::format("{}ToeBase", side));
  }
  if (optional) out.emplace_back("HeadTop_End");
  return out;
}

std::vector<std::string> rigify_minor(bool optional) {
  std::vector<std::string> out;
  for (const char* side : {"L", "R"}) {
    if (optional) {
      for (int k = 1; k <= 4; ++k) out.push_back(fmt::format("palm.0{}.{}", k, side));
      out.push_back(fmt::format("heel.02.{}", side));
      continue;
    }
    for (const char* finger : {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"})
      for (int k = 1; k <= 3; ++k) out.push_back(fmt::format("{}.0{}.{}", finger, k, side));
    out.push_back(fmt::format("toe.{}", side));
  }
  return out;
}

// The joint whose preset name (preset_joint_name) is `name`.
std::optional<std::size_t> find_preset_joint(const Skeleton& skel, std::string_view name) {
  for (std::size_t j = 0; j < skel.joints.size(); ++j)
    if (preset_joint_name(skel.joints[j].name) == name) return j;
  return std::nullopt;
}

}  // namespace

std::string_view preset_joint_name(std::string_view joint) noexcept {
  constexpr std::string_view kMixamo = "mixamorig:";
  return joint.starts_with(kMixamo) ? joint.substr(kMixamo.size()) : joint;
}

const std::vector<ExclusionPreset>& exclusion_presets() {
  // The paper drops "eight minor joints" of the cgspeed MotionBuilder skeleton. The other presets
  // name the same eight joints in the other namings of the same CMU skeleton (matched by their
  // place in the hierarchy: the two joints below the wrist, the thumb, the toe). The Daz skeleton
  // has no toes but ten finger joints and one eye per side: every finger joint and both eyes are
  // dropped (22 joints, docs/algorithms.md says why).
  static const std::vector<ExclusionPreset> kPresets = {
      {"cgspeed-motionbuilder",
       {"RightFingerBase", "RightHandIndex1", "RThumb", "LeftFingerBase", "LeftHandIndex1", "LThumb",
        "RightToeBase", "LeftToeBase"},
       {}},
      // The 2008 release of the same conversion (Debian's assimp-testmodels 01_01.bvh) names the
      // finger joint below FingerBase LFingers/RFingers instead of Left/RightHandIndex1.
      {"cgspeed-motionbuilder-2008",
       {"RightFingerBase", "RFingers", "RThumb", "LeftFingerBase", "LFingers", "LThumb", "RightToeBase",
        "LeftToeBase"},
       {}},
      {"cgspeed-3dsmax",
       {"rhand", "RFingers", "RThumb", "lhand", "LFingers", "LThumb", "RightToe", "LeftToe"},
       {}},
      {"cmu-asf", {"rhand", "rfingers", "rthumb", "lhand", "lfingers", "lthumb", "rtoes", "ltoes"}, {}},
      {"cgspeed-daz",
       {"rThumb1", "rThumb2", "rIndex1", "rIndex2", "rMid1",   "rMid2",   "rRing1", "rRing2",
        "rPinky1", "rPinky2", "lThumb1", "lThumb2", "lIndex1", "lIndex2", "lMid1",  "lMid2",
        "lRing1",  "lRing2",  "lPinky1", "lPinky2", "leftEye", "rightEye"},
       {}},
      // Mixamo's rig (`mixamorig:` names, matched without the namespace): every finger joint
      // and the toes, as the CMU presets drop fingers and toes. The fourth finger joints and the
      // *_End bones are leaves that some exports keep as bones and others drop.
      {"mixamo", mixamo_minor(false), mixamo_minor(true)},
      // Blender's Rigify metarig (.L/.R names): fingers, palms and toes.
      {"blender-rigify", rigify_minor(false), rigify_minor(true)},
  };
  return kPresets;
}

Result<FeatureMatrix> extract_features(const Motion& motion, std::span<const std::size_t> frames,
                                       const FeatureOptions& options) {
  return detail::extract_features_with(motion, frames, options, nullptr);
}

Result<FeatureMatrix> detail::extract_features_with(const Motion& motion, std::span<const std::size_t> frames,
                                                    const FeatureOptions& options, Workspace* workspace) {
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  for (std::size_t r = 0; r < frames.size(); ++r) {
    if (frames[r] >= motion.frames) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("frames[{}] = {} is out of range: the motion has {} frames", r, frames[r],
                              motion.frames));
    }
  }
  const Skeleton& skel = motion.skeleton;
  FeatureMatrix fm;
  std::vector<bool> drop(skel.joints.size(), false);
  if (!options.exclude_joints.empty()) {
    for (const std::string& name : options.exclude_joints) {
      const auto j = skel.find(name);
      if (!j) {
        return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                    fmt::format("cannot exclude joint \"{}\": the skeleton has no joint of that name", name));
      }
      drop[*j] = true;
    }
    fm.excluded_joints = options.exclude_joints;
  } else {
    const ExclusionPreset* chosen = nullptr;
    for (const ExclusionPreset& p : exclusion_presets()) {
      if (std::all_of(p.joints.begin(), p.joints.end(),
                      [&](const std::string& n) { return find_preset_joint(skel, n).has_value(); })) {
        chosen = &p;
        break;
      }
    }
    if (chosen == nullptr) {
      // Not one of the CMU namings: keep every joint (only the root translation goes) and say so
      // (preset "none"), so that batch runs over other skeletons still work; --exclude refines it.
      fm.preset = "none";
    } else {
      fm.preset = chosen->name;
      // The skeleton's own names (Mixamo's namespace kept), in the preset's order.
      for (const auto* list : {&chosen->joints, &chosen->optional}) {
        for (const std::string& n : *list) {
          const auto j = find_preset_joint(skel, n);
          if (!j) continue;
          drop[*j] = true;
          fm.excluded_joints.push_back(skel.joints[*j].name);
        }
      }
    }
  }

  for (std::size_t j = 0; j < skel.joints.size(); ++j) {
    if (drop[j]) continue;
    const Joint& joint = skel.joints[j];
    for (std::size_t c = 0; c < joint.channels.size(); ++c) {
      const ChannelType t = joint.channels[c];
      // Sec. 2: the root's translation says where the body is, not what pose it has.
      if (joint.parent < 0 && !is_rotation(t) && options.drop_root_translation) continue;
      fm.columns.push_back({j, t, joint.first_channel + c});
    }
  }
  fm.dims = fm.columns.size();
  fm.rows = frames.size();
  fm.source_frames.assign(frames.begin(), frames.end());
  if (workspace != nullptr) fm.values = workspace->take_values(fm.rows * fm.dims);
  fm.values.resize(fm.rows * fm.dims);
  for (std::size_t r = 0; r < fm.rows; ++r) {
    const auto src = motion.frame(frames[r]);
    double* dst = fm.values.data() + r * fm.dims;
    for (std::size_t d = 0; d < fm.dims; ++d) dst[d] = src[fm.columns[d].motion_column];
  }
  return fm;
}

Result<void> check_features(const FeatureMatrix& features, std::string_view name) {
  if ((features.dims != 0 && features.rows > features.values.max_size() / features.dims) ||
      features.values.size() != features.rows * features.dims) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{}: values holds {} numbers, not rows x dims = {} x {}", name,
                            features.values.size(), features.rows, features.dims));
  }
  return {};
}

Result<double> cosine_similarity(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("cosine similarity of vectors of different sizes: a has {} values, b {}",
                            a.size(), b.size()));
  }
  // Eq. (1): m = a.b / (|a| |b|). The paper does not say what a zero vector means; a zero pose
  // vector is a pose (every angle 0), so two of them are the same pose (1) and a zero vector
  // against any other has no common direction (0).
  const std::size_t n = a.size();
  double dot = 0;
  double na = 0;
  double nb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    dot += a[i] * b[i];
    na += a[i] * a[i];
    nb += b[i] * b[i];
  }
  if (na == 0.0 && nb == 0.0) return 1.0;
  if (na == 0.0 || nb == 0.0) return 0.0;
  const double m = dot / (std::sqrt(na) * std::sqrt(nb));
  // Rounding can push |m| a hair above 1; keep it in [-1, 1] so thresholds near 1 behave.
  return std::clamp(m, -1.0, 1.0);
}

Result<SimilarityMatrix> similarity_matrix(const Motion& motion, std::span<const std::size_t> frames,
                                           const FeatureOptions& options) {
  for (std::size_t f : frames) {
    if (f >= motion.frames) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  motion.frames == 0
                      ? fmt::format("frame {} is beyond the motion, which has no frames", f)
                      : fmt::format("frame {} is beyond the last frame {}", f, motion.frames - 1));
    }
  }
  auto features = extract_features(motion, frames, options);
  if (!features) return std::unexpected(features.error());
  SimilarityMatrix out;
  out.frames.assign(frames.begin(), frames.end());
  out.dims = features->dims;
  out.preset = features->preset;
  const std::size_t n = frames.size();
  out.values.resize(n * n);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      out.values[a * n + b] = *cosine_similarity(features->row(a), features->row(b));  // rows of one matrix
  return out;
}

}  // namespace keypose
