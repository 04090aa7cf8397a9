#pragma once
// The D2Q9 velocity set (paper eq. 6 and 9) as the 2D-only code reads it (the immersed boundary
// of disks, the 2D tests): components and weights taken from the D2Q9 descriptor.
// Invariant relied on throughout: opposite[i] reverses c[i], and opposite[opposite[i]] == i.

#include <array>

#include "descriptor.h"

namespace lbdem::lbm::d2q9 {

inline constexpr int Q = D2Q9::Q;

namespace detail {
constexpr std::array<int, Q> component(int d) {
  std::array<int, Q> out{};
  for (int i = 0; i < Q; ++i) out[i] = D2Q9::c[i][d];
  return out;
}
}  // namespace detail

inline constexpr std::array<int, Q> cx = detail::component(0);
inline constexpr std::array<int, Q> cy = detail::component(1);
inline constexpr std::array<int, Q> opposite = D2Q9::opposite;

inline constexpr double w0 = D2Q9::w[0];
inline constexpr double w1 = D2Q9::w[1];
inline constexpr double w2 = D2Q9::w[5];
inline constexpr std::array<double, Q> w = D2Q9::w;

// Lattice speed of sound squared, c_s^2 = 1/3 in lattice units.
inline constexpr double cs2 = kCs2;

// Second-order equilibrium (paper eq. 8, or He & Luo's: descriptor.h) in lattice units.
template <EquilibriumModel E = EquilibriumModel::Compressible>
constexpr double equilibrium(int i, double rho, double ux, double uy) {
  const double cu = velocityDot<D2Q9, double>(i, {ux, uy});
  const double uu = ux * ux + uy * uy;
  if constexpr (E == EquilibriumModel::Compressible) {
    return w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * uu);
  } else {
    return w[i] * (rho + (3.0 * cu + 4.5 * cu * cu - 1.5 * uu));
  }
}

}  // namespace lbdem::lbm::d2q9
