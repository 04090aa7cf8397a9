#include "bed_builder.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <set>

#include "engine_factory.h"
#include "image_packing.h"
#include "mpi_text.h"
#include "packing.h"
#include "particle_exchange.h"
#include "particle_file.h"
#include "stack_packing.h"
#include "voxel_bed.h"

namespace lbdem::coupling {

std::array<bool, 3> periodicAxes(const CaseConfig& config) {
  std::array<bool, 3> periodic{false, false, false};
  for (int a = 0; a < config.domain.dimension; ++a)
    periodic[a] = config.sides[2 * a].type == lbm::BoundaryType::Periodic;
  return periodic;
}

ImagePackingOptions imageOptions(const CaseConfig::Packing& pk) {
  ImagePackingOptions o;
  o.image = pk.image;
  o.pixelSize = pk.pixelSize;
  o.threshold = pk.threshold;
  o.solidIsDark = pk.solidIsDark;
  o.method = pk.method;
  return o;
}

namespace {

// The disks of the section's image (2D) or the spheres of the image stack (3D).
ImagePacking packingFromCaseImage(const CaseConfig& config) {
  const ImagePackingOptions o = imageOptions(config.packing);
  return config.domain.threeD() ? packingFromStack(o) : packingFromImage(o);
}

// Radii grown at fixed centres reach through the walls: each particle is moved in along the
// normal of each wall it crosses (the box's faces that are not periodic, the column's wall), until
// it touches it; the ids of those moved join `moved`. A particle grown wider than the box or the
// cylinder is refused (packing.target_porosity).
void moveInside(const CaseConfig& config, std::vector<Particle>& bed, std::set<long>& moved) {
  const auto& d = config.domain;
  const bool threeD = d.threeD();
  const double extent[3] = {d.width, d.height, d.depth};
  const char* keys[3] = {"width", "height", "depth"};
  for (Particle& q : bed) {
    double* c[3] = {&q.x, &q.y, &q.z};
    bool shifted = false;
    for (int a = 0; a < (threeD ? 3 : 2); ++a) {
      if (config.sides[2 * a].type == lbm::BoundaryType::Periodic) continue;
      if (2.0 * q.radius > extent[a]) {
        throw InputError(
            config.sourceFile, "packing.target_porosity",
            fmt::format("{}: grown to reach it, particle {} is {:.4g} m across, wider than the "
                        "domain ({} = {} m)",
                        *config.packing.targetPorosity, q.id, 2.0 * q.radius, keys[a], extent[a]));
      }
      const double inside = std::clamp(*c[a], q.radius, extent[a] - q.radius);
      shifted = shifted || inside != *c[a];
      *c[a] = inside;
    }
    if (threeD && d.cylinderDiameter) {
      const double R = 0.5 * *d.cylinderDiameter;
      if (q.radius > R) {
        throw InputError(
            config.sourceFile, "packing.target_porosity",
            fmt::format("{}: grown to reach it, particle {} is {:.4g} m across, wider than the "
                        "column (domain.cylinder_diameter = {} m)",
                        *config.packing.targetPorosity, q.id, 2.0 * q.radius, *d.cylinderDiameter));
      }
      const double px = q.x - 0.5 * d.width, py = q.y - 0.5 * d.height;
      const double off = std::hypot(px, py);
      if (off + q.radius > R) {
        const double k = (R - q.radius) / off;
        q.x = 0.5 * d.width + k * px;
        q.y = 0.5 * d.height + k * py;
        shifted = true;
      }
    }
    if (shifted) moved.insert(q.id);
  }
}

}  // namespace

BedShape bedShape(const CaseConfig& config, const std::vector<Particle>& bed) {
  BedShape s;
  if (bed.empty()) return s;
  const double rh = config.particles.hydraulicRadiusRatio;
  const bool threeD = config.domain.threeD();
  s.low = {bed[0].x, bed[0].y, bed[0].z};
  s.high = s.low;
  for (const Particle& q : bed) {
    const double r = rh * q.radius;
    s.solid += threeD ? 4.0 / 3.0 * M_PI * r * r * r : M_PI * r * r;
    s.meanRadius += r / double(bed.size());
    s.low = {std::min(s.low[0], q.x - r), std::min(s.low[1], q.y - r), std::min(s.low[2], q.z - r)};
    s.high = {std::max(s.high[0], q.x + r), std::max(s.high[1], q.y + r),
              std::max(s.high[2], q.z + r)};
  }
  return s;
}

namespace {

// A particle file with its header and no particle: a bed of nothing, most likely a file cut short.
void refuseEmpty(const std::vector<Particle>& bed, const std::string& file) {
  if (!bed.empty()) return;
  throw InputError(file, "",
                   "the particle file has a header and no particles (a bed of none: is it "
                   "complete?); a case without particles names no particle file");
}

}  // namespace

std::vector<Particle> readBed(const CaseConfig& config, std::vector<std::string>* warnings,
                              std::uint64_t* stackVoxels) {
  const auto add = [&](std::vector<std::string> w) {
    if (warnings) warnings->insert(warnings->end(), w.begin(), w.end());
  };
  const auto& pk = config.packing;
  if (pk.source == PackingSource::Liggghts) add(checkDeck(config, pk.deck, "packing.deck"));
  if (pk.source == PackingSource::File) {
    const std::vector<Particle> packed = readParticleFile(pk.file, config.domain.dimension);
    refuseEmpty(packed, pk.file);
    checkBed(config, packed, pk.file);
    checkClumps(config, packed, pk.file);
    add(checkOverlaps(config, packed, pk.file));
  }
  if (pk.source == PackingSource::Image) {
    const std::vector<Particle> found = packingFromCaseImage(config).particles;
    if (found.empty())
      throw InputError(config.sourceFile, "packing.image",
                       fmt::format("{}: no particle found in the image", pk.image));
    // As makePacking checks the bed it makes (check refuses what run would); a target
    // porosity changes the radii first.
    if (!pk.targetPorosity) checkBed(config, found, pk.image, 0.05);
  }
  if (pk.source == PackingSource::Voxels) {
    const VoxelBed voxels = readVoxelBed(config);
    add(voxels.warnings);
    if (stackVoxels) *stackVoxels = voxels.solid.size();
  }
  if (!config.dem.deck.empty()) add(checkDeck(config, config.dem.deck, "dem.deck"));
  if (config.particles.file.empty()) return {};
  std::vector<Particle> bed = readParticleFile(config.particles.file, config.domain.dimension);
  refuseEmpty(bed, config.particles.file);
  checkBed(config, bed, config.particles.file);
  checkClumps(config, bed, config.particles.file);
  add(checkOverlaps(config, bed, config.particles.file));
  checkPrescribedMotion(config, bed, config.particles.file);
  return bed;
}

double bedPorosityOf(const CaseConfig& config, const std::vector<Particle>& bed,
                     double radiusFactor) {
  const auto& d = config.domain;
  return d.threeD()
             ? bedPorosity3D(bed, radiusFactor, d.width, d.height, d.depth, d.cylinderDiameter)
             : bedPorosity(bed, radiusFactor, d.width, d.height);
}

std::vector<Particle> makePacking(const CaseConfig& config, MPI_Comm comm,
                                  const std::filesystem::path& outDir, PackingReport& report,
                                  std::unique_ptr<LiggghtsEngine>* keep) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto& pk = config.packing;
  const auto& d = config.domain;
  const double rh = config.particles.hydraulicRadiusRatio;
  const auto porosity = [&](const std::vector<Particle>& bed, double factor) {
    return bedPorosityOf(config, bed, factor);
  };
  std::vector<Particle> bed;
  std::unique_ptr<LiggghtsEngine> pour;
  if (pk.source == PackingSource::Liggghts) {
    pour = makePourEngine(config, comm, outDir);
    bed = gatherBed(*pour, comm);
  } else if (pk.source == PackingSource::File) {
    bed = readParticleFile(pk.file, config.domain.dimension);
  } else {
    const ImagePacking image = packingFromCaseImage(config);
    for (const auto& w : image.warnings)
      if (isRoot(comm)) fmt::print(stderr, "lbdem: warning: {}\n", w);
    bed = image.particles;
  }
  if (bed.empty()) throw InputError(config.sourceFile, "packing", "the packing has no particles");

