#pragma once
// What the lattice tests share: the MPI rank and size, a block periodic on every side, a sphere
// at a point, the rounding of single precision, and the non-uniform starts several tests step
// from.
#include <mpi.h>

#include <cmath>
#include <cstddef>

#include "boundary.h"
#include "decomposition.h"
#include "macroscopic_fields.h"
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

// A 2D start periodic on an nx x ny box: density varying by 1 %, velocities of 0.01-0.03.
inline lbm::MacroscopicFields perturbedState(int nx, int ny) {
  constexpr double pi = 3.14159265358979323846;
  lbm::MacroscopicFields m;
  m.resize(nx, ny);
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const double a = 2 * pi * x / nx, b = 2 * pi * y / ny;
      m.rho[m.at(x, y)] = 1.0 + 0.01 * std::sin(a) * std::cos(2 * b);
      m.ux[m.at(x, y)] = 0.03 * std::sin(b) + 0.01 * std::cos(3 * a);
      m.uy[m.at(x, y)] = 0.02 * std::cos(a + b);
    }
  }
  return m;
}

// Density and velocity varying along every axis of the block of d, in global indices (the same
// field on any decomposition); 2D or 3D as d is.
inline lbm::MacroscopicFields wavyStart(const lbm::Decomposition& d) {
  const lbm::Box& b = d.local();
  lbm::MacroscopicFields m;
  if (d.dimension() == 2) {
    m.resize(b.nx, b.ny);
  } else {
    m.resize(b.nx, b.ny, b.nz);
  }
  for (int z = 0; z < b.nz; ++z) {
    for (int y = 0; y < b.ny; ++y) {
      for (int x = 0; x < b.nx; ++x) {
        const double gx = b.x0 + x, gy = b.y0 + y, gz = b.z0 + z;
        const std::size_t k = m.at(x, y, z);
        m.rho[k] = 1.0 + 2e-3 * std::sin(0.3 * gx + 0.2 * gy) * std::cos(0.45 * gz);
        m.ux[k] = 0.01 * std::cos(0.25 * gy + 0.1 * gz);
        m.uy[k] = 0.01 * std::sin(0.15 * gx) * std::cos(0.3 * gz);
        if (m.threeD()) m.uz[k] = 0.008 * std::sin(0.2 * gx + 0.35 * gy);
      }
    }
  }
  return m;
}

// The start of test_spheres' momentum case on an n[0] x n[1] x n[2] periodic box: a density wave
// along x and a velocity periodic along each axis.
inline lbm::MacroscopicFields spheresCaseStart(const int (&n)[3]) {
  constexpr double pi = 3.14159265358979323846;
  lbm::MacroscopicFields m;
  m.resize(n[0], n[1], n[2]);
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        const std::size_t k = m.at(x, y, z);
        m.rho[k] = 1.0 + 0.002 * std::sin(0.3 * x);
        m.ux[k] = 0.03 * std::sin(2 * pi * y / n[1]);
        m.uy[k] = 0.01 * std::cos(2 * pi * z / n[2]);
        m.uz[k] = 0.02 * std::sin(2 * pi * x / n[0]);
      }
  return m;
}

}  // namespace lbdem::test
