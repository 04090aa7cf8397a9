#pragma once
// A bed taken straight from a scan's voxels (packing.source = "voxels"): the solid of a 3D image
// stack (image_stack.h), binarised at a grey level or taken as each voxel's solid fraction, laid
// on the lattice as the fractions of the partially saturated cells, at rest, with no particles.
//
// Geometry: voxel (i, j, k) is the box [i s_x, (i + 1) s_x] x [j s_y, ...] x [k s_z, ...] in SI,
// the stack's corner at the domain's (0, 0, 0) (the convention of stack_packing.h). A lattice
// cell's solid fraction is the solid volume of the voxels in its box over the box's volume:
// exact for the voxels as boxes, at any ratio of voxel size to dx (several voxels to a cell, or
// several cells to a voxel). Cells beyond the stack are pore.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "case_config.h"

namespace lbdem::coupling {

struct VoxelBed {
  std::array<int, 3> size{};        // voxels along x, y, z
  std::array<double, 3> spacing{};  // [m]
  std::string format;               // the stack's, as image_stack.h names it
  double level = -1;       // the grey level that split solid from pore (as the file stores it), or
                           // -1 where each level is a solid fraction (packing.levels)
  double solidVolume = 0;  // [m^3] of the voxels' solid
  std::vector<float> solid;  // each voxel's solid fraction in [0, 1], i fastest
  std::vector<std::string> warnings;

  std::array<double, 3> extent() const {
    return {size[0] * spacing[0], size[1] * spacing[1], size[2] * spacing[2]};
  }
  // 1 - solid volume / the stack's volume: the scan's porosity.
  double porosity() const {
    const std::array<double, 3> e = extent();
    return 1.0 - solidVolume / (e[0] * e[1] * e[2]);
  }
};

// The stack of config.packing.image, read and made a solid field: binarised (packing.threshold,
// Otsu's where none is given; packing.solid_is_dark) or its levels taken as solid fractions.
// Refuses (InputError naming packing.image or the key) what packing.source = "image" refuses of
// a stack, a stack without solid or without pore, and a stack that reaches beyond the domain by
// more than half a voxel (its voxel size, most likely, is not what the case expects).
VoxelBed readVoxelBed(const CaseConfig& config);

// The solid fraction of the cells [origin, origin + count) (global lattice indices along x, y,
// z) of a lattice of spacing dx [m], x fastest: what SolidField::setFixedSolid takes.
std::vector<float> voxelCellFractions(const VoxelBed& bed, double dx,
                                      const std::array<int, 3>& origin,
                                      const std::array<int, 3>& count);

}  // namespace lbdem::coupling
