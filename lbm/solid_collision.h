#pragma once
// Eq. 10 (immersed_boundary.h) for any descriptor, on one node
// (T = double) or on several nodes of a line at once (T = NodeVector, line_kernel.h): the
// populations f in, the post-collision populations out in f, and j = B sum_i c_i Omega_i^s, the
// momentum the solid term gives the fluid (the particle receives -j). B and the solid velocity
// are per node.
//   post_i = fluid_i + B (f_i - fluid_i) + B Omega_i^s
// with fluid = f + Omega^fluid + S (Guo) at the forced moments; the solid term at the unforced
// velocity j / rho, so that a fully covered cell leaves with exactly the solid's momentum and the
// body force acts on the fluid fraction (1 - B) only. With B = 0 a node leaves exactly as from
// the fluid collision. The solid term in pairs (i, -i), with the even and odd parts of the
// equilibria at the solid velocity (s) and the fluid's (f) and d = f_-i - f_i:
//   NT:            Omega_i = d + (even_s - even_f) + (odd_s + odd_f),
//                  Omega_-i = -d + (even_s - even_f) - (odd_s + odd_f);
//   superposition: Omega_+-i = (fluidRaw_+-i - f_+-i) + (even_s - even_f) +- (odd_s - odd_f),
// fluidRaw the fluid collision without the body force.
// WithFluid false: every node has B = 1 under the NT operator, which needs no fluid collision.
// Shifted: f holds the deviations f_i - w_i of a single-precision lattice (collision.h); only
// the moments and the fluid collision see it, the solid term being made of differences of
// populations and of equilibria, in which w_i cancels (w_-i = w_i).

#include <array>

#include "collision.h"
#include "descriptor.h"
#include "immersed_boundary.h"

namespace lbdem::lbm {

// The fluid side of eq. 10 at a node: the unforced moments the solid term uses, the fluid
// collision at the forced ones (skipped where withFluid is false and the operator is NT) and, for
// the superposition operator, the fluid collision without the body force.
template <class L, class T>
struct FluidSide {
  LatticeMoments<L, T> raw;
  T base;  // 1 - 3/2 u.u of the unforced velocity
  T fluid[L::Q], fluidRaw[L::Q];
};

// The forced moments (returned) and the unforced ones with their base (s.raw, s.base).
template <class L, EquilibriumModel E, bool Forced, class T, bool Shifted = false>
[[gnu::always_inline]] inline LatticeMoments<L, T> sideMoments(
    const T (&f)[L::Q], const std::array<double, L::D>& force, FluidSide<L, T>& s) {
  const LatticeMoments<L, T> m = moments<L, E, T, Shifted>(f, force);
  s.raw = Forced ? moments<L, E, T, Shifted>(f, std::array<double, L::D>{}) : m;
  s.base = 1.0 - 1.5 * dot<L>(s.raw.u, s.raw.u);
  return m;
}

template <class L, class Collision, bool Forced, SolidOperator Op, class T, bool Shifted = false>
[[gnu::always_inline]] inline void fluidSide(const Collision& collision, const T (&f)[L::Q],
                                             const std::array<double, L::D>& force, bool withFluid,
                                             FluidSide<L, T>& s) {
  using Force = std::array<double, L::D>;
  const LatticeMoments<L, T> m =
      sideMoments<L, Collision::kEquilibrium, Forced, T, Shifted>(f, force, s);
#pragma GCC unroll 19
  for (int i = 0; i < L::Q; ++i) s.fluid[i] = f[i];
  if (withFluid || Op == SolidOperator::Superposition)
    collision.template relax<Forced, L, T, Shifted>(s.fluid, m, force);
  if constexpr (Op == SolidOperator::Superposition) {
#pragma GCC unroll 19
    for (int i = 0; i < L::Q; ++i) s.fluidRaw[i] = Forced ? f[i] : s.fluid[i];
    if constexpr (Forced)
      collision.template relax<false, L, T, Shifted>(s.fluidRaw, s.raw, Force{});
  }
}

// The parts of one particle's solid term at the solid velocity uSolid that come from the
// equilibria, pair by pair: pair(i, -i, even, odd) with even = even_s - even_f and odd =
// odd_s + odd_f (NT) or odd_s - odd_f (superposition); returns direction 0's part. The
// equilibria differ only in their velocity terms, which rho (or rho0, E) multiplies.
template <class L, EquilibriumModel E, class T>
struct SolidParts {
  const FluidSide<L, T>& s;
  const std::array<T, L::D>& uSolid;
  T baseS = 1.0 - 1.5 * dot<L>(uSolid, uSolid);
  T rho = momentumDensity<E>(s.raw.rho);

