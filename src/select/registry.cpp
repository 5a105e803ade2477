// The selector table behind ExtractOptions::method and `--method NAME`: one row per selector, and
// the adapters that turn a key budget and SelectorOptions into each selector's own options.

#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

#include "keypose/select.h"
#include "keypose/select_cited.h"
#include "keypose/select_extra.h"
#include "keypose/selectors.h"
#include "keypose/tsne.h"

namespace keypose {

namespace {

// The budget of a selector that needs a key count when none is given: the paper's method's count
// at alpha, so that every method spends the same budget.
Result<std::size_t> count_or_cosine(const SelectorInput& input, std::optional<std::size_t> key_count,
                                    const SelectorOptions& options) {
  if (key_count) return *key_count;
  auto cosine = select_cosine(input.features, options.cosine, options.pinned);
  if (!cosine) return std::unexpected(cosine.error());
  return cosine->keys.size();
}

// Pins are honoured by the rows whose capabilities say so (cosine, greedy, optimal); every other
// selector picks its keys by a rule (spacing, clusters, turning points, saliency, a swarm) into
// which a given frame does not fit without changing what the method is. The same text as
// check_extract_options, for the callers of select_keys.
Result<void> refuse_pins(const SelectorOptions& options, std::string_view method) {
  if (options.pinned.empty()) return {};
  return fail(ErrorCode::kInvalidArgument, "", 0, 0, pins_refusal(method));
}

Result<KeySelection> run_cosine(const SelectorInput& input, std::optional<std::size_t> key_count,
                                const SelectorOptions& options) {
  if (key_count) return select_cosine_count(input.features, *key_count, options.pinned);
  return select_cosine(input.features, options.cosine, options.pinned);
}

Result<KeySelection> run_uniform(const SelectorInput& input, std::optional<std::size_t> key_count,
                                 const SelectorOptions& options) {
  if (auto ok = refuse_pins(options, "uniform"); !ok) return std::unexpected(ok.error());
  const std::size_t rows = input.features.rows;
  return select_uniform(rows, key_count.value_or(default_uniform_count(rows)));
}

Result<KeySelection> run_curve(const SelectorInput& input, std::optional<std::size_t> key_count,
                               const SelectorOptions& options) {
  if (auto ok = refuse_pins(options, "curve"); !ok) return std::unexpected(ok.error());
  auto count = count_or_cosine(input, key_count, options);
  if (!count) return std::unexpected(count.error());
  return select_curve(input.features, *count);
}

Result<KeySelection> run_kmeans(const SelectorInput& input, std::optional<std::size_t> key_count,
                                const SelectorOptions& options) {
  if (auto ok = refuse_pins(options, "kmeans"); !ok) return std::unexpected(ok.error());
  auto count = count_or_cosine(input, key_count, options);
  if (!count) return std::unexpected(count.error());
  KmeansOptions kmeans;
  kmeans.key_count = *count;
  kmeans.seed = options.seed;
  return select_kmeans(input.features, kmeans);
}

Result<KeySelection> run_tsne(const SelectorInput& input, std::optional<std::size_t> key_count,
                              const SelectorOptions& options) {
  if (auto ok = refuse_pins(options, "tsne"); !ok) return std::unexpected(ok.error());
  auto count = count_or_cosine(input, key_count, options);
  if (!count) return std::unexpected(count.error());
  TsneOptions tsne;
  tsne.seed = options.seed;
  tsne.threads = input.threads;
  return select_tsne(input.features, *count, tsne);
}

Result<KeySelection> run_greedy(const SelectorInput& input, std::optional<std::size_t> key_count,
                                const SelectorOptions& options) {
  auto count = count_or_cosine(input, key_count, options);
  if (!count) return std::unexpected(count.error());
  return select_greedy(input.motion, *count, options.pinned);
}

Result<KeySelection> run_optimal(const SelectorInput& input, std::optional<std::size_t> key_count,
                                 const SelectorOptions& options) {
  auto count = count_or_cosine(input, key_count, options);
  if (!count) return std::unexpected(count.error());
  if (options.optimal.objective == OptimalControls::Objective::kPosition) {
    OptimalPositionOptions o;
    o.pinned = options.pinned;
    o.reconstruct = input.reconstruct;
    o.unit_cm = input.unit_cm;
    o.max_segment = options.optimal.max_segment;
    o.threads = input.threads;
    return select_optimal_position(input.motion, *count, o);
  }
  if (options.optimal.max_segment != 0) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                "optimal.max_segment applies to the position objective only (optimal.objective = kPosition)");
  }
  return select_optimal(input.motion, *count, options.pinned);
}

Result<KeySelection> run_saliency(const SelectorInput& input, std::optional<std::size_t> key_count,
                                  const SelectorOptions& options) {
  if (auto ok = refuse_pins(options, "saliency"); !ok) return std::unexpected(ok.error());
  SaliencyOptions saliency;
  saliency.threshold = options.saliency.threshold;
  if (input.motion.fps() > 0.0) saliency.fps = input.motion.fps();
  return select_saliency(input.features, key_count, saliency);
}

// A swarm control, when given, must be at least 1 (the selectors' own checks say the same of
// their option structs; this names the SelectorOptions field).
Result<void> check_swarm(const SwarmControls& swarm, std::string_view method) {
  if (swarm.swarm_size && *swarm.swarm_size == 0) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{}.swarm_size must be >= 1, got 0", method));
  }
  if (swarm.iterations && *swarm.iterations == 0) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("{}.iterations must be >= 1, got 0", method));
  }
  return {};
}

