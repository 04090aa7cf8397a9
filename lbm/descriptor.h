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

// Second-order equilibrium (paper eq. 8) of direction i, lattice units.
template <class L>
constexpr double equilibrium(int i, double rho, const std::array<double, 3>& u) {
  const double cu = dot<L>(L::c[i], u);
  const double uu = dot<L>(u, u);
  return L::w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * uu);
}

}  // namespace lbdem::lbm
