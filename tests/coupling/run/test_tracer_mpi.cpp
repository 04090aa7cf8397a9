// The tracer test split over ranks (lbm/transport_exchange.h) against one rank: each case runs
// first on rank 0 alone, then on every rank of MPI_COMM_WORLD with the lattice cut across and
// along the flow, so that the solute crosses the blocks' faces and the solid (disks, the pipe's
// wall) lies across them. Given the same flow the solute's populations are the same to the bit,
// and the flow is the same to round-off (a block cut along x runs shorter lattice lines, whose
// vector and scalar parts round differently); the curve is also summed over the ranks. Measured:
// the curves agree to 0 (cut along y or z only), 3e-12 and 6e-11 of their peak (cut along x),
// asserted to 1e-9 (the csv holds 9 significant digits); the fitted figures to 1e-9.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "case_config.h"
#include "scratch_dir.h"
#include "simulation.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

int worldSize() {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

// breakthrough.csv's outlet concentration column.
std::vector<double> curve(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::vector<double> c;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    std::istringstream fields(line);
    std::string t, value;
    std::getline(fields, t, ',');
    std::getline(fields, value, ',');
    c.push_back(std::stod(value));
  }
  return c;
}

// The case on rank 0 alone and on all ranks (grid chosen per rank count); compares the two.
void compare(const std::string& name, const std::string& path, std::vector<std::string> overrides,
             const std::string& grid) {
  const fs::path dir = scratchDir(name);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  overrides.push_back("output.vtk=false");
  overrides.push_back("output.hdf5=false");
  std::optional<TracerResult> serial;
  if (rank == 0) {
    Simulation sim(loadCase(path, overrides), MPI_COMM_SELF);
    RunOptions o;
    o.outDir = dir / "serial";
    o.quiet = true;
    serial = sim.run(o).tracer;
  }
  MPI_Barrier(MPI_COMM_WORLD);
  overrides.push_back("parallel.grid=" + grid);
  Simulation sim(loadCase(path, overrides), MPI_COMM_WORLD);
  RunOptions o;
  o.outDir = dir / "split";
  o.quiet = true;
  const RunResult r = sim.run(o);
  ASSERT_TRUE(r.tracer.has_value());
  if (rank != 0) return;
  ASSERT_TRUE(serial.has_value());
  const TracerResult& a = *serial;
  const TracerResult& b = *r.tracer;
  const std::vector<double> one = curve(dir / "serial" / "breakthrough.csv");
  const std::vector<double> many = curve(dir / "split" / "breakthrough.csv");
  ASSERT_EQ(one.size(), many.size());
  ASSERT_GT(one.size(), 100u);
  double peak = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < one.size(); ++k) {
    peak = std::max(peak, std::abs(one[k]));
    worst = std::max(worst, std::abs(one[k] - many[k]));
  }
  std::printf("%s on %d ranks (grid %s): curve differs by %.2e of its peak; D_L %.9g / %.9g\n",
              name.c_str(), worldSize(), grid.c_str(), worst / peak, a.dispersion, b.dispersion);
  EXPECT_LE(worst, 1e-9 * peak);
  EXPECT_NEAR(b.timeStep / a.timeStep, 1.0, 1e-12);
  EXPECT_NEAR(b.poreVolume / a.poreVolume, 1.0, 1e-12);
  EXPECT_NEAR(b.recovered, a.recovered, 1e-9);
  EXPECT_NEAR(b.moments.mean / a.moments.mean, 1.0, 1e-9);
  EXPECT_NEAR(b.dispersion / a.dispersion, 1.0, 1e-9);
}

// 2D: the fixed bed's disks, the pulse from the top; cut along x, and along y too on 4 ranks.
TEST(TracerMpi, FixedBedGivesTheSameCurveOnAnyNumberOfRanks) {
  compare("tracer_mpi_bed", LBDEM_SOURCE_DIR "/cases/fixed_bed.toml",
          {"tracer.side=top", "tracer.diffusivity=1e-8", "tracer.time_step=0.07"},
          worldSize() == 4 ? "[2, 2]" : "[1, 2]");
}

// 3D: the pipe through the column's wall, cut along z, and along x too on 4 ranks.
TEST(TracerMpi, PipeGivesTheSameCurveOnAnyNumberOfRanks) {
  compare("tracer_mpi_pipe", LBDEM_SOURCE_DIR "/cases/pipe3d_tracer.toml", {},
          worldSize() == 4 ? "[2, 1, 2]" : "[1, 1, 2]");
}

}  // namespace