  report = {};
  const double factor = pk.porosityOf == PorosityOf::Hydraulic ? rh : 1.0;
  if (pk.targetPorosity) {
    // Growing radii make the bed swell as the DEM pushes the particles apart, so a few rounds
    // are needed; each round closes most of the gap. relax_time = 0 grows them at their
    // centres, overlapping (the paper alters its particle sizes so), in one round.
    const std::size_t count = bed.size();
    std::set<long> moved;  // the ids of the particles moved in clear of the walls
    for (int it = 0; it < kPorosityRounds; ++it) {
      const double n = porosity(bed, factor);
      if (std::abs(n - *pk.targetPorosity) < kPorosityTolerance) break;
      const double s = porosityScale(n, *pk.targetPorosity, d.dimension);
      report.scale *= s;
      ++report.iterations;
      if (!(pour && s > 1.0 && pk.relaxTime > 0)) {
        for (Particle& q : bed) q.radius *= s;
        if (s > 1.0) moveInside(config, bed, moved);
        continue;
      }
      // Grown by at most kGrowthStep of the radius at a time, each step relaxed for its share of
      // relax_time: a sudden overlap of several % of a radius makes the contact forces throw
      // particles out of the box.
      const int parts = std::max(1, int(std::ceil(std::log(s) / std::log1p(kGrowthStep))));
      const int steps = std::max(1, int(std::lround(pk.relaxTime / parts / config.dem.dt)));
      const std::vector<Particle> before = bed;
      for (int part = 1; part <= parts; ++part) {
        const double grown = std::pow(s, double(part) / parts);
        for (const Particle& q : before) {
          pour->command(fmt::format("set atom {} diameter {:.17g} density {:.17g}", q.id,
                                    2.0 * q.radius * grown, config.dem.density));
        }
        pour->advance(steps);
      }
      bed = gatherBed(*pour, comm);
      if (bed.size() != count) {
        throw InputError(
            config.sourceFile, "packing.target_porosity",
            fmt::format("{}: growing the radii by {:.4f} to reach it, the DEM pushed {} of the {} "
                        "particles out of the domain; set packing.relax_time = 0 to grow them "
                        "at their centres instead (overlapping, as the fluid then sees them)",
                        *pk.targetPorosity, report.scale, count - bed.size(), count));
      }
    }
    report.reached = std::abs(porosity(bed, factor) - *pk.targetPorosity) < kPorosityTolerance;
    report.movedInside = moved.size();
  }
  for (Particle& q : bed) q.vx = q.vy = q.vz = q.omega = q.omegaX = q.omegaY = 0.0;
  if (keep && pour) {
    // The atoms where the bed is (radii scaled at their centres, some moved in from the walls),
    // at rest.
    const bool threeD = config.domain.threeD();
    for (const Particle& q : bed) {
      pour->command(fmt::format(
          "set atom {} x {:.17g} y {:.17g}{} diameter {:.17g} density {:.17g} vx 0 vy 0{}", q.id,
          q.x, q.y, threeD ? fmt::format(" z {:.17g}", q.z) : std::string(), 2.0 * q.radius,
          config.dem.density, threeD ? " vz 0 omegax 0 omegay 0 omegaz 0" : " omegaz 0"));
    }
    // No spatial sorting of the atoms: LIGGGHTS 3.8 sizes its bins from the neighbour cutoff,
    // which it finds to be 0 once the settling deletes particles (\"Atom sorting has bin size =
    // 0.0\"); a bed of thousands of particles does not need it.
    pour->command(kSettleNoSorting);
    pour->advance(0);
    *keep = std::move(pour);
  }
  pour.reset();
  report.count = bed.size();
  report.porosityContact = porosity(bed, 1.0);
  report.porosityHydraulic = porosity(bed, rh);
  // The union's, overlaps counted once: what the fluid sees of a bed grown at its centres.
  {
    const std::array<bool, 3> periodic = periodicAxes(config);
    const std::array<double, 3> extent = {d.width, d.height, d.depth};
    const double spacing = d.dx / (d.threeD() ? kUnionSamples3D : kUnionSamples2D);
    report.unionContact =
        unionPorosity(bed, 1.0, d.dimension, extent, d.cylinderDiameter, periodic, spacing);
    report.unionHydraulic =
        unionPorosity(bed, rh, d.dimension, extent, d.cylinderDiameter, periodic, spacing);
  }
  if (isRoot(comm)) {
    writeParticleFile((outDir / "packing.csv").string(), bed, config.domain.dimension);
    fmt::print(
        "packing: {} {}, porosity {:.4f} of the contact radii, {:.4f} seen by the fluid "
        "(R_h = {}); of their union (overlaps counted once) {:.4f} and {:.4f}{}{}\n",
        bed.size(), d.threeD() ? "spheres" : "disks", report.porosityContact,
        report.porosityHydraulic, rh, report.unionContact, report.unionHydraulic,
        report.movedInside ? fmt::format(", {} of them moved in clear of the walls after growing",
                                         report.movedInside)
                           : std::string(),
        pk.targetPorosity ? fmt::format(", target {:.4f} ({}), radii scaled by {:.4f}",
                                        *pk.targetPorosity, choiceName(pk.porosityOf), report.scale)
                          : std::string());
    if (pk.targetPorosity && !report.reached) {
      fmt::print(stderr,
                 "lbdem: warning: packing.target_porosity = {}: not reached in {} rounds; the "
                 "particles, pushed apart by the DEM after each growth, pack no denser than "
                 "{:.4f} (packing.relax_time = 0 grows them at their centres)\n",
                 *pk.targetPorosity, kPorosityRounds,
                 pk.porosityOf == PorosityOf::Hydraulic ? report.porosityHydraulic
                                                        : report.porosityContact);
    }
  }
  // A settled bed presses into the walls by its contact deformation (a few % of a radius); radii
  // grown at their centres were moved in clear of them (moveInside).
  checkBed(config, bed, (outDir / "packing.csv").string(), 0.05);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return bed;
}

}  // namespace lbdem::coupling
