#pragma once
// Conditions on the sides of the rectangular domain (four in 2D, six faces in 3D). Every
// condition is applied the same way: before the update it writes the incoming populations
// (BasicLattice::incoming) that the nodes of the first layer will read from beyond the block,
// so the update has no branch for boundaries.
//   Periodic:  the opposite side's outgoing populations (done by the halo exchange).
//   Wall:      half-way bounce-back, f_i(x) = f*_-i(x) + 6 w_i rho_0 (c_i . u_w) for the
//              links that cross the wall (Ladd 1994); u_w = 0 for a resting wall.
//   Pressure,
//   Velocity:  Zou & He (1997) on the first layer of nodes, in the form Hecht & Harting (2010)
//              give for D3Q19: the unknown incoming populations (c_i . n = 1, n the inward
//              normal) are the bounced non-equilibrium of the known ones,
//                f_i = f_-i + 6 w_i rho u_n + sum_t (c_i . t) (rho u_t - S_t) / 2,
//              summed over the tangential axes t, with S_t = sum of (c_j . t) f_j over the
//              directions in the face (c_j . n = 0), rho from the prescribed density and
//              u_n = 1 - (S_0 + 2 S_out) / rho, or rho = (S_0 + 2 S_out) / (1 - u_n) from the
//              prescribed velocity (S_0: the populations in the face, S_out: those leaving);
//              with the incompressible equilibrium rho u becomes rho0 u (descriptor.h):
//              u_n = rho - (S_0 + 2 S_out), rho = S_0 + 2 S_out + u_n.
//              The tangential term is Hecht-Harting's N_t correction for the D2Q9 and D3Q19
//              weights (edge directions, w = 1/36); a pressure face has u_t = 0.
// Edges and corners: walls after the exchange, Zou-He last, so that a Zou-He node beside a
// wall uses the wall's bounced populations for the links that cross the wall and its own
// reconstruction wins for the links that cross both (the wall's tangential velocity is then
// the face's, zero on a pressure face).

#include <array>

#include "decomposition.h"
#include "lattice.h"

namespace lbdem::lbm {

enum class BoundaryType { Periodic, Wall, Pressure, Velocity };
enum class Profile { Uniform, Parabolic };

// All values in lattice units.
struct SideCondition {
  BoundaryType type = BoundaryType::Wall;
  std::array<double, 3> velocity{0.0, 0.0, 0.0};  // wall velocity (tangential), or inlet velocity
  double density = 1.0;                           // Pressure: prescribed density
  // Velocity: uniform, or parabolic (peak = velocity; in 3D the product of the two profiles
  // across the face).
  Profile profile = Profile::Uniform;
};

using SideConditions = std::array<SideCondition, kSides>;  // indexed by Side

class Boundaries {
 public:
  // The Zou-He closures follow the run's equilibrium (its momentum j = rho u or rho0 u).
  Boundaries(const Decomposition& decomposition, const SideConditions& sides,
             EquilibriumModel equilibrium = EquilibriumModel::Compressible);
  template <class L, class S>
  void apply(BasicLattice<L, S>& lattice) const;
  const SideConditions& sides() const { return sides_; }
  // Changes the condition of one side (e.g. a controlled inlet pressure) between steps.
  void set(Side s, const SideCondition& condition) { sides_[int(s)] = condition; }

  // The prescribed velocity at a node of a side (global indices along the face's first and
  // second tangential axes, in x, y, z order), lattice units.
  std::array<double, 3> inletVelocity(Side s, int alongGlobal, int acrossGlobal = 0) const;

 private:
  template <class L, class S>
  void applyWall(BasicLattice<L, S>& lattice, Side s) const;
  template <class L, class S>
  void applyZouHe(BasicLattice<L, S>& lattice, Side s) const;
  const Decomposition& decomposition_;
  SideConditions sides_;
  EquilibriumModel equilibrium_;
};

}  // namespace lbdem::lbm
