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

#include <array>
#include <cstddef>
#include <vector>

#include "cache_lines.h"
#include "collision.h"
#include "lattice.h"
#include "line_kernel.h"
#include "particle_loads.h"
#include "solid_field.h"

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

// Eq. 10 on the covered cells of a solid field, row by row, and the loads they put on the
// disks. The row lists are built from the field by build(); the fluid lines of the update take
// the lanes that rowClaims() leaves.
class ImmersedBoundary {
 public:
  // The solid field (nullptr: none) and the operator; build() lists its cells.
  void set(const SolidField* solids, const ImmersedBoundaryParameters& parameters);
  bool active() const { return solids_ != nullptr; }
  const ImmersedBoundaryParameters& parameters() const { return parameters_; }
  // The field's version (0 without a field): the lists are stale when it changes.
  long version() const { return solids_ ? solids_->version() : 0; }

  // Per row of the lattice: the cache lines with cells covered by one disk (B of eq. 11 per
  // lane) and the cells shared by several disks, from the field as it is now.
  void build(const LatticeLayout& lattice, double tau);

  class RowClaims;
  // The lanes of row y's cache lines that collideRow() writes.
  RowClaims rowClaims(int y) const;

  // Eq. 10 on row y's lines with covered cells, then on its cells shared by several disks; the
  // momentum of each covered cell's solid term taken from its disks into `loads`. The line and
  // cell kernels are instantiated in immersed_boundary.cpp for Bgk and Trt with either
  // equilibrium, forced or not, and both operators.
  template <class Collision, bool Forced, SolidOperator Op, class S>
  void collideRow(const Collision& collision, BasicLattice<D2Q9, S>& lattice, int y,
                  const std::array<double, 2>& force, LoadAccumulator& loads) const {
    collideRow<Collision, Forced, Op>(collision, lattice, y, force, loads, [](std::ptrdiff_t) {});
  }
  // The same in address order: before each of the row's lines with covered cells fluid(start),
  // which collides the row's fluid lines that begin before `start` (fluid(end of the row) after
  // the last), so that the row is one stream.
  template <class Collision, bool Forced, SolidOperator Op, class S, class Fluid>
  void collideRow(const Collision& collision, BasicLattice<D2Q9, S>& lattice, int y,
                  const std::array<double, 2>& force, LoadAccumulator& loads, Fluid&& fluid) const {
    S* __restrict pops[d2q9::Q];
    detail::streamPointers(lattice, pops);
    const auto [fx, fy] = force;
    const std::size_t last = rowSolidLines_[y + 1];
    DiskLanes lanes;
    for (std::size_t s = rowSolidLines_[y]; s < last; ++s) {
      if (s + detail::kPrefetchEntries < last)
        detail::prefetchEntry(solidLines_[s + detail::kPrefetchEntries]);
      fluid(solidLines_[s].start);
      collideLine<Collision, Forced, Op>(collision, solidLines_[s], pops, fx, fy, lanes, loads);
    }
    endDisk(lanes, loads);
    fluid(lattice.index(0, y) + lattice.nx());
    for (std::size_t c = rowBoundary_[y]; c < rowBoundary_[y + 1]; ++c) {
      collideSharedCell<Collision, Forced, Op>(
          collision, solids_->cells()[std::size_t(boundaryCells_[c])], pops, fx, fy, loads);
    }
  }

  // The loads of one update (particle_loads.h): each thread sums each band of rows it takes
  // into threadLoads(t) and ends it with endBand(t, band); sumLoads adds the bands in order
  // into loads().
  void prepareLoads(int maxThreads, int rows) { loads_.prepare(maxThreads, rows, diskCount()); }
  LoadAccumulator& threadLoads(int thread) { return loads_.thread(thread); }
  void endBand(int thread, int band) { loads_.endBand(thread, band); }
  void sumLoads() { loads_.sum(); }
  // Load of the last update on each disk of the field (the disks given to its last build()),
  // from this rank's cells only.
  const std::vector<DiskLoad>& loads() const { return loads_.loads(); }

