#pragma once
// The solid field of the immersed moving boundary (Noble & Torczynski 1998; paper section 2.3,
// Fig. 3): for every lattice cell of this rank's block, the area fraction eps covered by each
// disk that touches it, and the local solid velocity V_p + omega x (x_cell - X_p) there.
//
// Geometry in lattice units, global coordinates: node (i, j) is the centre (i + 1/2, j + 1/2)
// of the unit cell [i, i + 1] x [j, j + 1]; a disk's eps in a cell is the exact area of the
// disk-square intersection. Fractions of several disks in one cell add; where their sum
// exceeds 1 each is scaled by 1 / sum, so that the cell is exactly full and the force on it is
// still shared in proportion. Only the cells in each disk's bounding box are visited. Across a
// periodic axis a disk also covers the cells of its periodic image.

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "decomposition.h"
#include "lattice.h"

namespace lbdem::lbm {

// A disk in lattice units (position in global lattice coordinates, velocity in lattice
// velocity, angular velocity in radians per time step, counter-clockwise positive).
struct Disk {
  double x = 0, y = 0, r = 0;
  double vx = 0, vy = 0, omega = 0;
  // A circular container: the solid is everything outside the circle (e.g. the outer cylinder
  // of a Couette cell); it moves rigidly like a disk and is not repeated across periodic axes.
  bool container = false;
};

// Exact area of the intersection of the disk of centre (cx, cy) and radius r with the
// rectangle [x0, x1] x [y0, y1].
double diskRectangleOverlap(double cx, double cy, double r, double x0, double y0, double x1,
                            double y1);

class SolidField {
 public:
  // One covered cell: its memory index in the Lattice, local coordinates, total fraction
  // (at most 1), and its entries [first, first + count) in entries().
  struct Cell {
    std::ptrdiff_t index;
    int x, y;
    double eps;
    int first, count;
  };
  // One disk's share of a covered cell: the disk (index into the vector given to build()),
  // its fraction eps and the solid velocity at the cell centre.
  struct Entry {
    int disk;
    double eps;
    double ux, uy;
  };

  // globalNx, globalNy and periodic describe the whole domain; lattice gives the block's
  // memory layout.
  SolidField(const Decomposition& decomposition, const Lattice& lattice);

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

  // From the centre of disk d to the centre of local cell (x, y), through the disk's nearest
  // periodic image (a container is not repeated): the lever arm of the solid velocity
  // V + omega x r there and of the torque the cell's load puts on the disk.
  std::array<double, 2> leverArm(const Disk& d, int x, int y) const {
    const Box& box = decomposition_.local();
    double rx = box.x0 + x + 0.5 - d.x, ry = box.y0 + y + 0.5 - d.y;
    if (d.container) return {rx, ry};
    const std::array<bool, 2> periodic = decomposition_.periodic();
    const double px = decomposition_.globalNx(), py = decomposition_.globalNy();
    if (periodic[0]) rx -= px * std::nearbyint(rx / px);
    if (periodic[1]) ry -= py * std::nearbyint(ry / py);
    return {rx, ry};
  }

  // Total solid fraction of local node (x, y), 0 where no disk covers it.
  double fraction(int x, int y) const;
  // The same for the whole block, x + nx * y (for output).
  std::vector<double> fractionField() const;

 private:
  const Decomposition& decomposition_;
  const Lattice& lattice_;
  std::vector<Cell> cells_;
  std::vector<Entry> entries_;
  std::vector<int> cellOf_;  // per local node: index into cells_, or -1
  void computeFootprint(int disk, const Disk& d);
  void layOutCells();
  void setSolidVelocities();
  // What each disk covers in this block, as of the position it had then (mapped_).
  struct Covered {
    int node;  // x + nx * y
    double eps;
  };
  std::vector<std::vector<Covered>> footprints_;
  std::vector<Disk> mapped_;
  std::vector<Disk> disks_;  // set by build()
  long version_ = 0;         // incremented by build() when the cells changed
};

}  // namespace lbdem::lbm
