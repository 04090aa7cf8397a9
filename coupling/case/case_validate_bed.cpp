// validate()'s checks of the bed (case_validate.cpp): [packing], [particles] and [dem] together,
// their sources one way, a bed of voxels' restrictions, the DEM's sub-steps of the lattice step.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "case_config.h"
#include "case_validate_detail.h"

namespace lbdem::coupling::detail {

namespace {

// packing.source = "voxels": a 3D stack whose solid the lattice takes as it is (no particles, no
// DEM, no porosity to reach); the stack itself is read and checked with the bed (bed_builder.h).
void validateVoxelBed(const CaseConfig& c) {
  const std::string& file = c.sourceFile;
  const auto& pk = c.packing;
  if (!c.domain.threeD())
    throw InputError(file, "packing.source",
                     "\"voxels\": the solid of a 3D image stack, for a 3D case "
                     "(domain.dimension = 3); a 2D section's disks come from \"image\"");
  if (pk.image.empty())
    throw InputError(file, "packing.image",
                     "a bed of voxels needs the image stack (a DICOM series, NIfTI, multi-page "
                     "TIFF or a folder of slices)");
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::status(pk.image, ec)))
    throw InputError(file, "packing.image",
                     fmt::format("{}: no such file or folder (the image stack: a DICOM series, "
                                 "NIfTI, multi-page TIFF or a folder of slices)",
                                 pk.image));
  if (!(pk.pixelSize >= 0.0) || !std::isfinite(pk.pixelSize))
    throw InputError(file, "packing.pixel_size",
                     fmt::format("{} must be positive (in metres), or left out for the stack's "
                                 "own voxel size",
                                 pk.pixelSize));
  if (pk.targetPorosity)
    throw InputError(file, "packing.target_porosity",
                     "a bed of voxels keeps the scan's porosity: there are no particles to grow");
  if (pk.levels == VoxelLevels::SolidFraction && pk.threshold)
    throw InputError(file, "packing.threshold",
                     "packing.levels = \"solid_fraction\" takes each grey level as the voxel's "
                     "solid fraction: there is nothing to threshold");
  if (!c.dem.deck.empty())
    throw InputError(file, "dem.deck",
                     "a bed of voxels is at rest, with no particles for a DEM to move");
  if (c.leach.enabled)
    throw InputError(file, "leach",
                     "a bed of voxels has no particles to hold the mineral (its grains are not "
                     "segmented); leach a bed of particles");
}

}  // namespace

void validateBed(CaseConfig& c) {
  const std::string& file = c.sourceFile;
  if (c.particles.remapDistance &&
      !(*c.particles.remapDistance >= 0.0 && *c.particles.remapDistance <= 0.5 * c.domain.dx)) {
    throw InputError(file, "particles.remap_distance",
                     fmt::format("{} m must be in [0, dx / 2] = [0, {}] m",
                                 *c.particles.remapDistance, 0.5 * c.domain.dx));
  }
  const auto& pk = c.packing;
  if (pk.source == PackingSource::None &&
      (!pk.deck.empty() || !pk.file.empty() || !pk.image.empty() || pk.targetPorosity)) {
    throw InputError(file, "packing.source",
                     "say where the bed comes from: \"liggghts\", \"file\", \"image\" or "
                     "\"voxels\"");
  }
  if (pk.source == PackingSource::Liggghts && pk.deck.empty()) {
    throw InputError(file, "packing.deck", "a LIGGGHTS packing needs the pour deck");
  }
  if (pk.source == PackingSource::File && pk.file.empty()) {
    throw InputError(file, "packing.file", "a file packing needs the particle file");
  }
  if (pk.source == PackingSource::Voxels) validateVoxelBed(c);
  if (pk.source == PackingSource::Image) {
    if (pk.image.empty())
      throw InputError(file, "packing.image", "an image packing needs the image");
    // Whether it reads as an image is seen when the particles are identified (bed_builder.h).
    const bool threeD = c.domain.threeD();
    std::error_code ec;
    const auto status = std::filesystem::status(pk.image, ec);
    if (!std::filesystem::exists(status)) {
      throw InputError(file, "packing.image",
                       fmt::format("{}: no such file{}", pk.image,
                                   threeD ? " or folder (the image stack: a DICOM series, NIfTI, "
                                            "multi-page TIFF or a folder of slices)"
                                          : " (the image of the section: PNG, TIFF or PGM)"));
    }
    if (std::filesystem::is_directory(status) && !threeD) {
      throw InputError(file, "packing.image",
                       fmt::format("{}: a directory, not an image (a stack of slices is for a 3D "
                                   "case, domain.dimension = 3)",
                                   pk.image));
    }
    // A 3D stack's voxel size may come from its header (DICOM, NIfTI): seen when it is read.
    if (!(pk.pixelSize > 0.0) && !(threeD && pk.pixelSize == 0.0)) {
      throw InputError(
          file, "packing.pixel_size",
          pk.pixelSize == 0.0
              ? std::string("an image packing needs the pixel size (positive, in metres)")
              : fmt::format("{} must be positive (in metres)", pk.pixelSize));
    }
  }
  if (pk.source != PackingSource::None && !c.particles.file.empty()) {
    throw InputError(file, "particles.file",
                     "the bed comes from [packing]; leave particles.file out");
  }
  if (c.dem.deck.empty()) return;
  if (c.particles.motion != ParticleMotion::Fixed) {
    throw InputError(file, "particles.motion",
                     "with a [dem] deck the particles move as LIGGGHTS integrates them; leave "
                     "motion out");
  }
  // N = dt_LBM / dt_DEM DEM steps per lattice step, a whole number.
  const double ratio = c.units.dt() / c.dem.dt;
  c.dem.subSteps = int(std::lround(ratio));
  if (c.dem.subSteps < 1 || std::abs(ratio - c.dem.subSteps) > 1e-6 * ratio) {
    throw InputError(
        file, "dem.dt",
        fmt::format("the lattice time step {:.6g} s is {:.6g} DEM time steps of {:.6g} s; it must "
                    "be a whole number (e.g. dem.dt = {:.6g} s)",
                    c.units.dt(), ratio, c.dem.dt,
                    c.units.dt() / std::max(1L, std::lround(std::ceil(ratio)))));
  }
}

}  // namespace lbdem::coupling::detail
