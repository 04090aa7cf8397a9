#pragma once
// What the lattice tests share: the MPI rank and size, a block periodic on every side, a sphere
// at a point, and the rounding of single precision.
#include <mpi.h>

#include "boundary.h"
#include "solid_field.h"

namespace lbdem::test {

inline int worldRank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

inline int worldSize() {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

// Every side periodic (the fluid's side conditions).
inline lbm::SideConditions periodicSides() {
  lbm::SideConditions s;
  for (auto& side : s) side.type = lbm::BoundaryType::Periodic;
  return s;
}

inline lbm::Disk sphere(double x, double y, double z, double r) {
  lbm::Disk d;
  d.x = x;
  d.y = y;
  d.z = z;
  d.r = r;
  return d;
}

// The largest rounding error of a float, relative: half a unit in the last place of a 24-bit
// significand (single-precision populations, lbm/precision.h).
inline constexpr double kHalfUlp = 0x1p-24;

// Single precision rounds every population to float where it is stored, once a step: each by
// at most 2^-24 of itself, so that the mass (the sum of the stored values, the populations
// nonnegative in the solute tests) changes by at most 2^-24 of itself per step from the
// rounding, T 2^-24 over T steps, if every rounding erred the same way by its most. Rounding to
// nearest errs either way, and the solute tests' drift is 0.1 to 7 % of T 2^-24 (most where the
// field is nearly uniform and changes slowly: there the same values round alike step after
// step, the errors no longer independent); a rounding toward zero would drift by about half of
// it. The bound the tests take: a quarter of T 2^-24.
inline double singleDriftBound(long steps) { return double(steps) * kHalfUlp / 4; }

}  // namespace lbdem::test
