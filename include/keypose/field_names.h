#pragma once
// The library's messages about options name the fields of its options structs (`max_deg`,
// `unit.user_cm_per_unit`); each front-end names them its own way (the CLI `--max-angle`, Python
// `max_angle_deg`). A front-end shows the library's message with its names through one function
// here and a table of its own, so that the rule and its text stay the library's.

#include <span>
#include <string>
#include <string_view>

namespace keypose {

/// A front-end's name for an option field: {"max_deg", "--max-angle"}.
struct FieldName {
  std::string_view field;  ///< as the library's messages write it
  std::string_view name;   ///< as the front-end's user writes it
};

/// message with every field of `names` that stands as a whole name replaced by its name: letters,
/// digits, '_' and a '.' between them continue a name, so "budget.max_deg" and "max_degrees" are
/// not "max_deg", while "(max_deg)" and a sentence's last "max_deg." are. The first field of
/// `names` that matches at a place wins; the rest of the text is kept as it is.
std::string rename_fields(std::string_view message, std::span<const FieldName> names);

}  // namespace keypose
