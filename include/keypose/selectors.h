#pragma once
// The selector table: every key frame selector by name (what `--method NAME` and
// ExtractOptions::method name), each with its own controls. extract_keys (pipeline.h) calls
// select_keys; a caller with features of its own can call it directly. docs/architecture.md,
// "Adding a selector", says how a row is added.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/cmu_unit.h"
#include "keypose/error.h"
#include "keypose/features.h"
#include "keypose/motion.h"
#include "keypose/reconstruct.h"
#include "keypose/select.h"

namespace keypose {

/// Controls of --method optimal.
struct OptimalControls {
  enum class Objective : unsigned char {
    kE,         ///< the paper's E for linear interpolation of every channel (select_optimal)
    kPosition,  ///< the joint position error after forward kinematics (select_optimal_position)
  };
  Objective objective = Objective::kE;
  /// kPosition: longest segment between keys, frames; 0: no bound (OptimalPositionOptions).
  std::size_t max_segment = 0;
};

/// Controls of --method saliency (SaliencyOptions; the frame rate comes from the motion).
struct SaliencyControls {
  double threshold = 1.0;  ///< candidates need S >= threshold * mean(S), >= 0
};

/// Controls of the swarm methods afsa and qpso; unset: the method's default (AfsaOptions,
/// QpsoOptions in select_cited.h).
struct SwarmControls {
  std::optional<std::size_t> swarm_size;  ///< fish / particles, >= 1
  std::optional<std::size_t> iterations;  ///< swarm iterations, >= 1
};

/// The controls of every selector, one group per selector; a selector reads its own group only.
struct SelectorOptions {
  CosineOptions cosine;     ///< cosine; its key count at alpha is the budget of the others when none is given
  std::uint64_t seed = 1;   ///< the seeded selectors: kmeans, tsne, afsa, qpso
  OptimalControls optimal;  ///< optimal
  SaliencyControls saliency;  ///< saliency
  SwarmControls afsa;         ///< afsa
  SwarmControls qpso;         ///< qpso
  /// Analysed rows every selection keeps as keys (sorted, unique), for the selectors where that
  /// means something: cosine (a pinned row becomes a key and the comparison goes on from it),
  /// greedy (never removed) and optimal with the E objective (the optimum among the key sets that
  /// hold them). The other selectors refuse pins (kInvalidArgument). extract_keys fills it from
  /// ExtractOptions::pinned_frames (file frames).
  std::vector<std::size_t> pinned;
};

/// What a selector sees: the analysed frames as a motion (row r of features is frame r of motion)
/// and how the result will be judged (the optimal position objective minimises exactly that).
struct SelectorInput {
  SelectorInput(const Motion& analysed, const FeatureMatrix& feature_rows, ReconstructOptions rebuild = {},
                double cm_per_unit = kCmuUnitCm)
      : motion(analysed), features(feature_rows), reconstruct(rebuild), unit_cm(cm_per_unit) {}
  const Motion& motion;
  const FeatureMatrix& features;
  ReconstructOptions reconstruct;  ///< how frames between keys will be rebuilt
  double unit_cm;                  ///< centimetres per skeleton unit (reported values only; > 0)
  /// Worker threads of the selectors that share their work (tsne, optimal --objective position,
  /// the exact error budget); 0: the machine's CPUs (ExtractOptions::threads). The keys do not
  /// depend on it.
  std::size_t threads = 0;
};

/// A selector of the table. key_count set: exactly that many keys; unset: the selector's own
/// rule (cosine: alpha; saliency: its threshold; uniform: 5 % of the frames; the others: the
/// cosine method's count at options.cosine.alpha, so that every method spends the same budget).
using SelectorFn = Result<KeySelection> (*)(const SelectorInput& input, std::optional<std::size_t> key_count,
                                            const SelectorOptions& options);

/// What a selector of the table takes beyond a key count: the columns from which the option rules
/// of every front-end are derived (extract_options_from, extract_settings.h; check_extract_options,
/// pipeline.h), so that no front-end lists method names.
struct SelectorCapabilities {
  bool pins = false;          ///< keeps SelectorOptions::pinned (ExtractOptions::pinned_frames)
  bool angle_budget = false;  ///< meets an angle budget (KeyBudget::max_deg): the exact error budget
  bool seeded = false;        ///< reads SelectorOptions::seed
  /// The controls it reads, by their ExtractSettings field names ("saliency_threshold"); a control
  /// given for a selector that does not list it is refused.
  std::span<const std::string_view> controls = {};
};

/// One entry of the selector table.
struct SelectorInfo {
  std::string_view name;
  std::string_view description;
  SelectorFn select;
  SelectorCapabilities can;
};

/// The selector table (constant; src/select/registry.cpp), in the order `keypose compare` shows.
std::span<const SelectorInfo> selectors() noexcept;
/// The entry with this name, or nullptr.
const SelectorInfo* find_selector(std::string_view name) noexcept;
/// "cosine, uniform, ...": the names of the table, for messages.
std::string selector_names();
/// The names of the selectors for which has(row) holds, for messages: "cosine, greedy or optimal".
std::string selector_names_where(bool (*has)(const SelectorInfo&));
/// Whether the selector reads the control (an ExtractSettings field name, SelectorCapabilities).
bool reads_control(const SelectorInfo& selector, std::string_view control) noexcept;
/// Why method (a selector without SelectorCapabilities::pins) refuses pinned frames, naming the
/// selectors that keep them: the one text of select_keys and check_extract_options.
std::string pins_refusal(std::string_view method);

/// The selector named method on input. kInvalidArgument for an unknown name (the message lists
/// the known ones), a control out of range, and whatever the selector refuses (a key count
/// outside [2, frames], fewer than 2 frames).
Result<KeySelection> select_keys(std::string_view method, const SelectorInput& input,
                                 std::optional<std::size_t> key_count, const SelectorOptions& options = {});

}  // namespace keypose
