#pragma once
// The solid field of the immersed moving boundary (Noble & Torczynski 1998; paper section 2.3,
// Fig. 3): for every lattice cell of this rank's block, the fraction eps covered by each disk
// (2D) or sphere (3D) that touches it, and the local solid velocity V_p + omega x (x_cell - X_p)
// there.
//
// Geometry in lattice units, global coordinates: node (i, j, k) is the centre (i + 1/2,
// j + 1/2, k + 1/2) of the unit cell [i, i + 1] x [j, j + 1] x [k, k + 1] (2D: no k); a disk's
// eps in a cell is the exact area of the disk-square intersection, a sphere's the exact volume
// of the sphere-cube intersection (sphere_overlap.h). Fractions of several particles in one cell
// add; where their sum exceeds 1 each is scaled by 1 / sum, so that the cell is exactly full and
// the force on it is still shared in proportion. Only the cells in each particle's bounding box
// are visited. Across a periodic axis a particle also covers the cells of its periodic image.

#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "decomposition.h"
#include "lattice.h"

namespace lbdem::lbm {

// Whether a Disk is a particle (its solid is inside it) or a container, whose solid is
// everything outside it: Round is a circle in 2D and a sphere in 3D (the outer cylinder of a
// Couette cell, a spherical container); Cylinder is, in 3D, the circle of radius r about
// (x, y) in every layer z, the wall of a column along z (in 2D the same as Round). A container
// moves rigidly like a disk and is not repeated across periodic axes. Fixed is a body at rest
// whose fractions are given cell by cell (setFixedSolid: a bed taken from a scan's voxels); its
// disk only names it (r > 0, its centre the lever arms' origin).
enum class Container { None = 0, Round = 1, Cylinder = 2, Fixed = 3 };

// A disk (2D) or sphere (3D) in lattice units: position in global lattice coordinates,
// velocity in lattice velocity, angular velocity in radians per time step. omega is the
// component about z (counter-clockwise positive, the only one in 2D); a sphere's angular
// velocity is (omegaX, omegaY, omega). z, vz, omegaX and omegaY stay 0 in 2D.
// body >= 0 makes the disk one sphere (disk) of a clump, a rigid body of overlapping spheres
// that share the number: a cell inside several of them is covered by their union, counted once
// (union_overlap.h), as one entry of the body's first sphere in the cell. Each sphere's velocity
// is then the body's rigid motion at its centre and its omega the body's, so that every entry's
// solid velocity is the body's rigid motion at the cell.
struct Disk {
  double x = 0, y = 0, r = 0;
  double vx = 0, vy = 0, omega = 0;
  Container container = Container::None;
  double z = 0, vz = 0;
  double omegaX = 0, omegaY = 0;
  int body = -1;
};

// Exact area of the intersection of the disk of centre (cx, cy) and radius r with the
// rectangle [x0, x1] x [y0, y1].
double diskRectangleOverlap(double cx, double cy, double r, double x0, double y0, double x1,
                            double y1);

class SolidField {
 public:
  // One covered cell: its memory index in the lattice, local coordinates, total fraction
  // (at most 1), and its entries [first, first + count) in entries().
  struct Cell {
    std::ptrdiff_t index;
    int x, y;
    double eps;
    int first, count;
    int z;
  };
  // One particle's share of a covered cell: the particle (index into the vector given to
  // build()), its fraction eps and the solid velocity at the cell centre.
  struct Entry {
    int disk;
    double eps;
    double ux, uy;
    double uz;
  };

  // The decomposition describes the whole domain (its dimension: disks or spheres); lattice
  // gives the block's memory layout (a lattice of either precision, or FluidSolver::layout()).
  SolidField(const Decomposition& decomposition, const LatticeLayout& lattice)
      : decomposition_(decomposition),
        origin_(lattice.index(0, 0, 0)),
        stride_(lattice.stride()),
        strideZ_(lattice.strideZ()) {
    checkBlock(lattice.nx(), lattice.ny(), lattice.nz());
  }
  int dimension() const { return decomposition_.dimension(); }

  // Rebuilds the field from the disks (any disk may be given; those that do not touch this
  // block are skipped cheaply). Incremental: a disk's covered cells and fractions are computed
  // again only when it has moved by more than `tolerance` (lattice units) since they last were,
  // or its radius changed, or the number of disks did; the solid velocities always follow the
  // disks given. tolerance 0 recomputes every disk that moved at all.
  void build(const std::vector<Disk>& disks, double tolerance = 0.0);

  // Covered cells in increasing memory index.
  const std::vector<Cell>& cells() const { return cells_; }
  const std::vector<Entry>& entries() const { return entries_; }

