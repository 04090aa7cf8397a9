// The run's field output and flow statistics computed slab by slab from the lattice
// (RunOutput's fill functions, flowStatistics(config, decomposition, solver, solids)) against the
// same quantities computed from the moments of the whole block, as they were before: the fields
// read back from the VTK pieces and the HDF5 file must be bitwise those values (and the VTK piece
// the very file VtkSeries writes from whole-block data), the statistics equal to rounding. On the
// 2D and 3D fixed beds (open pressure sides, walls, periodic sides), whose blocks hold several
// slabs, with a bed given velocities so that the solid's velocity in the covered cells shows.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkXMLImageDataReader.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "case_config.h"
#include "coupler.h"
#include "engine_factory.h"
#include "field_output.h"
#include "flow_statistics.h"
#include "fluid_solver.h"
#include "lattice_setup.h"
#include "particle_file.h"
#include "run_output.h"
#include "scratch_dir.h"

using namespace lbdem;
using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

int worldRank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int worldSize() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

// A case's lattice with its bed on it and a fluid a few steps from a non-uniform start. The
// particles are given velocities and angular velocities (the bed stays where it is): the
// solid's velocity differs from cell to cell.
struct Fixture {
  CaseConfig config;
  std::unique_ptr<lbm::Decomposition> decomposition;
  std::unique_ptr<lbm::FluidSolver> solver;
  std::unique_ptr<Coupler> coupler;

  explicit Fixture(const std::string& caseFile, const std::string& particleFile) {
    const std::string cases = std::string(LBDEM_SOURCE_DIR) + "/cases/";
    config = loadCase(cases + caseFile);
    config.output.vtk = config.output.hdf5 = true;
    decomposition = makeDecomposition(config, MPI_COMM_WORLD);
    solver = std::make_unique<lbm::FluidSolver>(*decomposition, fluidParameters(config));
    const lbm::Box& box = decomposition->local();
    const bool d3 = config.domain.threeD();
    lbm::MacroscopicFields start;
    start.resize(box.nx, box.ny, box.nz);
    for (int z = 0; z < box.nz; ++z) {
      for (int y = 0; y < box.ny; ++y) {
        for (int x = 0; x < box.nx; ++x) {
          const double gx = box.x0 + x, gy = box.y0 + y, gz = box.z0 + z;
          const std::size_t k = start.at(x, y, z);
          start.rho[k] = 1.0 + 1e-3 * std::sin(0.3 * gx + 0.2 * gy + 0.1 * gz);
          start.ux[k] = 0.01 * std::cos(0.17 * gy + 0.05 * gz);
          start.uy[k] = 0.02 + 0.005 * std::sin(0.11 * gx);
          if (d3) start.uz[k] = 0.01 + 0.004 * std::cos(0.13 * gx + 0.07 * gy);
        }
      }
    }
    solver->initialiseEquilibrium(start);
    coupler = std::make_unique<Coupler>(config, *solver);
    std::vector<Particle> bed = readParticleFile(cases + particleFile, config.domain.dimension);
    const double v = config.units.velocityToSI(0.01), w = 0.01 / config.units.dt();
    for (std::size_t k = 0; k < bed.size(); ++k) {
      const double s = double(k % 5) - 2.0;
      bed[k].vx = v * s;
      bed[k].vy = -0.5 * v * s;
      bed[k].omega = 0.1 * w * s / (bed[k].radius / config.domain.dx);
      if (d3) {
        bed[k].vz = 0.3 * v;
        bed[k].omegaX = 0.05 * w * s / (bed[k].radius / config.domain.dx);
      }
    }
    coupler->attach(makeEngine(config, MPI_COMM_WORLD, bed, {}));
    for (int i = 0; i < 3; ++i) coupler->step();
  }

  // The number of slabs of the local block is more than one (what the tests are about).
  bool severalSlabs() const {
    const lbm::Box& b = decomposition->local();
    return config.domain.threeD() ? long(b.nx) * b.ny * b.nz > (1L << 12)
                                  : long(b.nx) * b.ny > (1L << 12);
  }
};

