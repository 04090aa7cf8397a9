#pragma once
// The fluid of one run on one rank's block: the lattice update of the descriptor the run uses
// (D2Q9 for a 2D decomposition, D3Q19 for a 3D one) in the precision it stores its populations
// in (FluidParameters::precision), chosen once when the solver is made; every call forwards to
// that one LatticeSolver<L, S> (no choice per node). The rest of lbdem talks to the fluid
// through this class and MacroscopicFields, in lattice units.

#include <array>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "lattice_solver.h"

namespace lbdem::lbm {

class FluidSolver {
  // Calls f with the run's LatticeSolver (every branch returns the same type).
  template <class F>
  decltype(auto) visit(F&& f) {
    if (d3_) return f(*d3_);
    if (d3Single_) return f(*d3Single_);
    if (d2Single_) return f(*d2Single_);
    return f(*d2_);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    if (d3_) return f(std::as_const(*d3_));
    if (d3Single_) return f(std::as_const(*d3Single_));
    if (d2Single_) return f(std::as_const(*d2Single_));
    return f(std::as_const(*d2_));
  }

 public:
  FluidSolver(const Decomposition& decomposition, const FluidParameters& parameters);
  ~FluidSolver();
  FluidSolver(const FluidSolver&) = delete;
  FluidSolver& operator=(const FluidSolver&) = delete;

  int dimension() const { return d3_ || d3Single_ ? 3 : 2; }
  // The number of velocities of the run's descriptor (9 or 19).
  int velocities() const { return dimension() == 3 ? D3Q19::Q : D2Q9::Q; }
  Precision precision() const {
    return d2Single_ || d3Single_ ? Precision::Single : Precision::Double;
  }
  // The block's memory layout, the same in either precision (what a SolidField is built on).
  const LatticeLayout& layout() const {
    return visit([](auto& s) -> const LatticeLayout& { return s.lattice(); });
  }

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
  // The stored state one direction at a time, through a buffer of one value per node (a
  // checkpoint written or read without a second copy of the populations): population(i, values)
  // puts and fill(i, values) gives values[x + nx (y + ny z)], for each i in [0, velocities()),
  // the post-collision f*_i of local node (x, y, z) in double precision, and in single
  // precision what the lattice stores, f*_i - w_i (exact as a double, so that restoring the
  // values restores the state bit for bit).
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
  // The 2D lattice in double precision (throws std::logic_error for any other).
  Lattice& lattice();
  const Lattice& lattice() const;
  // The update of descriptor L in storage S (throws std::logic_error when the run uses
  // another).
  template <class L, class S = double>
  LatticeSolver<L, S>& solver() {
    LatticeSolver<L, S>* s = nullptr;
    if constexpr (L::D == 3 && std::is_same_v<S, double>) s = d3_.get();
    if constexpr (L::D == 3 && std::is_same_v<S, float>) s = d3Single_.get();
    if constexpr (L::D == 2 && std::is_same_v<S, double>) s = d2_.get();
    if constexpr (L::D == 2 && std::is_same_v<S, float>) s = d2Single_.get();
    if (!s) throw std::logic_error("FluidSolver: the run's lattice is not the one asked for");
    return *s;
  }

 private:
  const Decomposition& decomposition_;
  std::unique_ptr<LatticeSolver<D2Q9, double>> d2_;
  std::unique_ptr<LatticeSolver<D3Q19, double>> d3_;
  std::unique_ptr<LatticeSolver<D2Q9, float>> d2Single_;
  std::unique_ptr<LatticeSolver<D3Q19, float>> d3Single_;
};

}  // namespace lbdem::lbm
