// Error budgets (src/budget/error_budget.h): the fewest keys within a position bound.

#include "error_budget.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "core/stage_storage.h"
#include "exact_budget.h"
#include "keypose/reconstruct.h"
#include "metrics/contact_promise.h"
#include "metrics/max_position_error.h"
#include "reconstruct/segment_interpolator.h"
#include "select/common/greedy_removal.h"

namespace keypose::detail {

namespace {

// Greedy removal under a position bound. Removing key k (neighbours p < k < q) rebuilds frames
// p..q from p and q alone; its cost is the largest position error on those frames. The cheapest
// removal is made while it stays within the bound (the loop is greedy_removal.h, as in
// select_greedy). A pinned key is never removed: its removal costs infinitely much, like one
// that breaks the bound.
//
// The frames are rebuilt by the SegmentInterpolator of the whole motion, exactly as reconstruct()
// rebuilds them from the final keys. Rebuilding a slice p..q on its own would differ for cubic:
// its tangents at p and q come from the neighbouring frames, which a slice cuts off (one-sided
// differences), and the bound was then broken (2.48 cm at 2 cm, 6.16 cm at 5 cm on CMU 02_04).
KeySelection greedy_max_error(const SelectorInput& input, const ErrorBudget& budget,
                              std::span<const std::size_t> pinned) {
  const Motion& motion = input.motion;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<char> is_pinned(motion.frames, 0);
  for (std::size_t p : pinned) is_pinned[p] = 1;
  SegmentInterpolator segment(motion, input.reconstruct);
  const ContactPromise* contact =
      budget.contact != nullptr && budget.contact->active() ? budget.contact : nullptr;
  Pose pose;
  auto cost = [&](std::size_t p, std::size_t k, std::size_t q) {
    if (is_pinned[k]) return inf;
    // p < q < motion.frames and the motion was checked (select_max_error): slicing cannot fail.
    const Motion original = *slice_frames(motion, p, q - p + 1);
    Motion rebuilt = original;
    segment.set_segment(p, q);
    const std::size_t channels = motion.channels();
    for (std::size_t o = 1; o < q - p; ++o)
      segment.frame(o, std::span<double>(rebuilt.values.data() + o * channels, channels));
    // The cost is the largest position error of the segment in cm, whatever the bounds: the
    // bound and every promise only refuse a removal (infinite cost), they never reorder the
    // removals they allow. So a promise that refuses none of the removals made without it gives
    // the same keys (BudgetGreedyData.PromisesThatDoNotBindKeepTheKeys); ranked by the share of a
    // bound used, a loose hands rule moved the walk from 45 keys to 43.
    const double stop_above = budget.max_cm > 0.0 ? budget.max_cm : inf;
    const double c = max_position_error_cm(original, rebuilt, 1, q - p - 1, input.unit_cm, stop_above);
    if (c > stop_above) return inf;
    if (contact != nullptr) {
      // Every promise beyond max_cm on every rebuilt frame: the contact promise and the promises
      // per joint, in one check (ContactPromise::keeps_frame).
      for (std::size_t o = 1; o < q - p; ++o) {
        if (!contact->keeps_frame(motion.skeleton, p + o, rebuilt.frame(o), pose)) return inf;
      }
    }
    return c;
  };
  KeySelection sel;
  sel.method = "greedy";
  // The cheapest removal breaks the bound: so does every other.
  sel.keys = greedy_remove_keys(motion.frames, cost, [&](double c, std::size_t) { return c == inf; });
  sel.params = {{"keys", static_cast<double>(sel.keys.size())}};
  if (!pinned.empty()) sel.params.push_back({"pinned", static_cast<double>(pinned.size())});
  return sel;
}

}  // namespace

Result<void> check_angle_budget_method(double max_deg, std::string_view method) {
  // The selectors that meet an angle budget are the table's (SelectorCapabilities::angle_budget).
  const SelectorInfo* selector = find_selector(method);
  if (max_deg == 0.0 || (selector != nullptr && selector->can.angle_budget)) return {};
  return fail(
      ErrorCode::kInvalidArgument, "", 0, 0,
      fmt::format("an angle budget (max_deg) needs method {}, not {}",
                  selector_names_where([](const SelectorInfo& s) { return s.can.angle_budget; }), method));
}

Result<KeySelection> select_max_error(const SelectorInput& input, std::string_view method,
                                      const SelectorOptions& options, const ErrorBudget& budget) {
  if (method == "optimal") {  // exact: the fewest keys (src/budget/exact_budget.h)
    return select_fewest_keys_within(input.motion, {.max_cm = budget.max_cm,
                                                    .max_deg = budget.max_deg,
                                                    .unit_cm = input.unit_cm,
                                                    .reconstruct = input.reconstruct,
                                                    .threads = input.threads,
                                                    .pinned = options.pinned,
                                                    .contact = budget.contact});
  }
  if (auto ok = check_angle_budget_method(budget.max_deg, method); !ok) return std::unexpected(ok.error());
  const bool contact = budget.contact != nullptr && budget.contact->active();
  if (!(budget.max_cm > 0.0) && !(contact && budget.max_cm == 0.0)) {
    return fail(
        ErrorCode::kInvalidArgument, "", 0, 0,
        fmt::format("the error budget max_cm must be > 0 (or 0 with a contact or joint promise), got {}",
                    budget.max_cm));
  }
  if (!(input.unit_cm > 0.0)) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unit_cm must be > 0, got {}", input.unit_cm));
  }
  const Motion& motion = input.motion;
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  if (auto ok = check_frame_count(motion.frames); !ok) return std::unexpected(ok.error());
  if (auto ok = check_pinned(motion.frames, options.pinned); !ok) return std::unexpected(ok.error());
  if (find_selector(method) == nullptr) {
    return fail(ErrorCode::kInvalidArgument, "", 0, 0,
                fmt::format("unknown method \"{}\" (known: {})", method, selector_names()));
  }
  // A selection's reconstruction, its matrix from budget.workspace when given and back to it: these
  // measures rebuild the whole motion once or more per file, and the reconstruction's spare is idle
  // while the keys are selected (fresh, a matrix-sized block per call that glibc serves from its
  // heap once its mmap threshold has risen, growing the heap beside the spares).
  struct Rebuilt {
    Workspace* workspace;
    Motion motion;
    Rebuilt(Workspace* to, Motion rebuilt) : workspace(to), motion(std::move(rebuilt)) {}
    Rebuilt(const Rebuilt&) = delete;
    Rebuilt& operator=(const Rebuilt&) = delete;
    ~Rebuilt() {
      if (workspace != nullptr) workspace->give_back(std::move(motion));
    }
  };
  auto rebuild = [&](const KeySelection& sel) {  // a selector's keys: valid
    return Rebuilt{budget.workspace,
                   *reconstruct_with(motion, sel.keys, input.reconstruct, budget.workspace)};
  };
  auto measure = [&](const KeySelection& sel) {
    const Rebuilt rebuilt = rebuild(sel);
    return max_position_error_cm(motion, rebuilt.motion, 0, motion.frames - 1, input.unit_cm,
                                 std::numeric_limits<double>::infinity());
  };
  // The contact promise's largest error of a selection (0 without one), and whether a selection
  // keeps every promise beyond max_cm.
  Pose pose;
  auto measure_contact = [&](const KeySelection& sel) {
    if (!contact || !budget.contact->has_contact()) return 0.0;
    const Rebuilt rebuilt = rebuild(sel);
    double worst = 0.0;
    for (std::size_t f = 0; f < motion.frames; ++f)
      worst =
          std::max(worst, budget.contact->frame_error_cm(motion.skeleton, f, rebuilt.motion.frame(f), pose));
    return worst;
  };
  auto keeps_promises = [&](const KeySelection& sel) {
    if (!contact) return true;
    const Rebuilt rebuilt = rebuild(sel);
    for (std::size_t f = 0; f < motion.frames; ++f) {
      if (!budget.contact->keeps_frame(motion.skeleton, f, rebuilt.motion.frame(f), pose)) return false;
    }
    return true;
  };
  auto meets = [&](const KeySelection& sel) {
    return (budget.max_cm == 0.0 || measure(sel) <= budget.max_cm) && keeps_promises(sel);
  };
  KeySelection best;
  if (method == "greedy") {
    best = greedy_max_error(input, budget, options.pinned);
  } else {
    // Smallest count whose selection meets the bound, assuming the error falls with the count.
    std::size_t lo = std::max<std::size_t>(2, pinned_key_floor(motion.frames, options.pinned));
    std::size_t hi = motion.frames;
    std::optional<KeySelection> at_hi;
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      auto sel = select_keys(method, input, mid, options);
      if (!sel) return std::unexpected(sel.error());
      if (meets(*sel)) {
        hi = mid;
        at_hi = std::move(*sel);
      } else {
        lo = mid + 1;
      }
    }
    if (!at_hi || at_hi->keys.size() != hi) {
      auto sel = select_keys(method, input, hi, options);
      if (!sel) return std::unexpected(sel.error());
      at_hi = std::move(*sel);
    }
    best = std::move(*at_hi);
  }
  if (budget.max_cm > 0.0) best.params.push_back({"max_error_cm", budget.max_cm});
  best.params.push_back({"measured_max_cm", measure(best)});
  if (contact && budget.contact->has_contact()) {
    best.params.push_back({"max_contact_error_cm", budget.contact->max_cm});
    best.params.push_back({"measured_max_contact_cm", measure_contact(best)});
  }
  return best;
}

}  // namespace keypose::detail
