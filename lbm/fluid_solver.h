#pragma once
// The fluid of one run on one rank's block: the lattice update of the descriptor the run uses
// (D2Q9 for a 2D decomposition, D3Q19 for a 3D one), chosen once when the solver is made;
// every call forwards to that one LatticeSolver<L> (no choice per node). The rest of lbdem
// talks to the fluid through this class and MacroscopicFields, in lattice units.

#include <array>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "lattice_solver.h"

namespace lbdem::lbm {

class FluidSolver {
  // Calls f with the run's LatticeSolver (both branches return the same type).
  template <class F>
  decltype(auto) visit(F&& f) {
    if (d3_) return f(*d3_);
    return f(*d2_);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    if (d3_) return f(std::as_const(*d3_));
    return f(std::as_const(*d2_));
  }

 public:
  FluidSolver(const Decomposition& decomposition, const FluidParameters& parameters);
  ~FluidSolver();
  FluidSolver(const FluidSolver&) = delete;
  FluidSolver& operator=(const FluidSolver&) = delete;

  int dimension() const { return d3_ ? 3 : 2; }
  // The number of velocities of the run's descriptor (9 or 19).
  int velocities() const { return d3_ ? D3Q19::Q : D2Q9::Q; }

  // Sets every node to the equilibrium of (rho, u).
  void initialiseEquilibrium(double rho, double ux, double uy, double uz = 0.0) {
    visit([&](auto& s) { s.initialiseEquilibrium(rho, {ux, uy, uz}); });
  }
  // Sets each node to the equilibrium of the given fields (local block).
  void initialiseEquilibrium(const MacroscopicFields& fields) {
    visit([&](auto& s) { s.initialiseEquilibrium(fields); });
  }

  // Puts a solid field on the lattice (nullptr removes it): disks on a 2D lattice, spheres on a
  // 3D one. The field is read at every step; rebuild it in place when the particles move.
  // Covered cells collide by eq. 10.
  void setSolids(const SolidField* solids, const ImmersedBoundaryParameters& parameters = {}) {
    visit([&](auto& s) { s.setSolids(solids, parameters); });
  }
  // Hydrodynamic load of the last step on each particle of the solid field (the particles given
  // to its last build()), from this rank's cells only: sum over ranks for one that spans several.
  const std::vector<DiskLoad>& diskLoads() const {
    return visit([](auto& s) -> const std::vector<DiskLoad>& { return s.diskLoads(); });
  }

  // The memory of the update's lists of covered cells and fluid lines, bytes (this rank's).
  std::size_t solidPassBytes() const {
    return visit([](auto& s) { return s.solidPassBytes(); });
  }

  // Advances one time step.
  void step() {
    visit([](auto& s) { s.step(); });
  }
  // Density and velocity at the current time (the moments the next collision will use,
  // boundary nodes included).
  void computeMoments(MacroscopicFields& out) {
    visit([&](auto& s) { s.computeMoments(out); });
  }
  // The moments of the nodes of a part of the block (local coordinates: a slab of layers, the
  // layer along a side), into out sized to it (3D fields on a 3D lattice whatever the part's
  // thickness); what a check or a writer needs a part at a time, without a field of the whole
  // block. Collective the first time after a step (the halo exchange): every rank calls it then,
  // with an empty part if it has none.
  void computeMoments(MacroscopicFields& out, const Box& region) {
    visit([&](auto& s) { s.computeMoments(out, region); });
  }
  // Total mass of the domain (sum of rho over the nodes), reduced over ranks.
  double totalMass() const {
    return visit([](auto& s) { return s.totalMass(); });
  }
  // The populations of the local block, f[i + Q (x + nx (y + ny z))] (checkpoints), and their
  // restoration with the step count they belong to.
  void populations(std::vector<double>& f) const {
    visit([&](auto& s) { s.populations(f); });
  }
  void restorePopulations(const std::vector<double>& f, long stepCount) {
    visit([&](auto& s) { s.restorePopulations(f, stepCount); });
  }
  // The same one direction at a time, through a buffer of one value per node (a checkpoint
  // written or read without a second copy of the populations): population(i, values) puts and
  // fill(i, values) gives values[x + nx (y + ny z)], the post-collision f*_i of local node
  // (x, y, z), for each i in [0, velocities()).
  void population(int i, double* values) const {
    visit([&](auto& s) { s.population(i, values); });
  }
  void restorePopulations(long stepCount, const std::function<void(int, double*)>& fill) {
    visit([&](auto& s) { s.restorePopulations(stepCount, fill); });
  }

  long stepCount() const {
    return visit([](auto& s) { return s.stepCount(); });
  }
  const Decomposition& decomposition() const { return decomposition_; }
  const FluidParameters& parameters() const {
    return visit([](auto& s) -> const FluidParameters& { return s.parameters(); });
  }
  const Boundaries& boundaries() const {
    return visit([](auto& s) -> const Boundaries& { return s.boundaries(); });
  }
  // Changes one side's condition from the next step on (same type of condition or another).
  void setSide(Side s, const SideCondition& condition) {
    visit([&](auto& solver) { solver.setSide(s, condition); });
  }
  // The 2D lattice (throws std::logic_error for a 3D solver).
  Lattice& lattice();
  const Lattice& lattice() const;
  // The update of descriptor L (throws std::logic_error when the run uses the other one).
  template <class L>
  LatticeSolver<L>& solver() {
    if constexpr (L::D == 3) {
      if (!d3_) throw std::logic_error("FluidSolver: the run's lattice is D2Q9, not D3Q19");
      return *d3_;
    } else {
      if (!d2_) throw std::logic_error("FluidSolver: the run's lattice is D3Q19, not D2Q9");
      return *d2_;
    }
  }

 private:
  const Decomposition& decomposition_;
  std::unique_ptr<LatticeSolver<D2Q9>> d2_;
  std::unique_ptr<LatticeSolver<D3Q19>> d3_;
};

}  // namespace lbdem::lbm
