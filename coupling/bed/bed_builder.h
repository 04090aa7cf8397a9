#pragma once
// The particle bed of a case, before the flow run: checked against the domain and the lattice,
// read from a particle file, or made from [packing] (poured and settled by LIGGGHTS, a
// particle file, or an image of the section) and brought to a target porosity.

#include <mpi.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "case_config.h"
#include "dem_engine.h"
#include "image_packing.h"

namespace lbdem::coupling {

class LiggghtsEngine;

// What the packing made (summary.json's "packing", kept in checkpoints).
// The target porosity: reached within this, in at most this many rounds of growth (or shrinking)
// and relaxation; a growth relaxed by the DEM goes in steps of at most kGrowthStep of the radius.
constexpr double kPorosityTolerance = 1e-3;
constexpr int kPorosityRounds = 20;
constexpr double kGrowthStep = 0.01;

// The union's porosity is sampled on a grid this many times finer than the lattice.
constexpr int kUnionSamples2D = 4;
constexpr int kUnionSamples3D = 2;

struct PackingReport {
  std::size_t count = 0;
  double porosityContact = 1, porosityHydraulic = 1;  // of the contact radii and of R_h r
  double scale = 1;                                   // the radii's scale factor
  int iterations = 0;
  // The same of the union of the particles (overlaps counted once; packing.h's unionPorosity
  // on a grid of dx / kUnionSamples*): what the fluid sees of a bed grown at its centres.
  double unionContact = 1, unionHydraulic = 1;
  std::size_t movedInside = 0;  // particles moved in clear of the walls after growing
  bool reached = true;          // the target porosity, within kPorosityTolerance (true without one)
  double seconds = 0;           // wall time
};

// Checks a bed against the domain and the lattice: centres inside, disks clear of the walls
// (or pressing into them by at most wallOverlap of a radius: DEM contact), seen by the fluid as
// a disk of at least 2 cells, surface speeds below 0.3 in lattice units. `source` names the file
// in messages. Throws InputError.
void checkBed(const CaseConfig& config, const std::vector<Particle>& bed, const std::string& source,
              double wallOverlap = 0.0);

// Overlapping disks of a particle file: refused (InputError naming the file and the two
// particle ids) when a pair overlaps by more than kMaxOverlap of the smaller radius and no
// dem.deck will push them apart; otherwise one warning line saying how many pairs overlap and
// by how much (none when no pair does). Across a periodic face the nearest images are compared.
inline constexpr double kMaxOverlap = 0.5;
std::vector<std::string> checkOverlaps(const CaseConfig& config, const std::vector<Particle>& bed,
                                       const std::string& source);

// A bed moving as prescribed (particles.motion = "prescribed", no dem.deck): each centre at
// x_0 + v t (prescribed_engine.h) over the run, t up to run.end_time (or run.max_steps time
// steps). Refused (InputError naming the file and the particle or pair) when a particle would
// reach a wall of the domain or the column's wall (domain.cylinder_diameter) within it, or two
// would overlap by more than kMaxOverlap of the smaller radius (periodic axes: their nearest
// images). Nothing to check for a bed at rest or without prescribed motion.
void checkPrescribedMotion(const CaseConfig& config, const std::vector<Particle>& bed,
                           const std::string& source);

// The bed's porosity with its radii times radiusFactor (packing.h's bedPorosity, or bedPorosity3D
// inside the column's wall): 1 for the contact radii, particles.hydraulic_radius_ratio for what
// the fluid sees.
double bedPorosityOf(const CaseConfig& config, const std::vector<Particle>& bed,
                     double radiusFactor);

// The bed as the fluid sees it (disks of R_h r) for speedEstimate: area, mean radius, extent.
BedShape bedShape(const CaseConfig& config, const std::vector<Particle>& bed);

// Which axes of the case's domain are periodic (false beyond its dimension).
std::array<bool, 3> periodicAxes(const CaseConfig& config);
// The options of the image or stack of [packing] (source "image" or "voxels").
ImagePackingOptions imageOptions(const CaseConfig::Packing& packing);

// Clumps (particles sharing a clump number): refused (InputError naming the source and the
// clump) where a clump is in pieces (its spheres must touch or overlap, each joined to the rest),
// where a DEM deck would move its spheres one by one, and where a prescribed motion is not one
// translation for all its spheres.
void checkClumps(const CaseConfig& config, const std::vector<Particle>& bed,
                 const std::string& source);

// Reads and checks what the bed will be made of, so that `lbdem check` refuses what a run
// would: the decks, the packing's particle file or image (its disks identified), the stack of a
// bed of voxels, the particle file. Returns the bed of particles.file (empty without one); what
// deserves a word (overlapping disks) is added to `warnings` when given; a bed of voxels' voxel
// count goes to `stackVoxels` when given (the memory estimate's).
std::vector<Particle> readBed(const CaseConfig& config,
                              std::vector<std::string>* warnings = nullptr,
                              std::uint64_t* stackVoxels = nullptr);

// Makes the bed of [packing] (collective): the pour, file or image, then the target porosity
// (radii scaled about the fixed centres; where they grew, LIGGGHTS pushes overlapping disks
// apart for packing.relax_time, and the porosity is measured again). Rank 0 writes it to
// outDir/packing.csv. The particles are at rest. keep (a LIGGGHTS pour only; null: the pour
// ends): the pour's LIGGGHTS is handed over with its atoms put where the bed is, at rest, with
// its radii (a shrinking-particle leach settles the bed on it).
std::vector<Particle> makePacking(const CaseConfig& config, MPI_Comm comm,
                                  const std::filesystem::path& outDir, PackingReport& report,
                                  std::unique_ptr<LiggghtsEngine>* keep = nullptr);

}  // namespace lbdem::coupling
