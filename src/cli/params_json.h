#pragma once
// The "params" object of the JSON outputs (extract, batch results, compare rows). A selection's
// params are (name, double) pairs (keypose/select.h); the counts among them (keys, seed,
// iterations, ...) are whole numbers and are written as JSON integers ("keys": 20, not 20.0), so
// that a reader that types its fields (nlohmann's get<std::size_t>, Python's int) gets one. Every
// other param is written as before.

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace keypose::cli {

/// True for the param names that count something (keys, requested_keys, clusters, seed,
/// swarm_size, iterations, pca_dims, curves, candidates, below_threshold, filled, posed_frames,
/// longest_segment, max_segment).
bool is_count_param(std::string_view name) noexcept;

/// params as a JSON object in their order: a count param with a whole value up to 2^53 (exact in
/// a double) as an integer, everything else as the double it is.
nlohmann::ordered_json params_json(const std::vector<std::pair<std::string, double>>& params);

}  // namespace keypose::cli