  // Direction 0's part.
  [[gnu::always_inline]] T rest() const { return L::w[0] * rho * (baseS - s.base); }
  // The pair (i, -i)'s even and odd parts.
  template <SolidOperator Op>
  [[gnu::always_inline]] void pair(int i, T& even, T& odd) const {
    const T wr = L::w[i] * rho;
    const T cuF = velocityDot<L>(i, s.raw.u), cuS = velocityDot<L>(i, uSolid);
    even = wr * ((baseS + 4.5 * cuS * cuS) - (s.base + 4.5 * cuF * cuF));
    constexpr double sign = Op == SolidOperator::NobleTorczynski ? 1.0 : -1.0;
    odd = wr * 3.0 * (cuS + sign * cuF);
  }
};

template <class L, EquilibriumModel E, SolidOperator Op, class T, class Pair>
[[gnu::always_inline]] inline T equilibriumParts(const FluidSide<L, T>& s,
                                                 const std::array<T, L::D>& uSolid, Pair&& pair) {
  const SolidParts<L, E, T> parts{s, uSolid};
#pragma GCC unroll 9
  for (int q = 0; q < int(L::pairs.size()); ++q) {
    const int i = L::pairs[q], o = L::opposite[i];
    T even, odd;
    parts.template pair<Op>(i, even, odd);
    pair(i, o, even, odd);
  }
  return parts.rest();
}

// j += b (Omega_i - Omega_-i) c_i: the pair's momentum.
template <class L, class T>
[[gnu::always_inline]] inline void addPairMomentum(int i, const T& pair, std::array<T, L::D>& j) {
  for (int d = 0; d < L::D; ++d) {
    if (L::c[i][d] > 0) j[d] += pair;
    if (L::c[i][d] < 0) j[d] -= pair;
  }
}

// One particle's solid term Omega^s at the solid velocity uSolid, and j += b sum_i c_i Omega_i.
template <class L, EquilibriumModel E, SolidOperator Op, class T>
[[gnu::always_inline]] inline void solidTerm(const T (&f)[L::Q], const FluidSide<L, T>& s,
                                             const std::array<T, L::D>& uSolid, const T& b,
                                             T (&omega)[L::Q], std::array<T, L::D>& j) {
  omega[0] = equilibriumParts<L, E, Op>(s, uSolid, [&](int i, int o, const T& even, const T& odd) {
    if constexpr (Op == SolidOperator::NobleTorczynski) {
      const T d = f[o] - f[i];
      omega[i] = d + even + odd;
      omega[o] = -d + even - odd;
    } else {
      omega[i] = (s.fluidRaw[i] - f[i]) + even + odd;
      omega[o] = (s.fluidRaw[o] - f[o]) + even - odd;
    }
    addPairMomentum<L>(i, T(b * (omega[i] - omega[o])), j);
  });
  if constexpr (Op == SolidOperator::Superposition) omega[0] += s.fluidRaw[0] - f[0];
}

// Eq. 10 for nodes covered by one particle each (B and the solid velocity per node). Under the
// NT operator the pair's terms combine: post_i = fluid_i + B (f_-i - fluid_i + even + odd),
// post_-i = fluid_-i + B (f_i - fluid_-i + even - odd) (with fluid = f where WithFluid is
// false), and the pair's momentum is 2 B (f_-i - f_i + odd).
template <class L, class Collision, bool Forced, SolidOperator Op, bool WithFluid, class T,
          bool Shifted = false>
[[gnu::always_inline]] inline void collideSolid(const Collision& collision, T (&f)[L::Q],
                                                const T& b, const std::array<T, L::D>& uSolid,
                                                const std::array<double, L::D>& force,
                                                std::array<T, L::D>& j) {
  constexpr int Q = L::Q;
  constexpr EquilibriumModel E = Collision::kEquilibrium;
  for (int d = 0; d < L::D; ++d) j[d] = T{};
  if constexpr (Op == SolidOperator::NobleTorczynski) {
    // The fluid collision handed over pair by pair (relaxPairs), each pair combined with its
    // solid term at once.
    FluidSide<L, T> s;
    const LatticeMoments<L, T> m = sideMoments<L, E, Forced, T, Shifted>(f, force, s);
    const SolidParts<L, E, T> parts{s, uSolid};
    const auto post = [&](int i, int o, const T& fluidI, const T& fluidO) {
      T even, odd;
      parts.template pair<Op>(i, even, odd);
      const T fi = f[i], fo = f[o];
      addPairMomentum<L>(i, T(2.0 * b * ((fo - fi) + odd)), j);
      f[i] = fluidI + b * ((fo - fluidI) + even + odd);
      f[o] = fluidO + b * ((fi - fluidO) + even - odd);
    };
    if constexpr (WithFluid) {
      const T fluid0 = relaxPairs<Forced, L, Shifted>(collision, f, m, force, post);
      f[0] = fluid0 + b * ((f[0] - fluid0) + parts.rest());
    } else {
#pragma GCC unroll 9
      for (int q = 0; q < int(L::pairs.size()); ++q) {
        const int i = L::pairs[q], o = L::opposite[i];
        post(i, o, T(f[i]), T(f[o]));  // fluid = f (copies: post writes f)
      }
      f[0] = f[0] + b * parts.rest();
    }
  } else {
    FluidSide<L, T> s;
    fluidSide<L, Collision, Forced, Op, T, Shifted>(collision, f, force, WithFluid, s);
    T omega[Q];
    solidTerm<L, E, Op>(f, s, uSolid, b, omega, j);
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) f[i] = s.fluid[i] + b * (f[i] - s.fluid[i]) + b * omega[i];
  }
}

}  // namespace lbdem::lbm
