#pragma once
// Conditions on the four sides of the rectangular domain. Every condition is applied the same
// way: before the update it writes the incoming populations (Lattice::incoming) that the nodes
// of the first layer will read from beyond the block, so the update has no branch for
// boundaries.
//   Periodic:  the opposite side's outgoing populations (done by the halo exchange).
//   Wall:      half-way bounce-back, f_i(x) = f*_-i(x) + 6 w_i rho_0 (c_i . u_w) for the
//              links that cross the wall (Ladd 1994); u_w = 0 for a resting wall.
//   Pressure,
//   Velocity:  Zou & He (1997) on the first layer of nodes: the unknown incoming populations
//              are the bounced non-equilibrium of the known ones,
//              f_i = f_-i + 6 w_i rho u_n + (c_i . t) (rho u_t - (f_t - f_-t)) / 2,
//              with rho from the prescribed density and u_n = 1 - (S_0 + 2 S_out) / rho, or
//              rho = (S_0 + 2 S_out) / (1 - u_n) from the prescribed velocity.
// Order: walls after the exchange, Zou-He last, so that a Zou-He node beside a wall uses the
// wall's bounced populations and its own reconstruction wins at the corner.

#include <array>

#include "decomposition.h"
#include "lattice.h"

namespace lbdem::lbm {

enum class BoundaryType { Periodic, Wall, Pressure, Velocity };
enum class Profile { Uniform, Parabolic };

// All values in lattice units.
struct SideCondition {
  BoundaryType type = BoundaryType::Wall;
  std::array<double, 2> velocity{0.0, 0.0};  // wall velocity (tangential part), or inlet velocity
  double density = 1.0;                      // Pressure: prescribed density
  Profile profile = Profile::Uniform;        // Velocity: uniform or parabolic (peak = velocity)
};

using SideConditions = std::array<SideCondition, 4>;  // indexed by Side

class Boundaries {
 public:
  Boundaries(const Decomposition& decomposition, const SideConditions& sides);
  void apply(Lattice& lattice) const;
  const SideConditions& sides() const { return sides_; }
  // Changes the condition of one side (e.g. a controlled inlet pressure) between steps.
  void set(Side s, const SideCondition& condition) { sides_[int(s)] = condition; }

  // The prescribed velocity at a node along a side (global along-side index), lattice units.
  std::array<double, 2> inletVelocity(Side s, int alongGlobal) const;

 private:
  void applyWall(Lattice& lattice, Side s) const;
  void applyZouHe(Lattice& lattice, Side s) const;
  const Decomposition& decomposition_;
  SideConditions sides_;
};

}  // namespace lbdem::lbm