  // The disks of the last build(), and a counter that build() increments when the cells or
  // fractions changed (so that users of the field know when to update what they derive).
  const std::vector<Disk>& disks() const { return disks_; }
  // Where each disk was when its cells were last computed (checkpoints), and a build from
  // those positions with the current disks' motion: the field as it was.
  const std::vector<Disk>& mappedDisks() const { return mapped_; }
  void restore(const std::vector<Disk>& mapped, const std::vector<Disk>& disks);
  long version() const { return version_; }
  // The fractions of the Fixed container, over this rank's block, x + nx (y + ny z) in local
  // coordinates (values in [0, 1]; below 1e-14 is no solid): what a disk of that kind covers
  // from the next build() on. Throws std::invalid_argument for a field of the wrong size or a
  // value outside [0, 1].
  void setFixedSolid(const std::vector<float>& eps);
  // Bytes held: the cells, their entries, the footprints and the layout's work space.
  std::size_t bytes() const;

  // From the centre of particle d to the centre of local cell (x, y, z), through the particle's
  // nearest periodic image (a container is not repeated): the lever arm of the solid velocity
  // V + omega x r there and of the torque the cell's load puts on the particle (z arm 0 in 2D).
  std::array<double, 3> leverArm(const Disk& d, int x, int y, int z = 0) const {
    const Box& box = decomposition_.local();
    double rx = box.x0 + x + 0.5 - d.x, ry = box.y0 + y + 0.5 - d.y;
    double rz = threeD_() ? box.z0 + z + 0.5 - d.z : 0.0;
    if (d.container != Container::None) return {rx, ry, rz};
    if (periodic_(0)) rx -= period_(0) * std::nearbyint(rx / period_(0));
    if (periodic_(1)) ry -= period_(1) * std::nearbyint(ry / period_(1));
    if (threeD_() && periodic_(2)) rz -= period_(2) * std::nearbyint(rz / period_(2));
    return {rx, ry, rz};
  }

  // Total solid fraction of local node (x, y, z), 0 where no particle covers it (a search of
  // the cells: for single nodes; fractionField() for all of them).
  double fraction(int x, int y, int z = 0) const;
  // The same for the whole block, x + nx (y + ny z) (for output).
  std::vector<double> fractionField() const;
  // The same for a part of the block (local coordinates), into out[x + nx (y + ny z)] over the
  // part's own sizes: what a check or a writer reading the block a slab at a time needs.
  void fractions(const Box& part, double* out) const;
  // The covered cells of the layers [first, first + count) along the block's outermost axis (z in
  // 3D, y in 2D): a range of cells(), which are sorted by node (z, then y, then x).
  std::pair<std::vector<Cell>::const_iterator, std::vector<Cell>::const_iterator> layerCells(
      int first, int count) const;

 private:
  bool threeD_() const { return decomposition_.dimension() == 3; }
  bool periodic_(int axis) const { return decomposition_.periodicAxis(axis); }
  double period_(int axis) const { return decomposition_.globalSize(axis); }
  std::ptrdiff_t index(int x, int y, int z) const {
    return origin_ + x + std::ptrdiff_t(y) * stride_ + std::ptrdiff_t(z) * strideZ_;
  }
  void checkBlock(int nx, int ny, int nz);
  const Decomposition& decomposition_;
  std::ptrdiff_t origin_, stride_, strideZ_;
  std::vector<Cell> cells_;
  std::vector<Entry> entries_;
  void computeFootprint(int disk, const Disk& d);
  void mapMoved(const std::vector<Disk>& at);
  void layOutCells();
  void setSolidVelocities();
  // What each disk covers in this block, as of the position it had then (mapped_): runs of
  // consecutive cells x0 .. x0 + n - 1 of one row (local y + ny z), their fractions
  // eps[first, first + n). A sphere or disk meets a row of cells in one run, a container in two.
  struct Run {
    int row, x0, n, first;
  };
  struct Footprint {
    std::vector<Run> runs;
    std::vector<double> eps;
  };
  std::vector<Footprint> footprints_;
  Footprint fixed_;  // setFixedSolid's, which a Fixed container's footprint copies
  // layOutCells()' work space: every disk's runs grouped by row (rowStart_, byRow_), each row's
  // first cell and entry (rowCells_, rowEntries_), and per thread room for a row's runs and a
  // count per x (where runs overlap).
  struct RunRef {
    int disk, run;
  };
  const Run& run(const RunRef& ref) const {
    return footprints_[std::size_t(ref.disk)].runs[std::size_t(ref.run)];
  }
  struct RowScratch {
    RunRef* runs;
    int* x;
  };
  void layOutRow(int row, int y, int z, const RowScratch& scratch);
  void mergeBodies();
  std::vector<int> rowStart_, rowCells_, rowEntries_;
  std::vector<RunRef> byRow_, scratchRuns_;
  std::vector<int> scratchX_;
  std::vector<Disk> mapped_;
  std::vector<int> moved_;   // build()'s disks to map again
  std::vector<Disk> disks_;  // set by build()
  long version_ = 0;         // incremented by build() when the cells changed
};

}  // namespace lbdem::lbm
