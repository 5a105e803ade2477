#pragma once
// The SIMD forward kinematics lanes' body (fk_kernels.h), shared by the two files that build it:
// fk_lanes.cpp (-ffp-contract=fast: a * b + c fused where the clone has FMA) and fk_lanes_exact.cpp
// (-ffp-contract=off, the scalar forward kinematics' operations in its order: its numbers to the
// bit). Private to src/kinematics.
//
// Internal linkage on purpose (an unnamed namespace in a header), as in angle_kernels.h: each of
// the two files, compiled with its own contraction, must keep its own copy of these functions; with
// external linkage the linker could keep one copy for both.

// The lane helpers pass vectors by value between functions of this header and of angle_kernels.h
// only (all with internal linkage, all inlined), so GCC's note that such an ABI differs with and
// without AVX concerns no interface anybody links against.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstring>
#include <span>

#include "angle_kernels.h"
#include "fk_kernels.h"
#include "keypose/kinematics.h"

namespace keypose::detail {
namespace {

// L doubles in one value (GCC/Clang vector extension: SSE2 pairs on baseline x86-64, AVX
// registers where the compiler may use them); arithmetic is lane by lane. L is kFkLanes or
// kFkWideLanes.
// (A vector size that depends on a template parameter is not supported, hence the two
// specialisations.)
template <std::size_t L>
struct LaneVector;
template <>
struct LaneVector<kFkLanes> {
  using type = double __attribute__((vector_size(kFkLanes * sizeof(double))));
};
template <>
struct LaneVector<kFkWideLanes> {
  using type = double __attribute__((vector_size(kFkWideLanes * sizeof(double))));
};
template <std::size_t L>
using Lanes = typename LaneVector<L>::type;

template <std::size_t L>
KEYPOSE_INLINE Lanes<L> load_lanes(const double* p) noexcept {
  Lanes<L> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <std::size_t L>
KEYPOSE_INLINE void store_lanes(double* p, const Lanes<L>& v) noexcept {
  std::memcpy(p, &v, sizeof v);
}

template <std::size_t L>
KEYPOSE_INLINE Lanes<L> broadcast(double v) noexcept {
  return Lanes<L>{} + v;
}

// Channel c of every lane's frame. ordinary becomes false when a value is huge or not finite
// (checked here, on the scalars as they are loaded, rather than on the vector afterwards).
template <std::size_t L>
KEYPOSE_INLINE Lanes<L> gather(const std::array<const double*, L>& rows, std::size_t c,
                               bool& ordinary) noexcept {
  Lanes<L> v;
  bool all = true;
  for (std::size_t l = 0; l < L; ++l) {
    const double x = rows[l][c];
    all &= std::abs(x) < kLargeAngleDeg;
    v[l] = x;
  }
  ordinary = ordinary && all;
  return v;
}

template <std::size_t L>
KEYPOSE_INLINE Lanes<L> gather(const std::array<const double*, L>& rows, std::size_t c) noexcept {
  bool unused = true;
  return gather<L>(rows, c, unused);
}

// Whether a lane holds -0 (its sign bit alone set).
template <std::size_t L>
KEYPOSE_INLINE bool any_negative_zero(const Lanes<L>& v) noexcept {
  bool any = false;
  for (std::size_t l = 0; l < L; ++l) any |= v[l] == 0.0 && std::signbit(v[l]);
  return any;
}

// sincos_deg lane by lane for angles that gather() found ordinary; without it every lane takes
// the scalar path (never on real data). Branch-free and without vector comparisons (GCC splits
// 512-bit comparisons into scalar ones): the quadrant's swap and signs are exact arithmetic on
// small integers, and 1 * x + 0 * y is x exactly (but for the sign of a zero).
template <std::size_t L>
KEYPOSE_INLINE void sincos_deg_lanes(Lanes<L> deg, bool ordinary, Lanes<L>& s, Lanes<L>& c) noexcept {
  if (!ordinary) {
    for (std::size_t l = 0; l < L; ++l) {
      const SinCos sc = sincos_deg(deg[l]);
      s[l] = sc.sin;
      c[l] = sc.cos;
    }
    return;
  }
  const Lanes<L> k = round_to_integer(deg * (1.0 / 90.0));
  Lanes<L> ps;
  Lanes<L> pc;
  sincos_small((deg - 90.0 * k) * kDegToRad, ps, pc);
  // Quadrant q = k mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s) for q = 0, 1, 2, 3.
  // q = k - 4 round((k - 1.5) / 4) and half = floor(q / 2) = round((q - 0.5) / 2) (never a tie);
  // odd = q mod 2. The sine is negative for half = 1, the cosine for q = 1, 2 (odd != half).
  const Lanes<L> q = k - 4.0 * round_to_integer((k - 1.5) * 0.25);
  const Lanes<L> half = round_to_integer((q - 0.5) * 0.5);
  const Lanes<L> odd = q - 2.0 * half;
  const Lanes<L> even = 1.0 - odd;
  const Lanes<L> sin_r = odd * pc + even * ps;
  const Lanes<L> cos_r = odd * ps + even * pc;
  const Lanes<L> cos_flip = odd + half - 2.0 * odd * half;  // odd xor half
  s = (1.0 - 2.0 * half) * sin_r;
  c = (1.0 - 2.0 * cos_flip) * cos_r;
}

// post_rotate on L matrices at once: w[r * 3 + col] holds entry (r, col) of every lane.
// The axis is a template argument so that every index is a constant and w can stay in
// registers; with a run-time axis the matrix would live on the stack.
template <int Axis, std::size_t L>
KEYPOSE_INLINE void post_rotate_lanes(Lanes<L>* w, const Lanes<L>& s, const Lanes<L>& c) noexcept {
  constexpr int p = (Axis + 1) % 3;
  constexpr int q = (Axis + 2) % 3;
  for (int r = 0; r < 3; ++r) {
    const Lanes<L> a = w[r * 3 + p];
    const Lanes<L> b = w[r * 3 + q];
    w[r * 3 + p] = c * a + s * b;
    w[r * 3 + q] = c * b - s * a;
  }
}

template <std::size_t L>
KEYPOSE_INLINE void post_rotate_lanes(Lanes<L>* w, int axis, const Lanes<L>& s, const Lanes<L>& c) noexcept {
  switch (axis) {
    case 0: post_rotate_lanes<0, L>(w, s, c); break;
    case 1: post_rotate_lanes<1, L>(w, s, c); break;
    default: post_rotate_lanes<2, L>(w, s, c); break;
  }
}

inline std::size_t rotation_channel_count(const Skeleton& skeleton) noexcept {
  std::size_t rotation_channels = 0;
  for (const Joint& joint : skeleton.joints) {
    for (const ChannelType type : joint.channels) rotation_channels += is_rotation(type) ? 1 : 0;
  }
  return rotation_channels;
}

// The channels of L frames given as rows (forward_kinematics_lanes, _wide_lanes).
template <std::size_t L>
struct RowChannels {
  std::array<const double*, L> rows{};
  KEYPOSE_INLINE explicit RowChannels(std::span<const double* const> frames) noexcept {
    assert(!frames.empty() && frames.size() <= L);
    for (std::size_t l = 0; l < L; ++l) rows[l] = frames[std::min(l, frames.size() - 1)];
  }
  KEYPOSE_INLINE Lanes<L> channel(std::size_t c, bool& ordinary) const noexcept {
    return gather<L>(rows, c, ordinary);
  }
  KEYPOSE_INLINE Lanes<L> channel(std::size_t c) const noexcept { return gather<L>(rows, c); }
};

// The channels of L frames on a line, start + t * change (forward_kinematics_wide_lanes_linear).
template <std::size_t L>
struct LinearChannels {
  const double* start;
  const double* change;
  Lanes<L> t;
  KEYPOSE_INLINE LinearChannels(std::span<const double> start_row, std::span<const double> change_row,
                                std::span<const double> ts) noexcept
      : start(start_row.data()), change(change_row.data()) {
    assert(!ts.empty() && ts.size() <= L);
    for (std::size_t l = 0; l < L; ++l) t[l] = ts[std::min(l, ts.size() - 1)];
  }
  KEYPOSE_INLINE Lanes<L> channel(std::size_t c, bool& ordinary) const noexcept {
    // |start + t change| <= |start| + |change| for 0 <= t <= 1; a NaN fails the test.
    ordinary = ordinary && std::abs(start[c]) + std::abs(change[c]) < kLargeAngleDeg;
    return channel(c);
  }
  KEYPOSE_INLINE Lanes<L> channel(std::size_t c) const noexcept {
    return broadcast<L>(start[c]) + t * broadcast<L>(change[c]);
  }
};

// The body of the forward_kinematics_*lanes kernels, inlined into each target clone of each:
// L lanes, their channels from Channels (RowChannels or LinearChannels). Exact: the scalar
// forward kinematics' numbers to the bit (forward_kinematics_exact_lanes, in a file built without
// contraction): its order of the position sum, and an angle of -0 through the scalar sines (the
// lanes' quadrant arithmetic gives sin(-0) = +0, the scalar one -0).
template <std::size_t L, bool Exact, typename Channels>
KEYPOSE_INLINE void fk_lanes(const Skeleton& skeleton, const Channels& rows, std::span<double> out,
                             std::span<double> scratch) noexcept {
  const std::size_t nj = skeleton.joints.size();
  assert(out.size() >= nj * 3 * L && scratch.size() >= (nj * 9 + rotation_channel_count(skeleton) * 2) * L);
  double* const world = scratch.data();               // joint j's rotation at j * 9 * L
  double* const sines = scratch.data() + nj * 9 * L;  // rotation channel r: sin at 2 r L, cos after

  // Pass 1: the sine and cosine of every rotation channel. The polynomials of different channels
  // are independent, so the processor overlaps them; inside the joint loop below each would wait
  // on the rotation before it.
  std::size_t r = 0;
  for (const Joint& joint : skeleton.joints) {
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      if (!is_rotation(joint.channels[k])) continue;
      Lanes<L> s;
      Lanes<L> c;
      bool ordinary = true;
      const Lanes<L> deg = rows.channel(joint.first_channel + k, ordinary);
      if constexpr (Exact) ordinary = ordinary && !any_negative_zero<L>(deg);
      sincos_deg_lanes<L>(deg, ordinary, s, c);
      store_lanes<L>(sines + r * 2 * L, s);
      store_lanes<L>(sines + r * 2 * L + L, c);
      ++r;
    }
  }

  // Pass 2: down the hierarchy, world = parent_world * T(t) * R.
  r = 0;
  for (std::size_t j = 0; j < nj; ++j) {
    const Joint& joint = skeleton.joints[j];
    // Translation from the parent: OFFSET, each position channel replacing its component.
    Lanes<L> t[3] = {broadcast<L>(joint.offset.x), broadcast<L>(joint.offset.y),
                     broadcast<L>(joint.offset.z)};
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      if (!is_rotation(joint.channels[k]))
        t[channel_axis(joint.channels[k])] = rows.channel(joint.first_channel + k);
    }
    Lanes<L> w[9];
    Lanes<L> pos[3];
    if (joint.parent < 0) {
      for (int i = 0; i < 9; ++i) w[i] = broadcast<L>(i % 4 == 0 ? 1.0 : 0.0);
      for (int a = 0; a < 3; ++a) pos[a] = t[a];
    } else {
      // The joint sits at parent_pos + parent_rot * t.
      const auto p = static_cast<std::size_t>(joint.parent);
      const double* pw = world + p * 9 * L;
      const double* pp = out.data() + p * 3 * L;
      for (int i = 0; i < 9; ++i) w[i] = load_lanes<L>(pw + static_cast<std::size_t>(i) * L);
      for (int a = 0; a < 3; ++a) {
        const Lanes<L> parent_pos = load_lanes<L>(pp + static_cast<std::size_t>(a) * L);
        if constexpr (Exact) {
          // The scalar order: parent_pos + (parent_rot * t), the product summed along its row.
          pos[a] = parent_pos + (w[a * 3] * t[0] + w[a * 3 + 1] * t[1] + w[a * 3 + 2] * t[2]);
        } else {
          pos[a] = parent_pos + w[a * 3] * t[0] + w[a * 3 + 1] * t[1] + w[a * 3 + 2] * t[2];
        }
      }
    }
    for (const ChannelType type : joint.channels) {
      if (!is_rotation(type)) continue;
      post_rotate_lanes<L>(w, channel_axis(type), load_lanes<L>(sines + r * 2 * L),
                           load_lanes<L>(sines + r * 2 * L + L));
      ++r;
    }
    double* ow = world + j * 9 * L;
    double* op = out.data() + j * 3 * L;
    for (int i = 0; i < 9; ++i) store_lanes<L>(ow + static_cast<std::size_t>(i) * L, w[i]);
    for (int a = 0; a < 3; ++a) store_lanes<L>(op + static_cast<std::size_t>(a) * L, pos[a]);
  }
}

}  // namespace
}  // namespace keypose::detail