// The fields RunOutput wrote before it computed them slab by slab: from the moments of the whole
// block, the solid's velocity in the cells wholly inside a particle, the speed of the velocity
// written (the same formulas in the same order).
struct WholeFields {
  std::vector<double> velocity, speed, pressure, density, solid;
  WholeFields(const Fixture& f, lbm::FluidSolver& solver) {
    const lbm::Units& u = f.config.units;
    lbm::MacroscopicFields m;
    solver.computeMoments(m);
    const std::size_t n = m.rho.size();
    const lbm::SolidField& solids = *f.coupler->solids();
    solid = solids.fractionField();
    velocity.resize(3 * n);
    speed.resize(n);
    pressure.resize(n);
    density.resize(n);
    const bool threeD = m.threeD();
    for (std::size_t k = 0; k < n; ++k) {
      velocity[3 * k] = u.velocityToSI(m.ux[k]);
      velocity[3 * k + 1] = u.velocityToSI(m.uy[k]);
      velocity[3 * k + 2] = threeD ? u.velocityToSI(m.uz[k]) : 0.0;
      pressure[k] = u.pressureToSI(m.rho[k]);
      density[k] = u.densityToSI(m.rho[k]);
    }
    for (const lbm::SolidField::Cell& cell : solids.cells()) {
      if (cell.eps < 1.0 - 1e-12) continue;
      double sum[3] = {0.0, 0.0, 0.0}, eps = 0.0;
      for (int e = cell.first; e < cell.first + cell.count; ++e) {
        const lbm::SolidField::Entry& entry = solids.entries()[std::size_t(e)];
        sum[0] += entry.eps * entry.ux;
        sum[1] += entry.eps * entry.uy;
        sum[2] += entry.eps * entry.uz;
        eps += entry.eps;
      }
      const std::size_t k = m.at(cell.x, cell.y, threeD ? cell.z : 0);
      for (int d = 0; d < 3; ++d) velocity[3 * k + d] = u.velocityToSI(sum[d] / eps);
      if (!threeD) velocity[3 * k + 2] = 0.0;
      ++covered;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const double* v = &velocity[3 * k];
      speed[k] = threeD ? std::hypot(v[0], v[1], v[2]) : std::hypot(v[0], v[1]);
    }
  }
  std::vector<io::CellField> fields() const {
    return {{"velocity", 3, velocity.data(), "m/s", {}},
            {"speed", 1, speed.data(), "m/s", {}},
            {"pressure", 1, pressure.data(), "Pa (gauge)", {}},
            {"density", 1, density.data(), "kg/m^3", {}},
            {"solid_fraction", 1, solid.data(), "1", {}}};
  }
  long covered = 0;  // cells wholly inside a particle on this rank
};

// Nodes of a local field whose value is not bitwise the expected one.
long mismatches(const std::vector<double>& got, const double* expected, std::size_t n) {
  if (got.size() != n) return long(n);
  long bad = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (std::memcmp(&got[k], &expected[k], sizeof(double)) != 0) ++bad;
  }
  return bad;
}

// One field of this rank's VTK piece, interleaved as written.
std::vector<double> readVtk(const fs::path& file, const std::string& name) {
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkDataArray* a = reader->GetOutput()->GetCellData()->GetArray(name.c_str());
  if (!a) return {};
  const int comps = a->GetNumberOfComponents();
  std::vector<double> values(std::size_t(a->GetNumberOfTuples()) * std::size_t(comps));
  for (vtkIdType k = 0; k < a->GetNumberOfTuples(); ++k) {
    for (int c = 0; c < comps; ++c) values[std::size_t(c + comps * k)] = a->GetComponent(k, c);
  }
  return values;
}

// This rank's block of one field of the HDF5 file, interleaved as the VTK arrays are.
std::vector<double> readHdf5(const fs::path& file, const std::string& name, const lbm::Box& b,
                             const io::GridGeometry& grid, int comps) {
  const hid_t fid = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (fid < 0) return {};
  const hid_t dset = H5Dopen2(fid, name.c_str(), H5P_DEFAULT);
  std::vector<double> all(std::size_t(grid.nx) * grid.ny * grid.nz * comps);
  const bool ok =
      dset >= 0 && H5Dread(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, all.data()) >= 0;
  if (dset >= 0) H5Dclose(dset);
  H5Fclose(fid);
  if (!ok) return {};
  std::vector<double> local(std::size_t(b.cells()) * comps);
  std::size_t k = 0;
  for (int z = 0; z < b.nz; ++z) {
    for (int y = 0; y < b.ny; ++y) {
      for (int x = 0; x < b.nx; ++x, ++k) {
        const std::size_t g =
            std::size_t(b.x0 + x) +
            std::size_t(grid.nx) * (std::size_t(b.y0 + y) + std::size_t(grid.ny) * (b.z0 + z));
        for (int c = 0; c < comps; ++c) local[c + comps * k] = all[c + comps * g];
      }
    }
  }
  return local;
}

