#pragma once
// The angle arithmetic that the scalar rotations (rotation.cpp) and the SIMD forward kinematics
// lanes (fk_lanes.cpp) share: the sine and cosine of a small angle, the rounding to an integer,
// and the scalar sincos_deg body. Private to src/kinematics.
//
// Internal linkage on purpose (an unnamed namespace in a header): fk_lanes.cpp is compiled with
// -ffp-contract=fast and the scalar files with -ffp-contract=off, so each file must keep its own copy of
// these inline functions; with external linkage the linker could keep one copy for both.

#include <cmath>
#include <limits>
#include <numbers>

#include "keypose/kinematics.h"

// Helpers of forward_kinematics_lanes must be inlined into each of its target clones: a call
// between the AVX2 clone and a baseline function would pass the vectors in different registers.
#if defined(__GNUC__)
#define KEYPOSE_INLINE [[gnu::always_inline]] inline
#else
#define KEYPOSE_INLINE inline
#endif

namespace keypose::detail {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// sin and cos of x radians for |x| <= pi/4, Taylor series: the first omitted terms, x^19/19! and
// x^20/20!, are below 1e-19 there. T is double or a vector of doubles (forward_kinematics_lanes).
template <typename T>
KEYPOSE_INLINE void sincos_small(T x, T& s, T& c) noexcept {
  const T x2 = x * x;
  s = x * (1.0 + x2 * (-1.0 / 6 +
                       x2 * (1.0 / 120 + x2 * (-1.0 / 5040 +
                                               x2 * (1.0 / 362880 +
                                                     x2 * (-1.0 / 39916800 +
                                                           x2 * (1.0 / 6227020800 +
                                                                 x2 * (-1.0 / 1307674368000.0 +
                                                                       x2 * (1.0 / 355687428096000.0)))))))));
  c = 1.0 +
      x2 * (-0.5 +
            x2 * (1.0 / 24 +
                  x2 * (-1.0 / 720 +
                        x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
                                                  x2 * (1.0 / 479001600 +
                                                        x2 * (-1.0 / 87178291200.0 +
                                                              x2 * (1.0 / 20922789888000.0 +
                                                                    x2 * (-1.0 / 6402373705728000.0)))))))));
}

// Nearest integer of v for |v| < 2^51, without a libm call (std::nearbyint is one on baseline
// x86-64): adding 1.5 * 2^52 leaves no fraction bits, so the sum is rounded to an integer (ties
// to even), and subtracting it back is exact. T is double or a vector of doubles.
template <typename T>
KEYPOSE_INLINE T round_to_integer(T v) noexcept {
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52
  const T shifted = v + kShift;
  return shifted - kShift;
}

// Angles at or beyond this many degrees take the slow exact path (fmod, std::sin).
constexpr double kLargeAngleDeg = 1e15;

// sincos_deg (keypose/kinematics.h), inline so that the scalar forward kinematics keeps it in its
// loop over the channels.
inline SinCos sincos_deg_inline(double deg) noexcept {
  // deg = 90 k + r with |r| <= 45 (a hair more when deg / 90 rounds across a half): 90 k is an
  // integer below 2^53 and deg - 90 k is a multiple of ulp(deg) smaller than deg, so r is exact
  // (no pi in the reduction, unlike sin(deg * pi / 180)).
  if (!(std::abs(deg) < kLargeAngleDeg)) {
    if (!std::isfinite(deg))
      return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    const double a = std::fmod(deg, 360.0) * kDegToRad;  // fmod is exact
    return {std::sin(a), std::cos(a)};
  }
  const double k = round_to_integer(deg * (1.0 / 90.0));
  const double r = deg - 90.0 * k;
  SinCos p;
  sincos_small(r * kDegToRad, p.sin, p.cos);
  switch (static_cast<long long>(k) & 3) {
    case 0: return p;
    case 1: return {p.cos, -p.sin};
    case 2: return {-p.sin, -p.cos};
    default: return {-p.cos, p.sin};
  }
}

}  // namespace
}  // namespace keypose::detail
