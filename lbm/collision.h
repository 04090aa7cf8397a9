#pragma once
// Collision operators, chosen once per update (the update is a template on the operator) and
// applied to the Q post-streaming populations of one node, for any descriptor (descriptor.h).
//   BGK: single relaxation time tau (paper eq. 7).
//   TRT: two relaxation times (Ginzburg, Verhaeghe & d'Humieres 2008), omega+ = 1/tau sets the
//        viscosity and omega- follows from the magic parameter
//        Lambda = (1/omega+ - 1/2)(1/omega- - 1/2); Lambda = 3/16 puts half-way bounce-back
//        walls exactly mid-link for Poiseuille flow, whatever tau.
// Body force: Guo, Zheng & Shi (2002), u = (sum f c + F/2) / rho and the source term
//   S_i = w_i [3 (c_i - u) + 9 (c_i . u) c_i] . F, scaled by (1 - omega/2); for TRT its
//   symmetric and antisymmetric parts are scaled by (1 - omega+/2) and (1 - omega-/2).
// Both work on the pairs (i, -i): c_-i . u = -c_i . u, so each pair's equilibrium is a shared
// even part plus and minus an odd part (half the arithmetic of one direction at a time).
// The equilibrium (paper eq. 8, or He & Luo's incompressible one: descriptor.h) is a template
// parameter of the operator, and the moments follow it (u = j / rho or j / rho0).
// The 2D overloads (Moments, fx, fy) are what the immersed boundary of disks calls. The value
// type T is a double (one node) or a NodeVector (several nodes of a line at once, the 3D
// update: line_kernel.h).
// Shifted (moments and relax): the values are the deviations d_i = f_i - w_i that a
// single-precision lattice stores (lattice.h), collided as they are: rho = 1 + sum d_i, j is
// the same sum (sum w_i c_i = 0), and d_i relaxes towards f_i^eq - w_i, the equilibrium's part
// without c_i taking 1 / rho (compressible) or 1 (incompressible) less. A fluid line then
// converts what it loads and stores and adds and takes away no w_i: 2 Q operations per node
// fewer.

#include <array>
#include <utility>

#include "d2q9.h"
#include "descriptor.h"

