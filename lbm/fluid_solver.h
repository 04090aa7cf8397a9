#pragma once
// The D2Q9 fluid solver on one rank's block: fused stream-collide in place (the AA pattern,
// see Lattice), side conditions and exchange written beforehand, collision operator chosen
// once per update; covered cells collide in ImmersedBoundary.
// Everything here is in lattice units; Units converts at the edges.

#include <array>
#include <memory>
#include <vector>

#include "boundary.h"
#include "collision.h"
#include "decomposition.h"
#include "immersed_boundary.h"
#include "lattice.h"
#include "solid_field.h"

namespace lbdem::lbm {

struct FluidParameters {
  CollisionModel collision = CollisionModel::Bgk;
  double tau = 0.8;
  double magic = 3.0 / 16.0;          // TRT magic parameter Lambda
  std::array<double, 2> force{0, 0};  // body-force density (Guo), lattice units
  SideConditions sides{};
};

// Density and velocity of the local block (no halo), node (x, y) at x + y * nx.
struct MacroscopicFields {
  int nx = 0, ny = 0;
  std::vector<double> rho, ux, uy;
  void resize(int nxLocal, int nyLocal);
  std::size_t at(int x, int y) const { return std::size_t(x) + std::size_t(y) * std::size_t(nx); }
};

class FluidSolver {
 public:
  FluidSolver(const Decomposition& decomposition, const FluidParameters& parameters);

  // Sets every node to the equilibrium of (rho, ux, uy).
  void initialiseEquilibrium(double rho, double ux, double uy);
  // Sets each node to the equilibrium of the given fields (local block).
  void initialiseEquilibrium(const MacroscopicFields& fields);

  // Puts a solid field on the lattice (nullptr removes it). The field is read at every step;
  // rebuild it in place when the particles move. Covered cells collide by eq. 10.
  void setSolids(const SolidField* solids, const ImmersedBoundaryParameters& parameters = {});
  // Hydrodynamic load of the last step on each disk of the solid field (the disks given to its
  // last build()), from this rank's cells only: sum over ranks for a disk that spans several.
  const std::vector<DiskLoad>& diskLoads() const { return immersed_.loads(); }

  // Advances one time step.
  void step();

  // Density and velocity at the current time (the moments the next collision will use,
  // boundary nodes included).
  void computeMoments(MacroscopicFields& out);

  // Total mass of the domain (sum of rho over the nodes), reduced over ranks.
  double totalMass() const;

  // The populations of the local block, f[i + Q (x + nx y)] (checkpoints), and their
  // restoration with the step count they belong to.
  void populations(std::vector<double>& f) const;
  void restorePopulations(const std::vector<double>& f, long stepCount);

  long stepCount() const { return steps_; }
  const Decomposition& decomposition() const { return decomposition_; }
  const FluidParameters& parameters() const { return parameters_; }
  const Boundaries& boundaries() const { return boundaries_; }
  // Changes one side's condition from the next step on (same type of condition or another).
  void setSide(Side s, const SideCondition& condition) {
    boundaries_.set(s, condition);
    parameters_.sides[int(s)] = condition;
    haloFresh_ = false;
  }
  Lattice& lattice() { return lattice_; }
  const Lattice& lattice() const { return lattice_; }

 private:
  // Exchange and side conditions: every population the next step reads is then in place.
  void prepareHalo();
  template <class Collision, bool Forced, SolidOperator Op>
  void streamCollide(const Collision& collision);
  template <class Collision, bool Forced>
  void fluidLines(const Collision& collision, std::size_t first, std::size_t last);
  template <class Collision, bool Forced>
  void collideAll(const Collision& collision);
  // Per row: the fluid lines with their masks, and the immersed boundary's lists; rebuilt when
  // the solid field changes.
  void updateSpans();

  const Decomposition& decomposition_;
  FluidParameters parameters_;
  Lattice lattice_;
  HaloExchange halo_;
  Boundaries boundaries_;
  bool haloFresh_ = false;
  long steps_ = 0;

  ImmersedBoundary immersed_;
  long spansVersion_ = -1;
  // The update's cache lines (kAlignment nodes from a multiple of kAlignment) that hold only
  // fluid nodes of a row, with a bit per node set where it is one; `count` consecutive lines of
  // fluid nodes only (mask all ones) are one entry. Row y's entries are
  // [rowLines_[y], rowLines_[y + 1]).
  struct Line {
    std::ptrdiff_t start;
    int count;
    unsigned mask;
  };
  std::vector<Line> lines_;
  std::vector<std::size_t> rowLines_;
};

}  // namespace lbdem::lbm
