#pragma once
// The immersed moving boundary (eq. 10 and 11, immersed_boundary.h) for any descriptor: what
// the 3D lattice uses for spheres. The 2D update keeps ImmersedBoundary, its hand-written form
// for D2Q9, whose results the 2D suite was verified with; on D2Q9 this class computes the same
// collision (tests/lbm/test_cell_boundary.cpp compares the two to round-off).
//
// Structure as in 2D: per row, the cache lines (kBlock nodes) that hold cells covered by one
// particle each are claimed whole from the fluid lines and collide here as vector values
// (solid_collision.h with B per lane: 0 on the line's fluid lanes, which then leave exactly as
// from the fluid collision), after the row's fluid lines; the cells shared by several particles
// are claimed one by one and collide cell by cell, eq. 10 with each particle's share
// B_p = B eps_p / eps. The momentum of each solid term is taken from its particle with the
// torque r x j.

#include <array>
#include <cstddef>
#include <vector>

#include "collision.h"
#include "immersed_boundary.h"
#include "lattice.h"
#include "line_kernel.h"
#include "particle_loads.h"
#include "solid_collision.h"
#include "solid_field.h"

namespace lbdem::lbm {

template <class L>
class CellBoundary {
 public:
  static constexpr int Q = L::Q;
  using Force = std::array<double, L::D>;

  void set(const SolidField* solids, const ImmersedBoundaryParameters& parameters) {
    solids_ = solids;
    parameters_ = parameters;
    loads_.clear();
  }
  bool active() const { return solids_ != nullptr; }
  const ImmersedBoundaryParameters& parameters() const { return parameters_; }
  long version() const { return solids_ ? solids_->version() : 0; }

  // Per row of the lattice: its lines with cells covered by one particle each (B per lane) and
  // its cells shared by several, from the field as it is now.
  void build(const BasicLattice<L>& lattice, double tau) {
    const int rows = lattice.rows();
    lines_.clear();
    shared_.clear();
    rowLines_.assign(std::size_t(rows) + 1, 0);
    rowShared_.assign(std::size_t(rows) + 1, 0);
    if (!solids_) return;
    const auto& cells = solids_->cells();
    const bool nobleTorczynski = parameters_.solidOperator == SolidOperator::NobleTorczynski;
    std::size_t c = 0;
    for (int r = 0; r < rows; ++r) {
      rowLines_[std::size_t(r)] = lines_.size();
      rowShared_[std::size_t(r)] = shared_.size();
      const std::ptrdiff_t rowBegin = lattice.rowStart(r), rowEnd = rowBegin + lattice.nx();
      const int y = r % lattice.ny(), z = r / lattice.ny();
      for (std::ptrdiff_t start = rowBegin / kBlock * kBlock; start < rowEnd; start += kBlock) {
        if (c == cells.size() || cells[c].index >= start + kBlock) continue;  // fluid only
        SolidLine line{};
        line.start = start;
        line.x = int(start - rowBegin);
        line.y = y;
        line.z = z;
        line.allSolid = nobleTorczynski;
        line.particle = -2;  // none yet
        for (int l = 0; l < kBlock; ++l) {
          line.entry[l] = -1;
          line.b[l] = 0.0;
          const std::ptrdiff_t k = start + l;
          if (k < rowBegin || k >= rowEnd) continue;
          if (c < cells.size() && cells[c].index == k) {
            const SolidField::Cell& cell = cells[c];
            if (cell.count > 1) {
              shared_.push_back({c, solidWeight(parameters_.weighting, cell.eps, tau)});
              ++c;
              continue;
            }
            line.entry[l] = cell.first;
            line.b[l] = solidWeight(parameters_.weighting, cell.eps, tau);
            const int particle = solids_->entries()[std::size_t(cell.first)].disk;
            line.particle = line.particle == -2 || line.particle == particle ? particle : -1;
            ++c;
          }
          line.mask |= 1u << l;
          line.allSolid = line.allSolid && line.b[l] == 1.0;
        }
        if (line.particle != -2) lines_.push_back(line);
      }
    }
    rowLines_[std::size_t(rows)] = lines_.size();
    rowShared_[std::size_t(rows)] = shared_.size();
  }

  // Walks row r's cache lines in increasing start: lanes(start) is the mask of the lanes of the
  // line from `start` that collideRow() writes (all of a line with covered cells, the shared
  // cells in another).
  class RowClaims {
   public:
    unsigned lanes(std::ptrdiff_t start) {
      while (line_ != lineEnd_ && line_->start < start) ++line_;
      while (shared_ != sharedEnd_ && cells_[shared_->cell].index < start) ++shared_;
      if (line_ != lineEnd_ && line_->start == start) return detail::kFullLine;
      unsigned mask = 0;
      for (; shared_ != sharedEnd_ && cells_[shared_->cell].index < start + kBlock; ++shared_)
        mask |= 1u << (cells_[shared_->cell].index - start);
      return mask;
    }

