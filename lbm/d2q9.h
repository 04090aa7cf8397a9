#pragma once
// The D2Q9 velocity set (paper eq. 6 and 9): direction 0 at rest, 1-4 along the axes
// (E, N, W, S), 5-8 along the diagonals (NE, NW, SW, SE).
// Invariant relied on throughout: opposite[i] reverses c[i], and opposite[opposite[i]] == i.

#include <array>

namespace lbdem::lbm::d2q9 {

inline constexpr int Q = 9;

inline constexpr std::array<int, Q> cx = {0, 1, 0, -1, 0, 1, -1, -1, 1};
inline constexpr std::array<int, Q> cy = {0, 0, 1, 0, -1, 1, 1, -1, -1};
inline constexpr std::array<int, Q> opposite = {0, 3, 4, 1, 2, 7, 8, 5, 6};

inline constexpr double w0 = 4.0 / 9.0;
inline constexpr double w1 = 1.0 / 9.0;
inline constexpr double w2 = 1.0 / 36.0;
inline constexpr std::array<double, Q> w = {w0, w1, w1, w1, w1, w2, w2, w2, w2};

// Lattice speed of sound squared, c_s^2 = 1/3 in lattice units.
inline constexpr double cs2 = 1.0 / 3.0;

// Second-order equilibrium (paper eq. 8) in lattice units.
inline constexpr double equilibrium(int i, double rho, double ux, double uy) {
  const double cu = cx[i] * ux + cy[i] * uy;
  const double uu = ux * ux + uy * uy;
  return w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * uu);
}

}  // namespace lbdem::lbm::d2q9
