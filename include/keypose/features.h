#pragma once
// The paper's feature vector (Li et al., Sec. 2): every channel of the motion except the root
// translation and the channels of a few minor joints (fingers, thumbs, toes), so that a
// 96-channel CMU frame becomes a 69-dimensional vector. Also the cosine similarity of Eq. (1).

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/error.h"
#include "keypose/motion.h"

namespace keypose {

/// A named list of joints to drop, for one skeleton naming (cgspeed MotionBuilder, 3dsMax, Daz,
/// CMU ASF / amc2bvh, Mixamo, Blender's Rigify). A skeleton's joint matches a preset's name with
/// Mixamo's `mixamorig:` namespace taken off (preset_joint_name), so a CMU skeleton renamed to
/// Mixamo's names gets its CMU preset.
struct ExclusionPreset {
  std::string name;
  std::vector<std::string> joints;    ///< all present: the preset fits; then dropped
  std::vector<std::string> optional;  ///< also dropped where present (end bones some exports lack)
};

/// A joint's name as the presets know it: without a leading `mixamorig:` (Mixamo's namespace).
std::string_view preset_joint_name(std::string_view joint) noexcept;

/// The built-in presets, in the order they are tried.
const std::vector<ExclusionPreset>& exclusion_presets();

struct FeatureOptions {
  /// Joints to drop by name. Empty: the first preset whose joints all exist in the skeleton; when
  /// none fits, no joint is dropped (preset "none").
  std::vector<std::string> exclude_joints;
  /// Drop the root's position channels (the paper does).
  bool drop_root_translation = true;
};

/// Which column of the motion a feature dimension is.
struct FeatureColumn {
  std::size_t joint = 0;  ///< index into skeleton.joints
  ChannelType channel = ChannelType::kXrotation;
  std::size_t motion_column = 0;  ///< column in Motion::values
};

/// frames x dims, row-major.
struct FeatureMatrix {
  std::size_t rows = 0;
  std::size_t dims = 0;
  std::vector<double> values;
  std::vector<FeatureColumn> columns;      ///< dims entries
  std::vector<std::size_t> source_frames;  ///< rows entries: the file frame of each row
  std::string preset;  ///< preset used: a preset name, "none" (none fits), "" (exclude_joints given)
  std::vector<std::string> excluded_joints;

  /// Row r. Unchecked primitive, as Motion::frame: r < rows and values.size() == rows x dims
  /// (check_features) are the caller's to ensure.
  [[nodiscard]] std::span<const double> row(std::size_t r) const noexcept {
    return {values.data() + r * dims, dims};
  }
};

/// Builds the feature matrix of the given frames of motion (in that order). kInvalidArgument when
/// the motion fails check_motion, a frame is not < motion.frames, or a joint named in
/// exclude_joints does not exist.
Result<FeatureMatrix> extract_features(const Motion& motion, std::span<const std::size_t> frames,
                                       const FeatureOptions& options = {});

/// The argument check of every public function that takes a feature matrix: kInvalidArgument,
/// the message starting with `name`, unless values holds rows x dims numbers.
Result<void> check_features(const FeatureMatrix& features, std::string_view name = "features");

/// Cosine similarity a·b / (|a||b|) (paper Eq. 1). Defined without NaN: two zero vectors give 1
/// (the same pose), one zero vector gives 0. kMismatch when a and b differ in size.
Result<double> cosine_similarity(std::span<const double> a, std::span<const double> b);

/// The cosine similarity of the feature vectors of every pair of the given frames (file frames,
/// in the order given): the paper's Table 1, what `keypose similarity` prints and
/// keypose.similarity returns.
struct SimilarityMatrix {
  std::vector<std::size_t> frames;  ///< the frames, as given
  std::size_t dims = 0;             ///< the feature vector's dims (FeatureMatrix::dims)
  std::string preset;               ///< the joints preset dropped (FeatureMatrix::preset)
  std::vector<double> values;       ///< frames x frames, row-major: values[a * n + b], 1 on the diagonal
  [[nodiscard]] double at(std::size_t a, std::size_t b) const noexcept {
    return values[a * frames.size() + b];
  }
};

/// The similarity matrix of frames of motion. kInvalidArgument when a frame is not < motion.frames
/// ("frame F is beyond the last frame L") or as extract_features.
Result<SimilarityMatrix> similarity_matrix(const Motion& motion, std::span<const std::size_t> frames,
                                           const FeatureOptions& options = {});

}  // namespace keypose
