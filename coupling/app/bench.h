#pragma once
// `lbdem bench`: the machine's memory bandwidth and lbdem's speed against the limit it sets.
//
// A lattice Boltzmann update is bound by memory traffic: a D2Q9 node in double precision reads
// 9 populations and writes 9 (144 bytes; in place, each line is read and written back), plus
// on a covered cell what the solid field holds for it; a D3Q19 node 19 and 19 (304 bytes). The
// limit on a machine is its sustainable bandwidth divided by those bytes. The benchmark measures,
// in one run, the bandwidth (a copy and a STREAM triad with non-temporal stores, and an in-place
// update with ordinary ones, over arrays far larger than the caches; the limit takes the best) and
// the MLUPS of the fluid kernel (pure fluid, the default column's packed bed, the 3D pure fluid,
// a 3D random bed of spheres; in double precision, 8 bytes per population, and in single, 4) and of
// one coupled step of the poured column (2D) and of the poured 60 mm cylinder (3D), and of the
// solute lattice alone (D2Q5 and D3Q7, a tracer's update: 5 or 7 populations read and written per
// node and the velocity in single precision, 88 or 124 bytes) in the same boxes and beds, on 1 and
// 2 threads per rank, and prints each against the limit, with the CPU model and the instruction set
// lbdem was built for. A benchmark, never a test: nothing here asserts a timing.

#include <mpi.h>

#include <array>
#include <string>
#include <vector>

#include "precision.h"

namespace lbdem::coupling {

struct BenchOptions {
  std::vector<int> threads{1, 2};  // OpenMP threads per rank, each measured
  // the populations' precisions of the fluid and solute rows, each measured (the coupled rows
  // run their cases as they are)
  std::vector<lbm::Precision> precisions{lbm::Precision::Double, lbm::Precision::Single};
  std::vector<std::array<int, 2>> sizes{{600, 200}, {2400, 800}};
  std::vector<std::array<int, 3>> sizes3d{{128, 128, 128}, {256, 256, 128}};  // fluid3d (D3Q19)
  std::string packingFile;             // the packed bed (default: cases/column_packing.csv)
  std::string coupledCase;             // the coupled step (default: cases/pour_column.toml)
  std::string coupled3dCase;           // the 3D coupled step (default: cases/pour_cylinder3d.toml)
  double secondsPerMeasurement = 1.0;  // about this long per figure
  bool quick = false;                  // small arrays and short runs (a smoke test)
  std::string jsonFile;                // also write the figures here
  // which to measure
  std::vector<std::string> cases{"fluid",   "packed_bed", "fluid3d",  "packed_bed3d",
                                 "solute",  "solute_bed", "solute3d", "solute_bed3d",
                                 "coupled", "coupled3d"};
};

struct BenchRow {
  enum class Case {
    Fluid,
    PackedBed,
    Fluid3D,
    PackedBed3D,
    Solute,
    SoluteBed,
    Solute3D,
    SoluteBed3D,
    Coupled,
    Coupled3D
  } kind = Case::Fluid;
  // the case's name in tables and JSON: "fluid", "packed_bed", "fluid3d", "packed_bed3d",
  // "solute", "solute_bed", "solute3d", "solute_bed3d", "coupled", "coupled3d"
  std::string name;
  int nx = 0, ny = 0, nz = 1, ranks = 1;
  lbm::Precision precision = lbm::Precision::Double;  // the populations'
  int threads = 1;  // as asked: 0 for the automatic team of a run (thread_governor.h)
  int team =
      1;  // the team it was timed with (automatic: what the governor left; coupled: the fewest)
  double mlups = 0, bytesPerUpdate = 0, fractionOfLimit = 0;
  double seconds = 0;              // per lattice step
  double lbmSeconds = 0;           // coupled: the LBM share of a step
  double mapSeconds = 0;           // coupled: the mapping's share
  double demSeconds = 0;           // coupled: LIGGGHTS' share
  double coveredFraction = 0;      // packed bed: fraction of nodes in the solid pass
  double solidBytesPerNode = 0;    // packed bed 3D: the solid field's cells and entries / nodes
  double passBytesPerNode = 0;     // packed bed 3D: the update's lists (solid lines, fluid lines)
  long particles = 0;              // coupled: the bed's particles
  double peakRssBytesPerNode = 0;  // the process' peak resident set / nodes
  double solverBytesPerNode = 0;   // what the solver's allocations added to it / nodes
};

// Runs the benchmark on the ranks of comm, prints the table on rank 0, returns 0.
int runBench(const BenchOptions& options, MPI_Comm comm);

}  // namespace lbdem::coupling
