#pragma once
// Velocity sets of the advection-diffusion lattice (a passive solute carried by the flow): the
// nearest neighbours only, which is all a scalar needs (its equilibrium is linear in u).
//   D, Q, c, opposite, pairs as in descriptor.h;
//   w:   sum w = 1, sum w c c = cs2 I, with cs2 = (1 - w_0) / D the lattice's own c_s^2;
//        every moving direction has the same weight.
//   pairs: +x, +y (, +z) in axis order (the solver relies on it: pair a is along axis a).
// The tests check these invariants (tests/lbm/test_advection_diffusion.cpp).

#include <array>

namespace lbdem::lbm {

// D2Q5: rest, then +x, +y, -x, -y; w_0 = 1/3, c_s^2 = 1/3.
struct D2Q5 {
  static constexpr int D = 2;
  static constexpr int Q = 5;
  static constexpr const char* name = "D2Q5";
  static constexpr std::array<std::array<int, 3>, Q> c = {
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}};
  static constexpr std::array<double, Q> w = {1.0 / 3, 1.0 / 6, 1.0 / 6, 1.0 / 6, 1.0 / 6};
  static constexpr double cs2 = 1.0 / 3;
  static constexpr std::array<int, Q> opposite = {0, 3, 4, 1, 2};
  static constexpr std::array<int, (Q - 1) / 2> pairs = {1, 2};
};

// D3Q7: rest, then +x, +y, +z, -x, -y, -z; w_0 = 1/4, c_s^2 = 1/4.
struct D3Q7 {
  static constexpr int D = 3;
  static constexpr int Q = 7;
  static constexpr const char* name = "D3Q7";
  static constexpr std::array<std::array<int, 3>, Q> c = {
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}}};
  static constexpr std::array<double, Q> w = {1.0 / 4, 1.0 / 8, 1.0 / 8, 1.0 / 8,
                                              1.0 / 8, 1.0 / 8, 1.0 / 8};
  static constexpr double cs2 = 1.0 / 4;
  static constexpr std::array<int, Q> opposite = {0, 4, 5, 6, 1, 2, 3};
  static constexpr std::array<int, (Q - 1) / 2> pairs = {1, 2, 3};
};

}  // namespace lbdem::lbm
