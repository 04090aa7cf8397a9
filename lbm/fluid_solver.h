#pragma once
// The D2Q9 fluid solver on one rank's block: fused pull stream-collide on two lattices,
// boundaries written into the halo beforehand, collision operator chosen once per sweep.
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
  const std::vector<DiskLoad>& diskLoads() const { return loads_; }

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
  // Exchange and boundaries: the halo then holds what the pull of the next step reads.
  void prepareHalo();
  template <class Collision, bool Forced, SolidOperator Op>
  void sweep(const Collision& collision);
  void pullPointers(const double* __restrict (&in)[d2q9::Q], double* __restrict (&out)[d2q9::Q]);
  template <class Collision, bool Forced>
  void sweepLine(const Collision& collision, std::ptrdiff_t line, unsigned mask);
  template <class Collision, bool Forced, SolidOperator Op>
  void solidCell(const Collision& collision, const SolidField::Cell& cell,
                 std::vector<DiskLoad>& loads);
  struct InteriorSpan;
  void interiorSweep(const InteriorSpan& span, DiskLoad& load);
  template <class Collision, bool Forced>
  void collideAll(const Collision& collision);
  // Per row: the fluid lines with their masks, the runs of fully covered cells and the other
  // covered cells; rebuilt when the solid field changes.
  void updateSpans();

  const Decomposition& decomposition_;
  FluidParameters parameters_;
  Lattice lattice_;
  HaloExchange halo_;
  Boundaries boundaries_;
  bool haloFresh_ = false;
  long steps_ = 0;

  const SolidField* solids_ = nullptr;
  ImmersedBoundaryParameters ibParameters_;
  long spansVersion_ = -1;
  // The fluid sweep's cache lines (kAlignment nodes from a multiple of kAlignment) that hold
  // fluid nodes of a row, with a bit per node set where it is one; row y's lines are
  // [rowLines_[y], rowLines_[y + 1]).
  struct Line {
    std::ptrdiff_t start;
    unsigned mask;
  };
  std::vector<Line> lines_;
  std::vector<std::size_t> rowLines_;
  // Runs of cells wholly inside one disk (eps = 1, one entry, so B = 1), which the NT operator
  // updates without the fluid collision, in a vectorised loop: post_i = f_-i - feq_-i(rho, u)
  // + feq_i(rho, u_s). The other covered cells (boundaryCells_, indices into cells()) take the
  // general path.
  struct InteriorSpan {
    std::ptrdiff_t begin, end;  // memory indices, one row
    int x, y;                   // local coordinates of begin
    int disk;
  };
  std::vector<InteriorSpan> interiorSpans_;
  std::vector<int> boundaryCells_;
  std::vector<std::size_t> rowInterior_, rowBoundary_;  // per row, like rowLines_
  std::vector<DiskLoad> loads_;
  std::vector<std::vector<DiskLoad>> threadLoads_;  // per OpenMP thread, reused every step
};

}  // namespace lbdem::lbm
