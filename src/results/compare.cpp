// compare_selectors (keypose/compare.h): every selector at one key budget.

#include "keypose/compare.h"

#include <fmt/format.h>
#include <functional>

#include "keypose/extract_settings.h"
#include "keypose/selectors.h"

namespace keypose {

namespace {

// Every method a selector of the table (the rows of a comparison).
Result<void> check_methods(const std::vector<std::string>& methods) {
  for (const std::string& m : methods) {
    if (find_selector(m) == nullptr) {
      return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                  fmt::format("unknown method \"{}\" (known: {})", m, selector_names()));
    }
  }
  return {};
}

Result<Comparison> compare_impl(const Motion& motion, const CompareOptions& options) {
  std::vector<std::string> methods = options.methods;
  if (methods.empty()) {
    for (const SelectorInfo& s : selectors()) methods.emplace_back(s.name);
  }
  if (auto ok = check_methods(methods); !ok) return std::unexpected(ok.error());
  ExtractOptions base = options.base;
  base.measure = {.position = !options.paper_error_only, .angles = !options.paper_error_only};
  Comparison c;
  if (options.unit) {
    c.unit = *options.unit;
  } else {
    auto unit = detect_unit(motion, base.unit);
    if (!unit) return std::unexpected(unit.error());
    c.unit = std::move(*unit);
  }
  // Every row in the unit found once (the rows' own UnitChoice would name the user as its source;
  // the comparison keeps the real one).
  base.unit.user_cm_per_unit = c.unit.cm_per_unit;
  c.keys_given = options.keys.has_value();
  c.alpha = base.selector.cosine.alpha;
  c.reconstruct = base.reconstruct;
  // Without a key count, the paper's own run at alpha sets the budget, and it is the cosine row
  // as well: a bisection to the same count could land on another alpha and other keys.
  std::optional<Extraction> cosine_at_alpha;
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
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const std::string& m = methods[i];
    if (options.before_row) options.before_row(i, methods.size(), m);
    auto ex = [&]() -> Result<Extraction> {
      if (m == "cosine" && cosine_at_alpha) {
        Extraction done = std::move(*cosine_at_alpha);
        cosine_at_alpha.reset();  // a second cosine row runs again, as every other row does
        return done;
      }
      ExtractOptions o = base;
      o.method = m;
      o.budget = (m == "cosine" && !options.keys) ? KeyBudget::none() : KeyBudget::keys(c.keys);
      return extract_keys(motion, o);
    }();
    if (!ex) return std::unexpected(ex.error());
    if (c.rows.empty()) {
      c.frames = ex->analysed.frames;
      c.frames_in_file = ex->frames_in_file;
    }
    CompareRow row;
    row.method = m;
    row.file_keys = ex->file_keys();
    row.compression_ratio_pct = ex->compression_ratio_pct();
    row.paper_E = ex->paper_E;
    row.feature_E = ex->feature_E;
    if (ex->position) {
      row.position = std::move(*ex->position);
      row.worst_file_frame = ex->file_frame(row.position.worst.frame);
    }
    row.foot_slide = ex->foot_slide;
    row.select_ms = ex->timing.select_ms;
    row.time_ms = ex->timing.total_ms;  // the whole extract_keys call, as the reused cosine run's
    row.selection = std::move(ex->selection);
    c.rows.push_back(std::move(row));
  }
  return c;
}

}  // namespace

Result<CompareOptions> compare_options_from(const CompareSettings& s) {
  // The options of every row: extract's rules for the paper's method (the key count checked as
  // extract's, then every row's budget rather than the base's), which reads none of the optimal
  // row's controls; those are checked for method optimal, then set for every row (the other
  // selectors do not read them).
  ExtractSettings base;
  base.keys = s.keys;
  base.alpha = s.alpha;
  base.interp = s.interp;
  base.unwrap = s.unwrap;
  base.seed = s.seed;
  base.keep_tpose = s.keep_tpose;
  base.unit_cm = s.unit_cm;
  base.threads = s.threads;
  auto options = extract_options_from(base);
  if (!options) return std::unexpected(options.error());
  if (auto ok = check_methods(s.methods); !ok) return std::unexpected(ok.error());
  if (s.objective || s.max_segment) {
    ExtractSettings optimal = base;
    optimal.method = "optimal";
    optimal.objective = s.objective;
    optimal.max_segment = s.max_segment;
    auto row = extract_options_from(optimal);
    if (!row) return std::unexpected(row.error());
    options->selector.optimal = row->selector.optimal;
  }
  options->budget = KeyBudget::none();
  CompareOptions out;
  out.base = *std::move(options);
  if (s.keys) out.keys = static_cast<std::size_t>(*s.keys);
  out.methods = s.methods;
  return out;
}

Result<Comparison> compare_selectors(const Motion& motion, const CompareOptions& options) {
  return compare_impl(motion, options);
}

Result<Comparison> compare_selectors(const LoadedMotion& loaded, const CompareOptions& options) {
  CompareOptions o = options;
  o.base.unit = unit_hints(loaded, std::move(o.base.unit));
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
