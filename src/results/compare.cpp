// compare_selectors (keypose/compare.h): every selector at one key budget.

#include "keypose/compare.h"

#include <fmt/format.h>
#include <chrono>

#include "keypose/selectors.h"

namespace keypose {

namespace {

Result<Comparison> compare_impl(const Motion& motion, const CompareOptions& options) {
  std::vector<std::string> methods = options.methods;
  if (methods.empty()) {
    for (const SelectorInfo& s : selectors()) methods.emplace_back(s.name);
  }
  for (const std::string& m : methods) {
    if (find_selector(m) == nullptr) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("unknown method \"{}\" (known: {})", m, selector_names()));
    }
  }
  ExtractOptions base = options.base;
  base.measure = {.position = true, .angles = true};
  Comparison c;
  c.keys_given = options.keys.has_value();
  c.alpha = base.selector.cosine.alpha;
  c.reconstruct = base.reconstruct;
  std::optional<Extraction> cosine_at_alpha;  // the budget when none is given, and then the cosine row
  if (options.keys) {
    c.keys = *options.keys;
  } else {
    ExtractOptions o = base;
    o.method = "cosine";
    o.budget = KeyBudget::none();
    auto ex = extract_keys(motion, o);
    if (!ex) return std::unexpected(ex.error());
    c.keys = ex->selection.keys.size();
    cosine_at_alpha = std::move(*ex);
  }
  for (const std::string& m : methods) {
    const auto start = std::chrono::steady_clock::now();
    ExtractOptions o = base;
    o.method = m;
    // Without a key count the cosine row is the paper's own run at alpha (its count is the
    // budget); a bisection to the same count could land on another alpha and other keys.
    o.budget = (m == "cosine" && !options.keys) ? KeyBudget::none() : KeyBudget::keys(c.keys);
    auto ex = extract_keys(motion, o);
    const auto stop = std::chrono::steady_clock::now();
    if (!ex) return std::unexpected(ex.error());
    if (c.rows.empty()) {
      c.frames = ex->analysed.frames;
      c.frames_in_file = ex->frames_in_file;
      c.unit = ex->unit;
    }
    CompareRow row;
    row.method = m;
    row.file_keys = ex->file_keys();
    row.compression_ratio_pct = ex->compression_ratio_pct();
    row.paper_E = ex->paper_E;
    row.feature_E = ex->feature_E;
    row.position = std::move(*ex->position);
    row.worst_file_frame = ex->file_frame(row.position.worst.frame);
    row.select_ms = ex->timing.select_ms;
    row.time_ms = std::chrono::duration<double, std::milli>(stop - start).count();
    row.selection = std::move(ex->selection);
    c.rows.push_back(std::move(row));
  }
  if (c.rows.empty() && cosine_at_alpha) c.unit = cosine_at_alpha->unit;
  return c;
}

}  // namespace

Result<Comparison> compare_selectors(const Motion& motion, const CompareOptions& options) {
  return compare_impl(motion, options);
}

Result<Comparison> compare_selectors(const LoadedMotion& loaded, const CompareOptions& options) {
  CompareOptions o = options;
  if (!o.base.unit.asf_length_unit) o.base.unit.asf_length_unit = loaded.asf_length_unit;
  auto c = compare_impl(loaded.motion, o);
  if (!c) {
    Error e = c.error();
    if (e.file.empty()) e.file = loaded.path.string();
    return std::unexpected(std::move(e));
  }
  c->source_file = loaded.path.string();
  return c;
}

}  // namespace keypose