   private:
    friend class CellBoundary;
    const typename CellBoundary::SolidLine *line_ = nullptr, *lineEnd_ = nullptr;
    const typename CellBoundary::SharedCell *shared_ = nullptr, *sharedEnd_ = nullptr;
    const SolidField::Cell* cells_ = nullptr;
  };
  RowClaims rowClaims(int r) const {
    RowClaims claims;
    if (!solids_) return claims;
    claims.line_ = lines_.data() + rowLines_[std::size_t(r)];
    claims.lineEnd_ = lines_.data() + rowLines_[std::size_t(r) + 1];
    claims.shared_ = shared_.data() + rowShared_[std::size_t(r)];
    claims.sharedEnd_ = shared_.data() + rowShared_[std::size_t(r) + 1];
    claims.cells_ = solids_->cells().data();
    return claims;
  }

  // Eq. 10 on row r's lines with covered cells, then on its shared cells, their solid terms'
  // momentum taken from the particles into `loads`.
  template <class Collision, bool Forced, SolidOperator Op>
  void collideRow(const Collision& collision, BasicLattice<L>& lattice, int r, const Force& force,
                  std::vector<DiskLoad>& loads) const {
    const double* __restrict in[Q];
    double* __restrict out[Q];
    detail::pullPointers(lattice, in, out);
    const std::size_t first = rowLines_[std::size_t(r)], last = rowLines_[std::size_t(r) + 1];
    for (std::size_t n = first; n < last; ++n) {
      // A line of covered cells only is no fluid line, so it is not in cache: prefetch
      // kAhead lines ahead.
      if (n + kAhead < last) {
#pragma GCC unroll 19
        for (int i = 0; i < Q; ++i) {
          __builtin_prefetch(in[i] + lines_[n + kAhead].start, 0, 0);
          __builtin_prefetch(out[i] + lines_[n + kAhead].start, 1, 0);
        }
      }
      const SolidLine& line = lines_[n];
      if (line.allSolid) {
        collideLine<Collision, Forced, Op, false>(collision, line, in, out, force, loads);
      } else {
        collideLine<Collision, Forced, Op, true>(collision, line, in, out, force, loads);
      }
    }
    for (std::size_t c = rowShared_[std::size_t(r)]; c < rowShared_[std::size_t(r) + 1]; ++c)
      collideCell<Collision, Forced, Op>(collision, shared_[c], in, out, force, loads);
  }

  void prepareLoads(int maxThreads) { loads_.prepare(maxThreads); }
  std::vector<DiskLoad>& threadLoads(int thread) { return loads_.thread(thread, count()); }
  void sumLoads(int threads) { loads_.sum(threads, count()); }
  const std::vector<DiskLoad>& loads() const { return loads_.loads(); }

 private:
  static constexpr int kBlock = detail::kBlock;
  static constexpr std::size_t kAhead = 2;
  std::size_t count() const { return solids_ ? solids_->disks().size() : 0; }

  // A cache line of a row with cells covered by one particle each, and the row's fluid nodes in
  // it (B = 0). particle: the one particle of all its covered lanes, or -1 where there are
  // several; entry: each lane's entry in the solid field (its solid velocity), -1 where none.
  // mask: the lanes written (the row's, less its shared cells). allSolid: every written lane
  // has B = 1 under the NT operator.
  struct SolidLine {
    std::ptrdiff_t start;
    int x, y, z;  // local coordinates of lane 0
    unsigned mask;
    bool allSolid;
    int particle;
    int entry[kBlock];
    alignas(64) double b[kBlock];
  };
  // A cell shared by several particles (index into the field's cells) and its B.
  struct SharedCell {
    std::size_t cell;
    double b;
  };

