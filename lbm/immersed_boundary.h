#pragma once
// The immersed moving boundary of Noble & Torczynski (1998), paper section 2.3: a node whose
// cell is covered by solid to the fraction eps collides as
//   f_i* = f_i + (1 - B) Omega_i^fluid + sum_p B_p Omega_i^s(V_p)              (paper eq. 10)
// with Omega^fluid the BGK or TRT operator and the weighting
//   B = eps (tau - 1/2) / ((1 - eps) + (tau - 1/2))                          (paper eq. 11)
// or, selectable, B = eps. Several disks in one cell share B in proportion to their fractions,
// B_p = B eps_p / eps. The solid collision operator is either Noble & Torczynski's
//   Omega_i^s = [f_-i - f_-i^eq(rho, u)] - [f_i - f_i^eq(rho, V_s)]
// or the superposition form of Holdych et al. (2004),
//   Omega_i^s = Omega_i^fluid + f_i^eq(rho, V_s) - f_i^eq(rho, u),
// which relaxes the cell towards the equilibrium at the solid velocity. The momentum the solid
// term gives the fluid, sum_i c_i B_p Omega_i^s, is taken from disk p: its hydrodynamic force
// per time step is F_p = -sum over its cells of that sum, and its torque (x - X_p) x F.

namespace lbdem::lbm {

enum class SolidOperator { NobleTorczynski, Superposition };
enum class SolidWeighting { TauDependent, Fraction };

struct ImmersedBoundaryParameters {
  SolidOperator solidOperator = SolidOperator::NobleTorczynski;
  SolidWeighting weighting = SolidWeighting::TauDependent;
};

// B of a cell of solid fraction eps (eq. 11, or eps itself).
inline double solidWeight(SolidWeighting w, double eps, double tau) {
  if (w == SolidWeighting::Fraction) return eps;
  const double t = tau - 0.5;
  return eps * t / ((1.0 - eps) + t);
}

// Hydrodynamic load on one disk in lattice units, summed over this rank's cells.
struct DiskLoad {
  double fx = 0, fy = 0, torque = 0;
};

}  // namespace lbdem::lbm
