#pragma once
// The lattice Boltzmann update of one rank's block for one descriptor L (D2Q9 or D3Q19):
// fused stream-collide in place (the AA pattern, see BasicLattice), side conditions and
// exchange written beforehand, collision operator chosen once per update. The cells covered by
// particles collide by eq. 10 after each row's fluid lines: disks in ImmersedBoundary (2D, its
// SIMD form for D2Q9), spheres in CellBoundary (3D). FluidSolver (fluid_solver.h) chooses L
// once per run.
// Everything here is in lattice units; Units converts at the edges.

#include <array>
#include <functional>
#include <type_traits>
#include <vector>

#include "band_queue.h"
#include "boundary.h"
#include "cell_boundary.h"
#include "collision.h"
#include "decomposition.h"
#include "immersed_boundary.h"
#include "lattice.h"
#include "macroscopic_fields.h"
#include "precision.h"
#include "solid_field.h"

namespace lbdem::lbm {

struct FluidParameters {
  CollisionModel collision = CollisionModel::Bgk;
  // Paper eq. 8, or He & Luo's incompressible equilibrium (descriptor.h), for every node.
  EquilibriumModel equilibrium = EquilibriumModel::Compressible;
  double tau = 0.8;
  double magic = 3.0 / 16.0;             // TRT magic parameter Lambda
  std::array<double, 3> force{0, 0, 0};  // body-force density (Guo), lattice units
  SideConditions sides{};
  // How the populations are stored (precision.h); chosen once per run.
  Precision precision = Precision::Double;
};

// S: double, or float for single-precision populations (precision.h, BasicLattice).
template <class L, class S = double>
class LatticeSolver {
 public:
  LatticeSolver(const Decomposition& decomposition, const FluidParameters& parameters);

  // Sets every node to the equilibrium of (rho, u).
  void initialiseEquilibrium(double rho, const std::array<double, 3>& u);
  // Sets each node to the equilibrium of the given fields (local block).
  void initialiseEquilibrium(const MacroscopicFields& fields);

  // Puts a solid field (disks in 2D, spheres in 3D) on the lattice (nullptr removes it); see
  // FluidSolver.
  void setSolids(const SolidField* solids, const ImmersedBoundaryParameters& parameters);
  const std::vector<DiskLoad>& diskLoads() const { return immersed_.loads(); }
  // The memory of the covered cells' lists and of the fluid lines (bytes; built at the first
  // step after setSolids).
  std::size_t solidPassBytes() const {
    return immersed_.listBytes() + lines_.capacity() * sizeof(Line) +
           rowLines_.capacity() * sizeof(std::size_t);
  }

  void step();
  void computeMoments(MacroscopicFields& out);
  void computeMoments(MacroscopicFields& out, const Box& region);
  double totalMass() const;
  void populations(std::vector<double>& f) const;
  void restorePopulations(const std::vector<double>& f, long stepCount);
  void population(int i, double* values) const;
  void restorePopulations(long stepCount, const std::function<void(int, double*)>& fill);

  long stepCount() const { return steps_; }
  const Decomposition& decomposition() const { return decomposition_; }
  const FluidParameters& parameters() const { return parameters_; }
  const Boundaries& boundaries() const { return boundaries_; }
  void setSide(Side s, const SideCondition& condition) {
    boundaries_.set(s, condition);
    parameters_.sides[int(s)] = condition;
    haloFresh_ = false;
  }
  BasicLattice<L, S>& lattice() { return lattice_; }
  const BasicLattice<L, S>& lattice() const { return lattice_; }

 private:
  static constexpr int Q = L::Q;
  // 3D relaxes the nodes of a line as vector values (line_kernel.h); 2D keeps its per-lane simd
  // loop in double precision (the vector form measured no faster there, AVX2 and AVX-512:
  // docs/performance.md), but not in single, where the per-lane loop over float loads came out
  // a third slower than the vector form (600 x 200 fluid, AVX-512, one thread: 200-220 against
  // 280-300 MLUPS).
  // Whether the lattice stores deviations f_i - w_i (single precision), which the fluid lines
  // collide as they are.
  static constexpr bool kShifted = BasicLattice<L, S>::kShifted;
  static constexpr bool kNodeVectors = L::D == 3 || !std::is_same_v<S, double>;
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
  std::array<double, L::D> force() const;

  const Decomposition& decomposition_;
  FluidParameters parameters_;
  BasicLattice<L, S> lattice_;
  BasicHaloExchange<L, S> halo_;
  Boundaries boundaries_;
  bool haloFresh_ = false;
  long steps_ = 0;

  // The covered cells' collision: ImmersedBoundary in 2D, CellBoundary in 3D.
  std::conditional_t<L::D == 2, ImmersedBoundary, CellBoundary<L>> immersed_;
  long spansVersion_ = -1;
  // The update's cache lines (kAlignment nodes from a multiple of kAlignment) that hold only
  // fluid nodes of a row, with a bit per node set where it is one; `count` consecutive lines of
  // fluid nodes only (mask all ones) are one entry. Row r's entries are
  // [rowLines_[r], rowLines_[r + 1]).
  struct Line {
    std::ptrdiff_t start;
    int count;
    unsigned mask;
  };
  std::vector<Line> lines_;
  std::vector<std::size_t> rowLines_;
  BandQueue bands_;  // the update's bands of rows, handed to the threads
};

extern template class LatticeSolver<D2Q9, double>;
extern template class LatticeSolver<D3Q19, double>;
extern template class LatticeSolver<D2Q9, float>;
extern template class LatticeSolver<D3Q19, float>;

}  // namespace lbdem::lbm
