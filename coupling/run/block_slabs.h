#pragma once
// The moments of a rank's block a slab at a time: a few layers along the outermost axis (z in
// 3D, y in 2D) of about kSlabNodes nodes, so that a check that reads every node holds the
// moments of one slab, not of the whole block, beside the lattice.

#include <algorithm>
#include <cstddef>
#include <utility>

#include "fluid_solver.h"
#include "macroscopic_fields.h"

namespace lbdem::coupling {

inline constexpr long kSlabNodes = 1L << 12;

// Calls fn(m, region, offset) for each slab of the local block in order: m the moments of the
// slab `region` (local coordinates; m.at(x, y, z) for node (region.x0 + x, region.y0 + y,
// region.z0 + z)) and offset its first node in the block's order x + nx (y + ny z), which the
// slab's nodes then follow. Collective: the first moments after a step exchange the halo, so
// every rank makes that call, with an empty region, before its slabs (which are then local).
template <class Fn>
void forEachSlab(lbm::FluidSolver& solver, Fn&& fn) {
  const lbm::Box& box = solver.decomposition().local();
  const bool threeD = solver.dimension() == 3;
  lbm::MacroscopicFields m;
  solver.computeMoments(m, lbm::Box{0, 0, 0, 0, 0, 0});
  const int layers = threeD ? box.nz : box.ny;
  const long perLayer = threeD ? long(box.nx) * box.ny : long(box.nx);
  const int step = int(std::max(1L, kSlabNodes / std::max(1L, perLayer)));
  for (int first = 0; first < layers; first += step) {
    const int count = std::min(step, layers - first);
    const lbm::Box region = threeD ? lbm::Box{0, 0, box.nx, box.ny, first, count}
                                   : lbm::Box{0, first, box.nx, count, 0, 1};
    solver.computeMoments(m, region);
    fn(std::as_const(m), region, std::size_t(first) * std::size_t(perLayer));
  }
}

// The first layer of the local block along a side of the domain (local coordinates), empty
// where the block does not touch that side.
inline lbm::Box sideLayer(const lbm::Decomposition& d, lbm::Side side) {
  if (!d.touches(side)) return lbm::Box{0, 0, 0, 0, 0, 0};
  const lbm::Box& box = d.local();
  lbm::Box layer{0, 0, box.nx, box.ny, 0, box.nz};
  const int axis = lbm::axisOf(side);
  const int first = lbm::endOf(side) < 0 ? 0 : box.size(axis) - 1;
  if (axis == 0) layer.x0 = first, layer.nx = 1;
  if (axis == 1) layer.y0 = first, layer.ny = 1;
  if (axis == 2) layer.z0 = first, layer.nz = 1;
  return layer;
}

}  // namespace lbdem::coupling