 private:
  // A cache line of a row that holds cells covered by one disk (eq. 10, any eps), with the
  // row's fluid nodes in them: one SIMD loop with B per lane (0 on fluid lanes, which then
  // collide as in a fluid line). disk: the one disk of all the covered lanes, whose rigid
  // motion gives their solid velocities, or -1 where the line holds several; then each lane's
  // entry (index into the solid field's entries(), -1 where none) gives its solid velocity.
  // allSolid: every stored lane has B = 1 under the NT operator, which then needs no fluid
  // collision.
  // count: the entry stands for that many consecutive whole lines of `disk` at B = 1 (allSolid),
  // which one call collides one after the other (a disk's inside, most of the covered lines of
  // a coarse bed: their setup and their loads' sums are paid once); 1 for any other line.
  struct SolidLine {
    std::ptrdiff_t start;
    int x, y;  // local coordinates of lane 0
    int count;
    unsigned mask;
    bool allSolid;
    // The row's entry of one disk before this one is of the same disk (and image): the loads of
    // both are summed together (DiskLanes).
    bool continues;
    // Bit c: vector c of the line (kVectorDoubles lanes) holds fluid lanes only (B = 0), or
    // inside lanes only (B = 1, NT operator); collideLine gives them the fluid line's or the
    // inside's work alone.
    unsigned char fluidChunks, insideChunks;
    int disk;
    int entry[kLineDoubles];
    double b[kLineDoubles];
  };
  // The momenta of a row's consecutive lines of one disk, summed lane by lane (jyRun: n times
  // line n's y components, n counted from the first line, for the torque), and taken from the
  // disk once, when the row goes on to another disk or ends (endDisk).
  struct alignas(64) DiskLanes {
    double jx[kLineDoubles], jy[kLineDoubles], jyRun[kLineDoubles];
    int disk = -1;
    std::ptrdiff_t start = 0;    // the first line's
    double rx0 = 0.0, ry = 0.0;  // lever arm of its lane 0
    bool resting = false;        // the disk does not move (a fixed bed): u_s = 0
  };
  // Ends the lanes' disk, if any, and begins line's.
  void beginDisk(DiskLanes& lanes, const SolidLine& line, LoadAccumulator& loads) const;
  void endDisk(DiskLanes& lanes, LoadAccumulator& loads) const;
  template <class Collision, bool Forced, SolidOperator Op, class S>
  void collideLine(const Collision& collision, const SolidLine& line, S* const __restrict* pops,
                   double fx, double fy, DiskLanes& lanes, LoadAccumulator& loads) const;
  template <class Collision, bool Forced, SolidOperator Op, class S>
  void collideSharedCell(const Collision& collision, const SolidField::Cell& cell,
                         S* const __restrict* pops, double fx, double fy,
                         LoadAccumulator& loads) const;

  const SolidField* solids_ = nullptr;
  ImmersedBoundaryParameters parameters_;
  double tau_ = 1.0;
  std::vector<SolidLine> solidLines_;
  // Cells covered by several disks (indices into cells()): the general path, one by one.
  std::vector<int> boundaryCells_;
  // Row y's entries of solidLines_ and boundaryCells_ are [row...[y], row...[y + 1]).
  std::vector<std::size_t> rowSolidLines_, rowBoundary_;
  std::size_t diskCount() const { return solids_ ? solids_->disks().size() : 0; }
  LoadSums loads_;

 public:
  // The memory of the lists the update walks (built by build()), in bytes.
  std::size_t listBytes() const {
    return solidLines_.capacity() * sizeof(SolidLine) + boundaryCells_.capacity() * sizeof(int) +
           (rowSolidLines_.capacity() + rowBoundary_.capacity()) * sizeof(std::size_t);
  }
};

// Walks one row's cache lines in increasing start: lanes(start) is the mask of the lanes of the
// line from `start` that collideRow() writes (all of a line with cells covered by one disk, the
// cells shared by several disks in another).
class ImmersedBoundary::RowClaims {
 public:
  unsigned lanes(std::ptrdiff_t start) {
    constexpr std::ptrdiff_t width = std::ptrdiff_t(kLineDoubles);
    while (line_ != lineEnd_ && line_->start + width * line_->count <= start) ++line_;
    while (shared_ != sharedEnd_ && cells_[std::size_t(*shared_)].index < start) ++shared_;
    if (line_ != lineEnd_ && line_->start <= start) return (1u << kLineDoubles) - 1;
    unsigned mask = 0;
    for (; shared_ != sharedEnd_ && cells_[std::size_t(*shared_)].index < start + width;
         ++shared_) {
      mask |= 1u << (cells_[std::size_t(*shared_)].index - start);
    }
    return mask;
  }

 private:
  friend class ImmersedBoundary;
  const SolidLine *line_ = nullptr, *lineEnd_ = nullptr;
  const int *shared_ = nullptr, *sharedEnd_ = nullptr;
  const SolidField::Cell* cells_ = nullptr;
};

inline ImmersedBoundary::RowClaims ImmersedBoundary::rowClaims(int y) const {
  RowClaims claims;
  if (!solids_) return claims;
  claims.line_ = solidLines_.data() + rowSolidLines_[std::size_t(y)];
  claims.lineEnd_ = solidLines_.data() + rowSolidLines_[std::size_t(y) + 1];
  claims.shared_ = boundaryCells_.data() + rowBoundary_[std::size_t(y)];
  claims.sharedEnd_ = boundaryCells_.data() + rowBoundary_[std::size_t(y) + 1];
  claims.cells_ = solids_->cells().data();
  return claims;
}

}  // namespace lbdem::lbm
