#pragma once
// Internal to keypose: the error budget of extract_keys (KeyBudget::max_error, pipeline.h): the
// fewest keys of a method whose reconstruction keeps every joint of every frame within a bound.

#include <string_view>

#include "keypose/error.h"
#include "keypose/select.h"
#include "keypose/selectors.h"

namespace keypose {
class Workspace;
}

namespace keypose::detail {

struct ContactPromise;  // src/metrics/contact_promise.h

/// The bound of an error budget (the unit and the reconstruction come with the SelectorInput).
struct ErrorBudget {
  double max_cm = 1.0;   ///< centimetres, >= 0 (0: none, with max_deg or a contact promise)
  double max_deg = 0.0;  ///< optimal only: every joint's local rotation error, degrees; 0: none
  /// The promises beyond max_cm / max_deg on the same motion (src/metrics/contact_promise.h: the
  /// contact promise, the promises per joint, with any method); null or inactive: none.
  const ContactPromise* contact = nullptr;
  /// Where the measures' rebuilt channel matrices come from and go back to (null: allocated);
  /// extract_keys passes its own, so that they reuse the reconstruction's spare.
  Workspace* workspace = nullptr;
};

/// An angle budget (max_deg != 0) is met by optimal's exact search alone: kInvalidArgument naming
/// max_deg for any other method. check_extract_options makes this check before any work (so that a
/// front-end refuses it before reading a file), select_max_error again for its direct callers.
Result<void> check_angle_budget_method(double max_deg, std::string_view method);

/// Keys of method under an error budget. optimal: the provably fewest keys that meet max_cm and/or
/// max_deg, the least summed position error among them (a shortest path over the segments that
/// meet the bounds, src/budget/exact_budget.h). greedy: keys are removed, cheapest first by the
/// largest position error of the segment they would leave (the segment is rebuilt as
/// input.reconstruct says and posed), and a key whose removal would break the bound stays; the
/// result meets the bound by construction. Any other method: the smallest key count for which the
/// method's selection meets the bound, by bisection over the key count (the position error of a
/// method's selection is not strictly monotone in the count, so a smaller count can exist; all
/// frames as keys always meets it). params gain max_error_cm and measured_max_cm.
/// Every promise of budget.contact is kept the same way (greedy: a removal that breaks one stays,
/// and the others are still ranked by cm, so a promise that refuses none of them changes no key;
/// bisection: a count meets the budget only if its selection keeps every one).
/// kInvalidArgument for an unknown method, max_cm <= 0 (optimal: no bound at all), or max_deg
/// with a method other than optimal.
Result<KeySelection> select_max_error(const SelectorInput& input, std::string_view method,
                                      const SelectorOptions& options, const ErrorBudget& budget);

}  // namespace keypose::detail
