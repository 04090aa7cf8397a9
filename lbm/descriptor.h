#pragma once
// Lattice descriptors: the velocity sets the solver is written against. Everything that
// depends on the stencil (storage, streaming, collision, halo exchange, side conditions) takes
// the descriptor as a template parameter, chosen once per run from the case's dimension.
//   D:        spatial dimension (velocities always carry three components; c[i][2] = 0 in 2D)
//   Q:        number of velocities, 0 at rest
//   c, w:     velocities and weights, sum w = 1, sum w c c = c_s^2 I with c_s^2 = 1/3
//   opposite: c[opposite[i]] = -c[i], opposite[opposite[i]] = i
//   pairs:    one direction i of each pair (i, opposite[i]), i != 0 (the paired collisions)
// The tests check these invariants for every descriptor (tests/lbm/test_stencil.cpp).

#include <array>

namespace lbdem::lbm {

// The D2Q9 velocity set (paper eq. 6 and 9): 1-4 along the axes (E, N, W, S), 5-8 along the
// diagonals (NE, NW, SW, SE).
struct D2Q9 {
  static constexpr int D = 2;
  static constexpr int Q = 9;
  static constexpr const char* name = "D2Q9";
  static constexpr std::array<std::array<int, 3>, Q> c = {{{0, 0, 0},
                                                           {1, 0, 0},
                                                           {0, 1, 0},
                                                           {-1, 0, 0},
                                                           {0, -1, 0},
                                                           {1, 1, 0},
                                                           {-1, 1, 0},
                                                           {-1, -1, 0},
                                                           {1, -1, 0}}};
  static constexpr std::array<double, Q> w = {4.0 / 9,  1.0 / 9,  1.0 / 9,  1.0 / 9, 1.0 / 9,
                                              1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
  static constexpr std::array<int, Q> opposite = {0, 3, 4, 1, 2, 7, 8, 5, 6};
  static constexpr std::array<int, (Q - 1) / 2> pairs = {1, 2, 5, 6};
};

// The D3Q19 velocity set (d'Humieres et al. 2002): 1-3 along +x, +y, +z and 4-6 against them,
// 7-12 the face diagonals with a positive component first, 13-18 their opposites
// (opposite[i] = i + 3 on the axes, i + 6 on the diagonals).
struct D3Q19 {
  static constexpr int D = 3;
  static constexpr int Q = 19;
  static constexpr const char* name = "D3Q19";
  static constexpr std::array<std::array<int, 3>, Q> c = {{{0, 0, 0},
                                                           {1, 0, 0},
                                                           {0, 1, 0},
                                                           {0, 0, 1},
                                                           {-1, 0, 0},
                                                           {0, -1, 0},
                                                           {0, 0, -1},
                                                           {1, 1, 0},
                                                           {-1, 1, 0},
                                                           {1, 0, 1},
                                                           {-1, 0, 1},
                                                           {0, 1, 1},
                                                           {0, -1, 1},
                                                           {-1, -1, 0},
                                                           {1, -1, 0},
                                                           {-1, 0, -1},
                                                           {1, 0, -1},
                                                           {0, -1, -1},
                                                           {0, 1, -1}}};
  static constexpr std::array<double, Q> w = {1.0 / 3,  1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18,
                                              1.0 / 18, 1.0 / 18, 1.0 / 36, 1.0 / 36, 1.0 / 36,
                                              1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36,
                                              1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
  static constexpr std::array<int, Q> opposite = {0,  4,  5,  6, 1, 2, 3,  13, 14, 15,
                                                  16, 17, 18, 7, 8, 9, 10, 11, 12};
  static constexpr std::array<int, (Q - 1) / 2> pairs = {1, 2, 3, 7, 8, 9, 10, 11, 12};
};

// Lattice speed of sound squared, c_s^2 = 1/3 in lattice units, for every descriptor here.
inline constexpr double kCs2 = 1.0 / 3.0;

// a . b over the descriptor's dimensions, summed from the first component on (the same
// expression a hand-written a_x b_x + a_y b_y is, so 2D results do not depend on the form).
template <class L, class A, class B>
[[gnu::always_inline]] constexpr auto dot(const A& a, const B& b) {
  auto s = a[0] * b[0];
  for (int d = 1; d < L::D; ++d) s += a[d] * b[d];
  return s;
}

// c_i . u for velocity i of the descriptor. Its components are -1, 0 or 1, so the terms are u's
// components added or subtracted in order: the value dot(c[i], u) has (to the sign of a zero),
// without the products 0 * u_d, which the compiler must keep (u_d could be infinite) and which
// cost the update's unrolled loops, where c_i is a constant, a multiply-add a direction per zero
// component (a fifth of a 3D node's arithmetic).
template <class L, class T>
[[gnu::always_inline]] constexpr T velocityDot(int i, std::array<T, L::D> u) {
  T s{};
  bool started = false;
#pragma GCC unroll 3
  for (int d = 0; d < L::D; ++d) {
    const int c = L::c[i][d];
    if (c == 0) continue;
    if (started) {
      s = c > 0 ? s + u[d] : s - u[d];
    } else {
      s = c > 0 ? u[d] : -u[d];
    }
    started = true;
  }
  return s;
}

// The equilibrium a run uses, chosen once per run (the update is a template on it):
//   Compressible:   paper eq. 8, f_i^eq = w_i rho (1 + 3 c_i.u + 9/2 (c_i.u)^2 - 3/2 u.u), with
//                   u = j / rho;
//   Incompressible: He & Luo (1997), f_i^eq = w_i [rho + rho0 (3 c_i.u + 9/2 (c_i.u)^2 - 3/2 u.u)],
//                   with u = j / rho0 and rho0 = 1: the density carries only the pressure, which
//                   removes the O(Ma^2) density error of the steady momentum balance.
enum class EquilibriumModel { Compressible, Incompressible };

// The density that multiplies the velocity terms of the equilibrium and divides the momentum:
// rho itself, or rho0 = 1. By value: a reference here made the 2D per-lane simd loops scalar.
template <EquilibriumModel E, class T>
[[gnu::always_inline]] constexpr T momentumDensity(T rho) {
  if constexpr (E == EquilibriumModel::Compressible) {
    return rho;
  } else {
    return T{} + 1.0;
  }
}

// Second-order equilibrium of direction i, lattice units.
template <class L, EquilibriumModel E = EquilibriumModel::Compressible>
constexpr double equilibrium(int i, double rho, const std::array<double, 3>& u) {
  const double cu = dot<L>(L::c[i], u);
  const double uu = dot<L>(u, u);
  if constexpr (E == EquilibriumModel::Compressible) {
    return L::w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * uu);
  } else {
    return L::w[i] * (rho + (3.0 * cu + 4.5 * cu * cu - 1.5 * uu));
  }
}

// The same with the model chosen at run time (initial states, not the update).
template <class L>
double equilibrium(EquilibriumModel e, int i, double rho, const std::array<double, 3>& u) {
  return e == EquilibriumModel::Compressible
             ? equilibrium<L, EquilibriumModel::Compressible>(i, rho, u)
             : equilibrium<L, EquilibriumModel::Incompressible>(i, rho, u);
}

}  // namespace lbdem::lbm