namespace lbdem::lbm {

enum class CollisionModel { Bgk, Trt };

// Zeroth and first moments of the populations, with Guo's half-force shift.
template <class L, class T = double>
struct LatticeMoments {
  T rho;
  std::array<T, L::D> u;
};

namespace detail {

// The moments as sums over the pairs (i, -i) in balanced trees: rho = f_0 + sum (f_i + f_-i),
// j_d = sum c_i,d (f_i - f_-i). The additions of a level are independent, so a node's chain from
// its loads to u is 4 additions deep in 2D and 5 in 3D, not 8 and 18 as running sums are (the
// AVX2 update, whose 16 registers hold fewer nodes in flight, waited on that chain), and the
// pair differences serve every component (2D: 16 additions, 3D: 39, for 18 and 45).
template <int N, class T>
[[gnu::always_inline]] inline T treeSum(const T* v) {
  if constexpr (N == 1) {
    return v[0];
  } else {
    return treeSum<N / 2>(v) + treeSum<N - N / 2>(v + N / 2);
  }
}

// The pairs that j_d sums: +(k + 1) or -(k + 1) for pair k of L::pairs where c_i,d is 1 or -1.
template <class L, int d>
constexpr int momentTermCount() {
  int n = 0;
  for (int i : L::pairs) n += L::c[i][d] != 0;
  return n;
}
template <class L, int d>
constexpr std::array<int, momentTermCount<L, d>()> momentTerms() {
  std::array<int, momentTermCount<L, d>()> terms{};
  int n = 0;
  for (int k = 0; k < int(L::pairs.size()); ++k) {
    const int c = L::c[L::pairs[k]][d];
    if (c != 0) terms[n++] = c > 0 ? k + 1 : -(k + 1);
  }
  return terms;
}
// Terms [lo, lo + n) of j_d over the pair differences, times the sign of term lo (so that a
// subtree whose second half has the other sign subtracts it and no term is negated).
template <class L, int d, int lo, int n, class T>
[[gnu::always_inline]] inline T signedTree(const T (&diff)[L::pairs.size()]) {
  constexpr auto terms = momentTerms<L, d>();
  if constexpr (n == 1) {
    return diff[(terms[lo] > 0 ? terms[lo] : -terms[lo]) - 1];
  } else {
    constexpr int half = n / 2;
    const T left = signedTree<L, d, lo, half>(diff);
    const T right = signedTree<L, d, lo + half, n - half>(diff);
    if constexpr ((terms[lo] > 0) == (terms[lo + half] > 0)) {
      return left + right;
    } else {
      return left - right;
    }
  }
}
template <class L, int d, class T>
[[gnu::always_inline]] inline T momentComponent(const T (&diff)[L::pairs.size()]) {
  constexpr auto terms = momentTerms<L, d>();
  const T sum = signedTree<L, d, 0, int(terms.size())>(diff);
  if constexpr (terms[0] > 0) {
    return sum;
  } else {
    return -sum;
  }
}

template <class L, EquilibriumModel E, bool Shifted, class T, std::size_t... d>
[[gnu::always_inline]] inline LatticeMoments<L, T> momentsOf(const T (&f)[L::Q],
                                                             const std::array<double, L::D>& force,
                                                             std::index_sequence<d...>) {
  constexpr int P = int(L::pairs.size());
  T sums[P + 1], diff[P];
  sums[0] = f[0];
#pragma GCC unroll 9
  for (int k = 0; k < P; ++k) {
    const int i = L::pairs[k], o = L::opposite[i];
    sums[k + 1] = f[i] + f[o];
    diff[k] = f[i] - f[o];
  }
  const T rho = Shifted ? treeSum<P + 1>(sums) + 1.0 : treeSum<P + 1>(sums);
  if constexpr (E == EquilibriumModel::Compressible) {
    const T inv = 1.0 / rho;
    return {rho, {(momentComponent<L, int(d)>(diff) + 0.5 * force[d]) * inv...}};
  } else {
    return {rho, {momentComponent<L, int(d)>(diff) + 0.5 * force[d]...}};
  }
}

}  // namespace detail

template <class L, EquilibriumModel E = EquilibriumModel::Compressible, class T = double,
          bool Shifted = false>
[[gnu::always_inline]] inline LatticeMoments<L, T> moments(const T (&f)[L::Q],
                                                           const std::array<double, L::D>& force) {
  return detail::momentsOf<L, E, Shifted, T>(f, force, std::make_index_sequence<L::D>{});
}

// The 2D moments as the disks' code reads them.
struct Moments {
  double rho, ux, uy;
};

template <EquilibriumModel E = EquilibriumModel::Compressible>
[[gnu::always_inline]] inline Moments moments(const double (&f)[d2q9::Q], double fx = 0.0,
                                              double fy = 0.0) {
  const LatticeMoments<D2Q9> m = moments<D2Q9, E, double>(f, {fx, fy});
  return {m.rho, m.u[0], m.u[1]};
}

// A collision's result handed over pair by pair: pair(i, -i, post_i, post_-i) for each pair
// (i, -i) of the descriptor; returns post_0 (eq. 10's NT lines combine it with their solid term,
// solid_collision.h). relax() itself stays one plain loop over f, the form the 2D update's
// per-lane simd loops vectorise (they also turn scalar when a helper there takes a per-lane
// value by reference: a 4 x slower 2D bed, measured).
template <bool Forced, class L, bool Shifted = false, class Collision, class T, class Pair>
[[gnu::always_inline]] inline T relaxPairs(const Collision& collision, const T (&f)[L::Q],
                                           const LatticeMoments<L, T>& m,
                                           const std::array<double, L::D>& force, Pair&& pair) {
  T post[L::Q];
#pragma GCC unroll 19
  for (int i = 0; i < L::Q; ++i) post[i] = f[i];
  collision.template relax<Forced, L, T, Shifted>(post, m, force);
#pragma GCC unroll 9
  for (int k = 0; k < int(L::pairs.size()); ++k) {
    const int i = L::pairs[k];
    pair(i, L::opposite[i], post[i], post[L::opposite[i]]);
  }
  return post[0];
}

template <EquilibriumModel E = EquilibriumModel::Compressible>
struct Bgk {
  static constexpr EquilibriumModel kEquilibrium = E;
  double omega;  // 1 / tau

  explicit Bgk(double tau) : omega(1.0 / tau) {}

  template <bool Forced, class L, class T = double, bool Shifted = false>
  [[gnu::always_inline]] void relax(T (&f)[L::Q], const LatticeMoments<L, T>& m,
                                    const std::array<double, L::D>& force) const {
    const T uu = dot<L>(m.u, m.u);
    const T uf = dot<L>(m.u, force);
    const double sourceScale = 1.0 - 0.5 * omega;
    // f_i <- (1 - omega) f_i + omega f_i^eq, with omega w_i folded into the equilibrium's
    // factor (omega w_i rho, or omega w_i for He & Luo's): a pair takes 2 additions fewer than
    // f_i += omega (f_i^eq - f_i) (the AVX2 2D fluid 8-15 % faster: docs/performance.md).
    const double keep = 1.0 - omega;
    constexpr bool compressible = E == EquilibriumModel::Compressible;
    // The equilibrium's part without c_i: w_i rho (1 - 3/2 u.u), or w_i (rho - 3/2 u.u); less
    // w_i when the values are deviations (Shifted).
    T base;
    if constexpr (!Shifted) {
      base = compressible ? T(1.0 - 1.5 * uu) : T(m.rho - 1.5 * uu);
    } else {
      base = compressible ? T((1.0 - 1.5 * uu) - 1.0 / m.rho) : T((m.rho - 1.0) - 1.5 * uu);
    }
    const auto scale = [&](double weight) {
      if constexpr (compressible) {
        return T((omega * weight) * m.rho);
      } else {
        return T{} + omega * weight;
      }
    };
    f[0] = keep * f[0] + scale(L::w[0]) * base;
    if constexpr (Forced) f[0] += sourceScale * L::w[0] * (-3.0 * uf);
#pragma GCC unroll 9
    for (int k = 0; k < int(L::pairs.size()); ++k) {
      const int i = L::pairs[k];
      const int o = L::opposite[i];
      const T cu = velocityDot<L>(i, m.u);
      const T even = scale(L::w[i]) * (base + 4.5 * cu * cu);
      const T odd = scale(3.0 * L::w[i]) * cu;
      f[i] = keep * f[i] + (even + odd);
      f[o] = keep * f[o] + (even - odd);
      if constexpr (Forced) {
        const double cf = dot<L>(L::c[i], force);
        const T sEven = sourceScale * L::w[i] * (9.0 * cu * cf - 3.0 * uf);
        const double sOdd = sourceScale * L::w[i] * 3.0 * cf;
        f[i] += sEven + sOdd;
        f[o] += sEven - sOdd;
      }
    }
  }

