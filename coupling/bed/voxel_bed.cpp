#include "voxel_bed.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "bed_builder.h"
#include "image_stack.h"
#include "stack_packing.h"

namespace lbdem::coupling {

namespace {

std::string show(double v) { return fmt::format("{:.6g}", v); }

// The voxels a run of cells meets along one axis: for cell c, the voxels
// [first[c], first[c + 1]) of `voxel`, each with the length it shares with the cell over dx.
struct AxisOverlaps {
  std::vector<int> first, voxel;
  std::vector<double> weight;
};

AxisOverlaps axisOverlaps(int origin, int count, double dx, double spacing, int voxels) {
  AxisOverlaps o;
  o.first.reserve(std::size_t(count) + 1);
  for (int c = 0; c < count; ++c) {
    o.first.push_back(int(o.voxel.size()));
    const double lo = (origin + c) * dx, hi = lo + dx;
    const int v0 = std::max(0, int(std::floor(lo / spacing)));
    const int v1 = std::min(voxels, int(std::ceil(hi / spacing)));
    for (int v = v0; v < v1; ++v) {
      const double shared = std::min(hi, (v + 1) * spacing) - std::max(lo, v * spacing);
      if (shared <= 0.0) continue;
      o.voxel.push_back(v);
      o.weight.push_back(shared / dx);
    }
  }
  o.first.push_back(int(o.voxel.size()));
  return o;
}

}  // namespace

VoxelBed readVoxelBed(const CaseConfig& config) {
  const auto& pk = config.packing;
  const ImagePackingOptions o = imageOptions(pk);
  GreyVolume volume = readImageStack(pk.image);
  VoxelBed bed;
  bed.size = volume.size;
  bed.format = volume.format;
  bed.spacing = stackSpacing(volume, o, bed.warnings);

  const auto& d = config.domain;
  const double domain[3] = {d.width, d.height, d.depth};
  const char* keys[3] = {"width", "height", "depth"};
  const std::array<double, 3> extent = bed.extent();
  for (int a = 0; a < 3; ++a) {
    if (extent[a] > domain[a] + 0.5 * bed.spacing[a])
      throw InputError(
          pk.image, "image",
          fmt::format("the stack is {} voxels of {} m along {} ({} m), beyond the domain "
                      "(domain.{} = {} m): crop the stack, or check its voxel size "
                      "(packing.pixel_size)",
                      bed.size[a], show(bed.spacing[a]), "xyz"[a], show(extent[a]), keys[a],
                      show(domain[a])));
  }

  // The levels with the solid bright, then the solid fraction of each voxel, in place.
  std::vector<float>& s = volume.grey;
  if (pk.solidIsDark)
    for (float& x : s) x = 1.0f - x;
  double solid = 0.0;
  if (pk.levels == VoxelLevels::Threshold) {
    const double level = stackSolidLevel(s, o);
    bed.level = pk.solidIsDark ? 1.0 - level : level;
    for (float& x : s) {
      x = x > level ? 1.0f : 0.0f;
      solid += x;
    }
  } else {
    for (const float x : s) solid += x;
  }
  const double voxels = double(s.size());
  const std::string side = pk.solidIsDark ? "dark" : "bright";
  if (solid == 0.0)
    throw InputError(
        pk.image, "image",
        fmt::format("no solid: no voxel of the {} phase{} (packing.solid_is_dark "
                    "says which phase is solid)",
                    side, bed.level >= 0 ? " beyond the threshold " + show(bed.level) : ""));
  if (solid == voxels)
    throw InputError(
        pk.image, "image",
        fmt::format("no pore: every voxel is of the {} phase{}, all solid "
                    "(packing.solid_is_dark says which phase is solid)",
                    side, bed.level >= 0 ? " beyond the threshold " + show(bed.level) : ""));
  bed.solidVolume = solid * bed.spacing[0] * bed.spacing[1] * bed.spacing[2];
  bed.solid = std::move(s);
  return bed;
}

std::vector<float> voxelCellFractions(const VoxelBed& bed, double dx,
                                      const std::array<int, 3>& origin,
                                      const std::array<int, 3>& count) {
  AxisOverlaps axes[3];
  for (int a = 0; a < 3; ++a)
    axes[a] = axisOverlaps(origin[a], count[a], dx, bed.spacing[a], bed.size[a]);
  const std::size_t nx = std::size_t(count[0]), ny = std::size_t(count[1]);
  std::vector<float> out(nx * ny * std::size_t(count[2]), 0.0f);
  const std::size_t sx = std::size_t(bed.size[0]), sxy = sx * std::size_t(bed.size[1]);
#pragma omp parallel for schedule(dynamic)
  for (int z = 0; z < count[2]; ++z) {
    const AxisOverlaps &ax = axes[0], &ay = axes[1], &az = axes[2];
    for (int y = 0; y < count[1]; ++y) {
      float* row = out.data() + nx * (std::size_t(y) + ny * std::size_t(z));
      for (int x = 0; x < count[0]; ++x) {
        double sum = 0.0;
        for (int kz = az.first[z]; kz < az.first[z + 1]; ++kz) {
          const float* slice = bed.solid.data() + std::size_t(az.voxel[kz]) * sxy;
          double inSlice = 0.0;
          for (int ky = ay.first[y]; ky < ay.first[y + 1]; ++ky) {
            const float* line = slice + std::size_t(ay.voxel[ky]) * sx;
            double inLine = 0.0;
            for (int kx = ax.first[x]; kx < ax.first[x + 1]; ++kx)
              inLine += ax.weight[kx] * line[ax.voxel[kx]];
            inSlice += ay.weight[ky] * inLine;
          }
          sum += az.weight[kz] * inSlice;
        }
        row[x] = float(std::min(1.0, sum));
      }
    }
  }
  return out;
}

}  // namespace lbdem::coupling