  template <class Collision, bool Forced, SolidOperator Op, bool WithFluid>
  void collideLine(const Collision& collision, const SolidLine& line,
                   const double* const __restrict* in, double* const __restrict* out,
                   const Force& force, std::vector<DiskLoad>& loads) const {
    using detail::kVectorDoubles;
    using detail::NodeVector;
    const auto& entries = solids_->entries();
    alignas(64) double us[L::D][kBlock];
    for (int l = 0; l < kBlock; ++l) {
      const int e = line.entry[l];
      const SolidField::Entry* entry = e >= 0 ? &entries[std::size_t(e)] : nullptr;
      us[0][l] = entry ? entry->ux : 0.0;
      us[1][l] = entry ? entry->uy : 0.0;
      if constexpr (L::D == 3) us[2][l] = entry ? entry->uz : 0.0;
    }
    const bool whole = line.mask == detail::kFullLine;
    alignas(64) double tile[Q][kBlock];
    alignas(64) double j[L::D][kBlock];
    for (int h = 0; h < kBlock; h += kVectorDoubles) {
      NodeVector f[Q];
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i) f[i] = detail::loadNodes(in[i] + line.start + h);
      std::array<NodeVector, L::D> uSolid, jv;
      for (int d = 0; d < L::D; ++d) uSolid[d] = detail::loadNodes(us[d] + h);
      const NodeVector b = detail::loadNodes(line.b + h);
      collideSolid<L, Collision, Forced, Op, WithFluid>(collision, f, b, uSolid, force, jv);
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i)
        detail::storeNodes(whole ? out[i] + line.start + h : tile[i] + h, f[i]);
      for (int d = 0; d < L::D; ++d) detail::storeNodes(j[d] + h, jv[d]);
    }
    if (!whole) {
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i) detail::maskedLine(out[i] + line.start, tile[i], line.mask);
    }
    // Loads: each covered lane's momentum taken from its particle, with the torque r x j (the
    // lanes of a line share their particle's nearest image: lane l's arm is lane 0's + l x).
    const auto& particles = solids_->disks();
    int current = -1;
    std::array<double, 3> arm0{};
    for (int l = 0; l < kBlock; ++l) {
      const int e = line.entry[l];
      if (e < 0) continue;
      const int p = line.particle >= 0 ? line.particle : entries[std::size_t(e)].disk;
      if (p != current) {
        current = p;
        arm0 = solids_->leverArm(particles[std::size_t(p)], line.x, line.y, line.z);
      }
      const double rx = arm0[0] + l, ry = arm0[1], rz = arm0[2];
      DiskLoad& load = loads[std::size_t(p)];
      load.fx -= j[0][l];
      load.fy -= j[1][l];
      load.torque -= rx * j[1][l] - ry * j[0][l];
      if constexpr (L::D == 3) {
        load.fz -= j[2][l];
        load.torqueX -= ry * j[2][l] - rz * j[1][l];
        load.torqueY -= rz * j[0][l] - rx * j[2][l];
      }
    }
  }

  template <class Collision, bool Forced, SolidOperator Op>
  void collideCell(const Collision& collision, const SharedCell& shared,
                   const double* const __restrict* in, double* const __restrict* out,
                   const Force& force, std::vector<DiskLoad>& loads) const {
    const SolidField::Cell& cell = solids_->cells()[shared.cell];
    const auto& entries = solids_->entries();
    const auto& particles = solids_->disks();
    const std::ptrdiff_t k = cell.index;
    double f[Q];
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) f[i] = in[i][k];
    // The fluid part is shared by the cell's particles (its collision skipped where B = 1 under
    // the NT operator); each particle's share B_p = B eps_p / eps of its solid term is added.
    const double b = shared.b;
    FluidSide<L, double> s;
    fluidSide<L, Collision, Forced, Op>(collision, f, force, b < 1.0, s);
    double post[Q];
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) post[i] = f[i] + (1.0 - b) * (s.fluid[i] - f[i]);
    for (int e = cell.first; e < cell.first + cell.count; ++e) {
      const SolidField::Entry& entry = entries[std::size_t(e)];
      const double bp = b * entry.eps / cell.eps;
      double omega[Q];
      std::array<double, L::D> j{};
      solidTerm<L, Collision::kEquilibrium, Op>(f, s, solidVelocity(entry), bp, omega, j);
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i) post[i] += bp * omega[i];
      const Disk& particle = particles[std::size_t(entry.disk)];
      const std::array<double, 3> arm = solids_->leverArm(particle, cell.x, cell.y, cell.z);
      DiskLoad& load = loads[std::size_t(entry.disk)];
      load.fx -= j[0];
      load.fy -= j[1];
      load.torque -= arm[0] * j[1] - arm[1] * j[0];
      if constexpr (L::D == 3) {
        load.fz -= j[2];
        load.torqueX -= arm[1] * j[2] - arm[2] * j[1];
        load.torqueY -= arm[2] * j[0] - arm[0] * j[2];
      }
    }
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) out[i][k] = post[i];
  }

  static std::array<double, L::D> solidVelocity(const SolidField::Entry& e) {
    if constexpr (L::D == 3) {
      return {e.ux, e.uy, e.uz};
    } else {
      return {e.ux, e.uy};
    }
  }

  const SolidField* solids_ = nullptr;
  ImmersedBoundaryParameters parameters_;
  std::vector<SolidLine> lines_;
  std::vector<SharedCell> shared_;
  // Row r's entries of lines_ and shared_ are [row...[r], row...[r + 1]).
  std::vector<std::size_t> rowLines_, rowShared_;
  LoadSums loads_;
};

}  // namespace lbdem::lbm