std::string readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void checkOutput(const std::string& caseFile, const std::string& particleFile) {
  Fixture f(caseFile, particleFile);
  EXPECT_TRUE(f.severalSlabs());
  const ScratchDir dir("run_output");
  const long step = 3;
  {
    RunOutput output(f.config, *f.solver, *f.coupler, dir.path, -1);
    output.write(step);
  }
  const WholeFields whole(f, *f.solver);
  long covered = whole.covered;
  MPI_Allreduce(MPI_IN_PLACE, &covered, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  ASSERT_GT(covered, 0);  // the solid's velocity is written somewhere

  const lbm::Box& b = f.decomposition->local();
  const auto& d = f.config.domain;
  io::GridGeometry grid{d.nx, d.ny, d.dx};
  grid.nz = d.nz;
  const std::string stem = fmt::format("fields_{:08d}", step);
  const std::string piece =
      worldSize() == 1 ? stem + ".vti" : fmt::format("{}/piece_{}.vti", stem, worldRank());
  // The same step written by VtkSeries from the whole-block fields, beside.
  const fs::path reference = dir.path / "reference";
  io::VtkSeries(MPI_COMM_WORLD, reference, "fields", grid, b)
      .write(step, step * f.config.units.dt(), whole.fields());
  const std::string written = readBytes(dir.path / piece);
  EXPECT_FALSE(written.empty());
  EXPECT_TRUE(written == readBytes(reference / piece)) << "the VTK piece differs from the one "
                                                          "written from whole-block data";

  for (const io::CellField& field : whole.fields()) {
    const std::size_t n = std::size_t(b.cells()) * std::size_t(field.components);
    EXPECT_EQ(mismatches(readVtk(dir.path / piece, field.name), field.data, n), 0)
        << "VTK " << field.name;
    EXPECT_EQ(mismatches(readHdf5(dir.path / (stem + ".h5"), field.name, b, grid, field.components),
                         field.data, n),
              0)
        << "HDF5 " << field.name;
  }
}

TEST(RunOutput, WritesTheWholeBlockFieldsSlabBySlab2D) {
  checkOutput("fixed_bed.toml", "fixed_bed_particles.csv");
}

TEST(RunOutput, WritesTheWholeBlockFieldsSlabBySlab3D) {
  checkOutput("fixed_bed3d.toml", "fixed_bed3d_particles.csv");
}

// Equal to rounding: the sums may be taken in another order (relative 1e-12 of the quantity's
// scale; a side's flux is compared on the scale of the largest flux, as an exact 0 is
// compared exactly).
void checkStatistics(const std::string& caseFile, const std::string& particleFile) {
  Fixture f(caseFile, particleFile);
  EXPECT_TRUE(f.severalSlabs());
  lbm::MacroscopicFields m;
  f.solver->computeMoments(m);
  const lbm::SolidField* solids = f.coupler->solids();
  const FlowStatistics whole = flowStatistics(f.config, *f.decomposition, m, solids);
  const FlowStatistics slabs = flowStatistics(f.config, *f.decomposition, *f.solver, solids);
  constexpr double kRel = 1e-12;
  EXPECT_GT(whole.meanSpeed, 0.0);
  EXPECT_NEAR(slabs.meanSpeed, whole.meanSpeed, kRel * whole.meanSpeed);
  EXPECT_NEAR(slabs.maxSpeed, whole.maxSpeed, kRel * whole.maxSpeed);
  double fluxScale = 0.0, massScale = 0.0;
  for (int s = 0; s < lbm::kSides; ++s) {
    fluxScale = std::max(fluxScale, std::abs(whole.outwardFlux[s]));
    massScale = std::max(massScale, std::abs(whole.outwardMassFlux[s]));
  }
  EXPECT_GT(fluxScale, 0.0);  // an open side carries a flux
  int open = 0;
  for (int s = 0; s < lbm::kSides; ++s) {
    const lbm::BoundaryType type = f.config.sides[s].type;
    if (s < 2 * f.config.domain.dimension && type != lbm::BoundaryType::Periodic &&
        type != lbm::BoundaryType::Wall) {
      ++open;
    }
    EXPECT_NEAR(slabs.outwardFlux[s], whole.outwardFlux[s], kRel * fluxScale) << s;
    EXPECT_NEAR(slabs.outwardMassFlux[s], whole.outwardMassFlux[s], kRel * massScale) << s;
    if (whole.outwardFlux[s] == 0.0) {
      EXPECT_EQ(slabs.outwardFlux[s], 0.0) << s;
    }
    // Gauge pressure: on the scale of the absolute pressure's density, rho c_s^2.
    const double scale =
        std::abs(f.config.units.pressureToSI(1.0) - f.config.units.pressureToSI(0));
    EXPECT_NEAR(slabs.sidePressure[s], whole.sidePressure[s], kRel * scale) << s;
  }
  EXPECT_GE(open, 2);
}

TEST(FlowStatistics, SlabBySlabEqualsTheWholeField2D) {
  checkStatistics("fixed_bed.toml", "fixed_bed_particles.csv");
}

TEST(FlowStatistics, SlabBySlabEqualsTheWholeField3D) {
  checkStatistics("fixed_bed3d.toml", "fixed_bed3d_particles.csv");
}

}  // namespace