Result<KeySelection> run_afsa(const SelectorInput& input, std::optional<std::size_t> key_count,
                              const SelectorOptions& options) {
  if (auto ok = refuse_pins(options, "afsa"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_swarm(options.afsa, "afsa"); !ok) return std::unexpected(ok.error());
  auto count = count_or_cosine(input, key_count, options);
  if (!count) return std::unexpected(count.error());
  AfsaOptions afsa;
  afsa.seed = options.seed;
  if (options.afsa.swarm_size) afsa.swarm_size = *options.afsa.swarm_size;
  if (options.afsa.iterations) afsa.iterations = *options.afsa.iterations;
  return select_afsa(input.features, *count, afsa);
}

Result<KeySelection> run_qpso(const SelectorInput& input, std::optional<std::size_t> key_count,
                              const SelectorOptions& options) {
  if (auto ok = refuse_pins(options, "qpso"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_swarm(options.qpso, "qpso"); !ok) return std::unexpected(ok.error());
  auto count = count_or_cosine(input, key_count, options);
  if (!count) return std::unexpected(count.error());
  QpsoOptions qpso;
  qpso.seed = options.seed;
  if (options.qpso.swarm_size) qpso.swarm_size = *options.qpso.swarm_size;
  if (options.qpso.iterations) qpso.iterations = *options.qpso.iterations;
  return select_qpso(input.motion, *count, qpso);
}

// The controls of the rows (ExtractSettings field names, extract_settings.h).
constexpr std::string_view kOptimalControls[] = {"objective", "max_segment"};
constexpr std::string_view kSaliencyControls[] = {"saliency_threshold"};
constexpr std::string_view kSwarmControls[] = {"swarm_size", "iterations"};

constexpr SelectorInfo kSelectors[] = {
    {"cosine",
     "the paper's method: a new key when the cosine similarity to the current key drops below alpha",
     &run_cosine,
     {.pins = true}},
    {"uniform", "evenly spaced keys (default 5% of the frames)", &run_uniform, {}},
    {"curve",
     "curve simplification (Lim & Thalmann 2001): Ramer-Douglas-Peucker on the feature curve",
     &run_curve,
     {}},
    {"kmeans",
     "clustering (Liu et al. 2003): k-means++ clusters of frames, the first frame of each",
     &run_kmeans,
     {.seeded = true}},
    {"tsne",
     "t-SNE embedding (after Zhang et al. 2015), keys at the turning points of the 2-D trajectory",
     &run_tsne,
     {.seeded = true}},
    {"greedy",
     "greedy removal: drop the key whose removal raises E least, repeat",
     &run_greedy,
     {.pins = true}},
    {"optimal",
     "dynamic programming: the keys that minimise E for linear interpolation (objective position: the cm error)",
     &run_optimal,
     {.pins = true, .angle_budget = true, .controls = kOptimalControls}},
    {"saliency",
     "multiscale motion saliency (Halit & Capin 2011): salient frames of the principal motion curves "
     "(SaliencyControls::threshold)",
     &run_saliency,
     {.controls = kSaliencyControls}},
    {"afsa",
     "artificial fish swarm + k-means (Sun et al. 2011): keys nearest the cluster centres (SwarmControls "
     "swarm_size, iterations)",
     &run_afsa,
     {.seeded = true, .controls = kSwarmControls}},
    {"qpso",
     "quantum-behaved particle swarm over key sets (Yang et al. 2014), minimising E (SwarmControls swarm_size, iterations)",
     &run_qpso,
     {.seeded = true, .controls = kSwarmControls}},
};

}  // namespace

std::span<const SelectorInfo> selectors() noexcept { return kSelectors; }

const SelectorInfo* find_selector(std::string_view name) noexcept {
  const auto it = std::find_if(std::begin(kSelectors), std::end(kSelectors),
                               [&](const SelectorInfo& s) { return s.name == name; });
  return it == std::end(kSelectors) ? nullptr : &*it;
}

std::string selector_names() {
  std::string names;
  for (const SelectorInfo& s : kSelectors) names += (names.empty() ? "" : ", ") + std::string(s.name);
  return names;
}

std::string selector_names_where(bool (*has)(const SelectorInfo&)) {
  std::vector<std::string_view> names;
  for (const SelectorInfo& s : kSelectors)
    if (has(s)) names.push_back(s.name);
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

bool reads_control(const SelectorInfo& selector, std::string_view control) noexcept {
  return std::ranges::find(selector.can.controls, control) != selector.can.controls.end();
}

std::string pins_refusal(std::string_view method) {
  return fmt::format(
      "method {} cannot keep pinned frames (a rule of its own picks every key); pinned frames (pinned_frames) "
      "work with method {}",
      method, selector_names_where([](const SelectorInfo& s) { return s.can.pins; }));
}

Result<KeySelection> select_keys(std::string_view method, const SelectorInput& input,
                                 std::optional<std::size_t> key_count, const SelectorOptions& options) {
  const SelectorInfo* info = find_selector(method);
  if (info == nullptr) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unknown method \"{}\" (known: {})", method, selector_names()));
  }
  if (!(input.unit_cm > 0.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unit_cm must be > 0, got {}", input.unit_cm));
  }
  if (input.features.rows != input.motion.frames) {
    return fail(ErrorCode::kMismatch, "", 0, 0,
                fmt::format("the features have {} rows but the motion has {} frames", input.features.rows,
                            input.motion.frames));
  }
  return info->select(input, key_count, options);
}

}  // namespace keypose
