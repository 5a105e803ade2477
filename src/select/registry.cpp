// The selector table behind --method NAME. One row per selector; adapters turn the common
// SelectionRequest into each selector's own options.

#include <algorithm>

#include "keypose/select.h"
#include "keypose/select_cited.h"
#include "keypose/select_extra.h"

namespace keypose {

namespace {

Result<KeySelection> run_cosine(const SelectorInput& input, const SelectionRequest& request) {
  if (request.key_count) return select_cosine_count(input.features, *request.key_count);
  return select_cosine(input.features, request.cosine);
}

Result<KeySelection> run_uniform(const SelectorInput& input, const SelectionRequest& request) {
  const std::size_t rows = input.features.rows;
  return select_uniform(rows, request.key_count.value_or(default_uniform_count(rows)));
}

// The cited methods (keypose/select_cited.h): the request's knobs into each one's options.
Result<KeySelection> run_saliency(const SelectorInput& input, const SelectionRequest& request) {
  SaliencyOptions options;
  options.threshold = request.saliency_threshold;
  if (input.motion.fps() > 0.0) options.fps = input.motion.fps();
  return select_saliency(input.features, request.key_count, options);
}

Result<KeySelection> run_afsa(const SelectorInput& input, const SelectionRequest& request) {
  auto count = request.key_count ? Result<std::size_t>(*request.key_count) : default_key_count(input, request);
  if (!count) return std::unexpected(count.error());
  AfsaOptions options;
  options.seed = request.seed;
  if (request.swarm_size != 0) options.swarm_size = request.swarm_size;
  if (request.iterations != 0) options.iterations = request.iterations;
  return select_afsa(input.features, *count, options);
}

Result<KeySelection> run_qpso(const SelectorInput& input, const SelectionRequest& request) {
  auto count = request.key_count ? Result<std::size_t>(*request.key_count) : default_key_count(input, request);
  if (!count) return std::unexpected(count.error());
  QpsoOptions options;
  options.seed = request.seed;
  if (request.swarm_size != 0) options.swarm_size = request.swarm_size;
  if (request.iterations != 0) options.iterations = request.iterations;
  return select_qpso(input.motion, *count, options);
}

constexpr SelectorInfo kSelectors[] = {
    {"cosine", "the paper's method: a new key when the cosine similarity to the current key drops below alpha",
     &run_cosine},
    {"uniform", "evenly spaced keys (default 5% of the frames)", &run_uniform},
    {"curve", "curve simplification (Lim & Thalmann 2001): Ramer-Douglas-Peucker on the feature curve",
     &run_curve_selector},
    {"kmeans", "clustering (Liu et al. 2003): k-means++ clusters of frames, the first frame of each", &run_kmeans_selector},
    {"tsne", "t-SNE embedding (after Zhang et al. 2015), keys at the turning points of the 2-D trajectory",
     &run_tsne_selector},
    {"greedy", "greedy removal: drop the key whose removal raises E least, repeat", &run_greedy_selector},
    {"optimal", "dynamic programming: the keys that minimise E for linear interpolation (--objective position: the cm error)", &run_optimal_selector},
    {"saliency", "multiscale motion saliency (Halit & Capin 2011): salient frames of the principal motion curves (--saliency-threshold)",
     &run_saliency},
    {"afsa", "artificial fish swarm + k-means (Sun et al. 2011): keys nearest the cluster centres (--swarm-size, --iterations)",
     &run_afsa},
    {"qpso", "quantum-behaved particle swarm over key sets (Yang et al. 2014), minimising E (--swarm-size, --iterations)",
     &run_qpso},
};

}  // namespace

std::span<const SelectorInfo> selectors() noexcept { return kSelectors; }

const SelectorInfo* find_selector(std::string_view name) noexcept {
  const auto it = std::find_if(std::begin(kSelectors), std::end(kSelectors),
                               [&](const SelectorInfo& s) { return s.name == name; });
  return it == std::end(kSelectors) ? nullptr : &*it;
}

}  // namespace keypose
