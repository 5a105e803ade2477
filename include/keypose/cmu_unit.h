#pragma once
// The CMU motion capture unit, the one place its factor is written (docs/conventions.md,
// "Units"): the CMU files' lengths are in 1/0.45 inch, as their ASF skeletons say
// (":units length 0.45"). The default unit of every options struct that reports centimetres;
// the unit of a real motion is chosen by detect_unit (keypose/units.h).

namespace keypose {

/// Centimetres in an inch (the ASF `:units length` counts in inches).
inline constexpr double kInchCm = 2.54;

/// The `:units length` of the CMU ASF skeletons: one skeleton unit is 1/0.45 inch.
inline constexpr double kCmuAsfLengthUnit = 0.45;

/// Centimetres per skeleton unit of the CMU files: 2.54 / 0.45 cm = 5.644 cm.
inline constexpr double kCmuUnitCm = kInchCm / kCmuAsfLengthUnit;

}  // namespace keypose