  template <bool Forced>
  [[gnu::always_inline]] void relax(double (&f)[d2q9::Q], const Moments& m, double fx,
                                    double fy) const {
    relax<Forced, D2Q9, double>(f, LatticeMoments<D2Q9>{m.rho, {m.ux, m.uy}}, {fx, fy});
  }
};

template <EquilibriumModel E = EquilibriumModel::Compressible>
struct Trt {
  static constexpr EquilibriumModel kEquilibrium = E;
  double omegaPlus;   // 1 / tau, sets the viscosity
  double omegaMinus;  // from the magic parameter

  Trt(double tau, double magic)
      : omegaPlus(1.0 / tau), omegaMinus(1.0 / (0.5 + magic / (tau - 0.5))) {}

  template <bool Forced, class L, class T = double, bool Shifted = false>
  [[gnu::always_inline]] void relax(T (&f)[L::Q], const LatticeMoments<L, T>& m,
                                    const std::array<double, L::D>& force) const {
    const T uu = dot<L>(m.u, m.u);
    const T uf = dot<L>(m.u, force);
    const double sp = 1.0 - 0.5 * omegaPlus;
    const double sm = 1.0 - 0.5 * omegaMinus;
    constexpr bool compressible = E == EquilibriumModel::Compressible;
    // The symmetric equilibrium less w_i when the values are deviations (Shifted): its 1 (of
    // rho (1 + ...)) less 1 / rho, or its rho less 1.
    T one{}, rho = m.rho;
    if constexpr (Shifted) {
      one = compressible ? T(1.0 - 1.0 / m.rho) : T{} + 1.0;
      rho = compressible ? m.rho : T(m.rho - 1.0);
    }
    {
      T feq;
      if constexpr (compressible && Shifted) {
        feq = L::w[0] * m.rho * (one - 1.5 * uu);
      } else if constexpr (compressible) {
        feq = L::w[0] * m.rho * (1.0 - 1.5 * uu);
      } else if constexpr (Shifted) {
        feq = L::w[0] * (rho - 1.5 * uu);
      } else {
        feq = L::w[0] * (m.rho - 1.5 * uu);
      }
      f[0] += omegaPlus * (feq - f[0]);
      if constexpr (Forced) f[0] += sp * L::w[0] * (-3.0 * uf);
    }
#pragma GCC unroll 9
    for (int k = 0; k < int(L::pairs.size()); ++k) {
      const int i = L::pairs[k];
      const int o = L::opposite[i];
      const T cu = velocityDot<L>(i, m.u);
      T eqPlus, eqMinus;
      if constexpr (compressible) {
        eqPlus = Shifted ? T(L::w[i] * m.rho * (one + 4.5 * cu * cu - 1.5 * uu))
                         : T(L::w[i] * m.rho * (1.0 + 4.5 * cu * cu - 1.5 * uu));
        eqMinus = L::w[i] * m.rho * 3.0 * cu;
      } else {
        eqPlus = Shifted ? T(L::w[i] * (rho + (4.5 * cu * cu - 1.5 * uu)))
                         : T(L::w[i] * (m.rho + (4.5 * cu * cu - 1.5 * uu)));
        eqMinus = L::w[i] * 3.0 * cu;
      }
      const T fPlus = 0.5 * (f[i] + f[o]);
      const T fMinus = 0.5 * (f[i] - f[o]);
      T dPlus = omegaPlus * (eqPlus - fPlus);
      T dMinus = omegaMinus * (eqMinus - fMinus);
      if constexpr (Forced) {
        const double cf = dot<L>(L::c[i], force);
        dPlus += sp * L::w[i] * (9.0 * cu * cf - 3.0 * uf);
        dMinus += sm * L::w[i] * 3.0 * cf;
      }
      f[i] += dPlus + dMinus;
      f[o] += dPlus - dMinus;
    }
  }

  template <bool Forced>
  [[gnu::always_inline]] void relax(double (&f)[d2q9::Q], const Moments& m, double fx,
                                    double fy) const {
    relax<Forced, D2Q9, double>(f, LatticeMoments<D2Q9>{m.rho, {m.ux, m.uy}}, {fx, fy});
  }
};

}  // namespace lbdem::lbm
