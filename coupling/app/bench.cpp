// lbdem bench (runBench): the cases it measures (the fluid kernel in 2D and 3D, pure and with a
// bed, one coupled step in 2D and 3D), each row against the bandwidth's limit, and the table and
// JSON it writes. The bandwidth: bench_bandwidth.cpp; the solute rows: bench_solute.cpp.
#include "bench.h"

#include <fmt/format.h>
#include <immintrin.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>

#include "advection_diffusion.h"
#include "bench_internal.h"
#include "cache_lines.h"
#include "case_config.h"
#include "decomposition.h"
#include "fluid_solver.h"
#include "mpi_text.h"
#include "output_folder.h"
#include "particle_file.h"
#include "simulation.h"
#include "solid_field.h"
#include "thread_governor.h"
#include "transport_exchange.h"

#ifndef LBDEM_SOURCE_DIR
#define LBDEM_SOURCE_DIR "."
#endif

namespace lbdem::coupling {

namespace detail {

// A size line of /proc/self/status ("VmHWM:" the peak resident set since the last
// resetPeakRss(), "VmRSS:" the current one) [bytes].
double statusBytes(const std::string& field) {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == field) {
      double kib = 0;
      status >> kib;
      return kib * 1024.0;
    }
    status.ignore(1 << 20, '\n');
  }
  return 0.0;
}
double peakRss() { return statusBytes("VmHWM:"); }
double currentRss() { return statusBytes("VmRSS:"); }
// Linux: writing 5 to clear_refs resets VmHWM to the current RSS.
void resetPeakRss() { std::ofstream("/proc/self/clear_refs") << "5"; }

}  // namespace detail

using namespace detail;

namespace {

namespace fs = std::filesystem;

// The default column's packing (written by `lbdem run cases/column.toml` as packing.csv) on an
// nx x ny lattice: the column (0.06 m x 0.18 m) laid along the lattice's long axis and scaled to
// it, disks of R_h = 0.8 times the contact radius (Table 1, the case default), as the fluid
// sees them.
std::vector<lbm::Disk> columnDisks(const std::vector<Particle>& particles, int nx, int ny) {
  constexpr double width = 0.06, height = 0.18;
  const double hydraulicRatio = CaseConfig::Particles{}.hydraulicRadiusRatio;  // Table 1
  const bool alongX = nx >= ny;
  const double cellsPerMetre = double(std::max(nx, ny)) / height;
  std::vector<lbm::Disk> disks;
  for (const Particle& q : particles) {
    lbm::Disk d;
    const double across = q.x / width * std::min(nx, ny), along = q.y * cellsPerMetre;
    d.x = alongX ? along : across;
    d.y = alongX ? across : along;
    d.r = hydraulicRatio * q.radius * cellsPerMetre;
    disks.push_back(d);
  }
  return disks;
}

// Times the solver's steps for about `seconds` after `warmup` steps (first touch, line lists)
// and as many to probe the step time: the row's seconds per step, MLUPS and resident memory
// per node (the peak, and what grew since rssBefore).
void timeSteps(MPI_Comm comm, lbm::FluidSolver& solver, double nodes, double seconds, int warmup,
               double rssBefore, ThreadGovernor& governor, BenchRow& row) {
  const auto step = [&] {
    solver.step();
    governor.afterStep();
  };
  for (int k = 0; k < warmup; ++k) step();
  if (governor.active()) {
    // An automatic team: timed once the governor has looked at the machine, as a run's steps
    // after its first quarter of a second are.
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < 0.3)
      step();
  }
  const double probe = timed(comm, [&] {
    for (int k = 0; k < warmup; ++k) step();
  });
  const long steps = std::max(long(warmup), long(seconds / std::max(probe / warmup, 1e-9)));
  const double elapsed = timed(comm, [&] {
    for (long k = 0; k < steps; ++k) step();
  });
  row.team = governor.threads();
  row.seconds = elapsed / double(steps);
  row.mlups = nodes / row.seconds / 1e6;
  double peak = peakRss(), grown = peakRss() - rssBefore;
  MPI_Allreduce(MPI_IN_PLACE, &peak, 1, MPI_DOUBLE, MPI_SUM, comm);
  MPI_Allreduce(MPI_IN_PLACE, &grown, 1, MPI_DOUBLE, MPI_SUM, comm);
  row.peakRssBytesPerNode = peak / nodes;
  row.solverBytesPerNode = grown / nodes;
}

// Puts the bed on the solver: the row's covered fraction and the solid field's bytes per node
// (everything it holds: cells, entries, footprints and the layout's work space); returns the
// bytes of its cells and entries over all ranks (what an update may read of it).
double putBed(MPI_Comm comm, lbm::FluidSolver& solver, lbm::SolidField& solids,
              const std::vector<lbm::Disk>& bed, double nodes, BenchRow& row) {
  solids.build(bed);
  solver.setSolids(&solids);
  double local[3] = {double(solids.cells().size()), double(solids.bytes()),
                     double(solids.cells().size() * sizeof(lbm::SolidField::Cell) +
                            solids.entries().size() * sizeof(lbm::SolidField::Entry))};
  MPI_Allreduce(MPI_IN_PLACE, local, 3, MPI_DOUBLE, MPI_SUM, comm);
  row.coveredFraction = local[0] / nodes;
  row.solidBytesPerNode = local[1] / nodes;
  return local[2];
}

// Bytes of one stored population.
double populationBytes(lbm::Precision p) { return p == lbm::Precision::Single ? 4.0 : 8.0; }

// MLUPS of the fluid kernel on a periodic nx x ny lattice (BGK, tau 0.55 as in the column),
// with the packed bed when `disks` is not empty.
BenchRow measureKernel(MPI_Comm comm, int nx, int ny, int threads,
                       const std::vector<lbm::Disk>& disks, double seconds,
                       lbm::Precision precision) {
  const TeamChoice team = chooseTeam(threads, comm);
  omp_set_num_threads(team.count);
  ThreadGovernor governor(team.count, team.automatic);
  resetPeakRss();
  const double rssBefore = currentRss();
  lbm::Decomposition decomposition(comm, nx, ny, {true, true});
  lbm::FluidParameters p;
  p.collision = lbm::CollisionModel::Bgk;
  p.tau = 0.55;
  p.precision = precision;
  for (auto& side : p.sides) side.type = lbm::BoundaryType::Periodic;
  lbm::FluidSolver solver(decomposition, p);
  solver.initialiseEquilibrium(1.0, 0.02, 0.01);
  std::unique_ptr<lbm::SolidField> solids;
  BenchRow row;
  row.precision = precision;
  row.kind = disks.empty() ? BenchRow::Case::Fluid : BenchRow::Case::PackedBed;
  row.name = disks.empty() ? "fluid" : "packed_bed";
  row.nx = nx;
  row.ny = ny;
  MPI_Comm_size(comm, &row.ranks);
  row.threads = threads;
  const double nodes = double(nx) * ny;
  double solidBytes = 0.0;
  if (!disks.empty()) {
    solids = std::make_unique<lbm::SolidField>(decomposition, solver.layout());
    solidBytes = putBed(comm, solver, *solids, disks, nodes, row);
  }
  timeSteps(comm, solver, nodes, seconds, 5, rssBefore, governor, row);
  row.bytesPerUpdate = 2.0 * populationBytes(precision) * lbm::D2Q9::Q + solidBytes / nodes;
  return row;
}

// A random bed of spheres of radius r (lattice units) in a periodic n^3 box at the volume
// fraction `fraction`: random sequential addition without overlaps (nearest periodic images),
// from a fixed seed. At 0.3 with r = 6 the solid pass covers about 40 % of the nodes, a
// poured bed's share.
std::vector<lbm::Disk> randomSpheres(std::array<int, 3> n, double r, double fraction) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double volume = double(n[0]) * n[1] * n[2];
  const std::size_t count = std::size_t(fraction * volume / (4.0 / 3.0 * M_PI * r * r * r));
  std::vector<lbm::Disk> spheres;
  for (long attempt = 0; spheres.size() < count && attempt < 200L * long(count) + 1000; ++attempt) {
    lbm::Disk d;
    d.x = unit(rng) * n[0];
    d.y = unit(rng) * n[1];
    d.z = unit(rng) * n[2];
    d.r = r;
    const bool free = std::none_of(spheres.begin(), spheres.end(), [&](const lbm::Disk& o) {
      double dist2 = 0.0;
      const double delta[3] = {d.x - o.x, d.y - o.y, d.z - o.z};
      for (int a = 0; a < 3; ++a) {
        const double dd = delta[a] - n[a] * std::nearbyint(delta[a] / n[a]);
        dist2 += dd * dd;
      }
      return dist2 < 4.0 * r * r;
    });
    if (free) spheres.push_back(d);
  }
  return spheres;
}

// MLUPS of the D3Q19 kernel on a periodic nx x ny x nz box (BGK, tau 0.55), with a bed of
// spheres when `spheres` is not empty.
BenchRow measureKernel3D(MPI_Comm comm, std::array<int, 3> n, int threads, double seconds,
                         lbm::Precision precision, const std::vector<lbm::Disk>& spheres = {}) {
  const TeamChoice team = chooseTeam(threads, comm);
  omp_set_num_threads(team.count);
  ThreadGovernor governor(team.count, team.automatic);
  resetPeakRss();
  const double rssBefore = currentRss();
  lbm::Decomposition decomposition(comm, n, {true, true, true});
  lbm::FluidParameters p;
  p.collision = lbm::CollisionModel::Bgk;
  p.tau = 0.55;
  p.precision = precision;
  for (auto& side : p.sides) side.type = lbm::BoundaryType::Periodic;
  lbm::FluidSolver solver(decomposition, p);
  solver.initialiseEquilibrium(1.0, 0.02, 0.01, 0.005);
  BenchRow row;
  row.precision = precision;
  row.kind = spheres.empty() ? BenchRow::Case::Fluid3D : BenchRow::Case::PackedBed3D;
  row.name = spheres.empty() ? "fluid3d" : "packed_bed3d";
  row.nx = n[0];
  row.ny = n[1];
  row.nz = n[2];
  MPI_Comm_size(comm, &row.ranks);
  row.threads = threads;
  const double nodes = double(n[0]) * n[1] * n[2];
  std::unique_ptr<lbm::SolidField> solids;
  double solidBytes = 0.0;
  if (!spheres.empty()) {
    solids = std::make_unique<lbm::SolidField>(decomposition, solver.layout());
    solidBytes = putBed(comm, solver, *solids, spheres, nodes, row);
  }
  timeSteps(comm, solver, nodes, seconds, 2, rssBefore, governor, row);
  row.bytesPerUpdate = 2.0 * populationBytes(precision) * lbm::D3Q19::Q + solidBytes / nodes;
  if (!spheres.empty()) {
    double pass = double(solver.solidPassBytes());
    MPI_Allreduce(MPI_IN_PLACE, &pass, 1, MPI_DOUBLE, MPI_SUM, comm);
    row.passBytesPerNode = pass / nodes;
  }
  return row;
}

// The CPU model (/proc/cpuinfo's "model name") and the widest vector instruction set this
// build was compiled for, so that figures from two machines are never compared blind.
std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  }
  return "unknown CPU";
}

const char* builtFor() {
#if defined(__AVX512F__)
  return "AVX-512";
#elif defined(__AVX2__)
  return "AVX2";
#elif defined(__AVX__)
  return "AVX";
#else
  return "SSE2";
#endif
}

// One coupled step of the poured column: the case run for `steps` lattice steps without
// output, the LBM, mapping and DEM shares taken from the run's own timers.
BenchRow measureCoupled(MPI_Comm comm, const std::string& casePath, int threads, long steps,
                        std::vector<std::string> overrides = {}) {
  if (threads > 0) omp_set_num_threads(threads);  // 0: the run chooses and governs its team
  overrides.insert(
      overrides.end(),
      {fmt::format("run.max_steps={}", steps), "run.end_time=1e9", "run.steady_tolerance=0",
       "output.vtk=false", "output.hdf5=false", fmt::format("parallel.threads={}", threads)});
  const CaseConfig config = loadCase(casePath, overrides);
  std::string dir;
  if (isRoot(comm)) {
    dir = (fs::temp_directory_path() / fmt::format("lbdem-bench-{}", ::getpid())).string();
  }
  dir = broadcast(dir, comm);
  Simulation simulation(config, comm);
  RunOptions options;
  options.outDir = dir;
  options.overwrite = true;
  options.quiet = true;
  const RunResult r = simulation.run(options);
  MPI_Barrier(comm);
  if (isRoot(comm)) fs::remove_all(dir);
  BenchRow row;
  const bool threeD = config.domain.threeD();
  row.kind = threeD ? BenchRow::Case::Coupled3D : BenchRow::Case::Coupled;
  row.name = threeD ? "coupled3d" : "coupled";
  row.nx = config.domain.nx;
  row.ny = config.domain.ny;
  row.nz = config.domain.nz;
  MPI_Comm_size(comm, &row.ranks);
  row.threads = threads;
  const double n = double(std::max(1L, r.steps));
  row.team = r.fewestThreads > 0 ? r.fewestThreads : threads;
  row.lbmSeconds = r.lbmSeconds / n;
  row.mapSeconds = r.mapSeconds / n;
  row.demSeconds = r.demSeconds / n;
  row.seconds = row.lbmSeconds + row.mapSeconds + row.demSeconds;
  row.mlups = double(row.nx) * row.ny * row.nz / row.seconds / 1e6;
  row.bytesPerUpdate = threeD ? 2.0 * 8.0 * lbm::D3Q19::Q : 144.0;
  row.particles = long(r.particles.size());
  return row;
}

}  // namespace

int runBench(const BenchOptions& o, MPI_Comm comm) {
  const bool root = isRoot(comm);
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  const std::string packingFile = o.packingFile.empty()
                                      ? std::string(LBDEM_SOURCE_DIR) + "/cases/column_packing.csv"
                                      : o.packingFile;
  const std::string coupledCase = o.coupledCase.empty()
                                      ? std::string(LBDEM_SOURCE_DIR) + "/cases/pour_column.toml"
                                      : o.coupledCase;
  const std::string coupled3dCase =
      o.coupled3dCase.empty() ? std::string(LBDEM_SOURCE_DIR) + "/cases/pour_cylinder3d.toml"
                              : o.coupled3dCase;
  const std::vector<Particle> packing = readParticleFile(packingFile);
  const double seconds = o.quick ? 0.05 : o.secondsPerMeasurement;
  auto say = [&](const std::string& text) {
    if (!root) return;
    fmt::print("{}", text);
    std::fflush(stdout);
  };

  // 256 MiB per array and rank (3 arrays): far beyond any cache.
  const std::size_t n = o.quick ? (std::size_t(1) << 22) : (std::size_t(1) << 25);
  std::vector<Bandwidth> bandwidth;
  say(fmt::format("lbdem bench on {} ({} cores), built for {}\n", cpuModel(), omp_get_num_procs(),
                  builtFor()));
  say(
      fmt::format("lbdem bench: {} rank(s); memory bandwidth ({} MiB arrays; the limit is the best "
                  "of the three):\n",
                  ranks, n * 8 >> 20));
  std::vector<int> teams;  // each thread count asked for, the automatic one as it starts
  for (int t : o.threads) {
    const int team = chooseTeam(t, comm).count;
    if (std::find(teams.begin(), teams.end(), team) == teams.end()) teams.push_back(team);
  }
  for (int t : teams) {
    bandwidth.push_back(measureBandwidth(comm, t, n));
    say(fmt::format(
        "  {} thread(s)/rank: copy {:.1f} GB/s, triad {:.1f} GB/s, in-place update {:.1f} GB/s\n",
        t, bandwidth.back().copy / 1e9, bandwidth.back().triad / 1e9,
        bandwidth.back().update / 1e9));
  }
  auto limitBandwidth = [&](int threads) {
    for (const Bandwidth& b : bandwidth) {
      if (b.threads == threads) return b.best();
    }
    return bandwidth.back().best();
  };

  std::vector<BenchRow> rows;
  auto finish = [&](BenchRow row) {
    const double limit = limitBandwidth(row.team) / row.bytesPerUpdate / 1e6;
    row.fractionOfLimit = row.mlups / limit;
    using Case = BenchRow::Case;
    const bool coupled = row.kind == Case::Coupled || row.kind == Case::Coupled3D;
    const bool threeD = row.kind == Case::Fluid3D || row.kind == Case::PackedBed3D ||
                        row.kind == Case::Solute3D || row.kind == Case::SoluteBed3D ||
                        row.kind == Case::Coupled3D;
    std::string extra = threeD ? fmt::format("  {} x {} x {}", row.nx, row.ny, row.nz) : "";
    if (row.kind == Case::PackedBed || row.kind == Case::PackedBed3D)
      extra += fmt::format("  {:.0f} % of nodes covered", 100 * row.coveredFraction);
    if (row.kind == Case::SoluteBed || row.kind == Case::SoluteBed3D)
      extra += fmt::format("  {:.0f} % of nodes solid", 100 * row.coveredFraction);
    if (row.kind == Case::PackedBed3D)
      extra += fmt::format(" (solid field {:.1f} B/node, the update's lists {:.1f} B/node)",
                           row.solidBytesPerNode, row.passBytesPerNode);
    if (!coupled) {
      extra += fmt::format("  peak RSS {:.0f} B/node (solver {:.0f})", row.peakRssBytesPerNode,
                           row.solverBytesPerNode);
    } else {
      extra += fmt::format(
          "  {} particles, per step {:.3f} ms: LBM {:.3f}, mapping {:.3f}, DEM {:.3f} ms ({:.2f} x "
          "LBM)",
          row.particles, 1e3 * row.seconds, 1e3 * row.lbmSeconds, 1e3 * row.mapSeconds,
          1e3 * row.demSeconds, row.seconds / row.lbmSeconds);
    }
    say(fmt::format(
        "  {:<12} {:<6} {:>5} x {:<4} {} x {}  {:7.1f} MLUPS  {:5.1f} B/update  {:5.1f} % of "
        "{:.0f} MLUPS{}\n",
        row.name, lbm::precisionName(row.precision), row.nx, row.ny, row.ranks,
        row.threads > 0 ? std::to_string(row.threads) : fmt::format("auto (ran {})", row.team),
        row.mlups, row.bytesPerUpdate, 100 * row.fractionOfLimit, limit, extra));
    rows.push_back(row);
  };

  auto wanted = [&](const char* name) {
    return std::find(o.cases.begin(), o.cases.end(), name) != o.cases.end();
  };
  say("case         precision lattice     ranks x threads\n");
  for (const auto& size : o.sizes) {
    for (const lbm::Precision precision : o.precisions) {
      if (wanted("fluid")) {
        for (int t : o.threads)
          finish(measureKernel(comm, size[0], size[1], t, {}, seconds, precision));
      }
      if (wanted("packed_bed")) {
        const auto disks = columnDisks(packing, size[0], size[1]);
        for (int t : o.threads)
          finish(measureKernel(comm, size[0], size[1], t, disks, seconds, precision));
      }
    }
  }
  if (wanted("fluid3d")) {
    const std::vector<std::array<int, 3>> sizes3d =
        o.quick ? std::vector<std::array<int, 3>>{{32, 32, 32}} : o.sizes3d;
    for (const lbm::Precision precision : o.precisions) {
      for (const auto& size : sizes3d) {
        for (int t : o.threads) finish(measureKernel3D(comm, size, t, seconds, precision));
      }
    }
  }
  if (wanted("packed_bed3d")) {
    const std::array<int, 3> size =
        o.quick ? std::array<int, 3>{32, 32, 32} : std::array<int, 3>{128, 128, 128};
    const auto spheres = randomSpheres(size, o.quick ? 4.0 : 6.0, 0.3);
    for (const lbm::Precision precision : o.precisions) {
      for (int t : o.threads) finish(measureKernel3D(comm, size, t, seconds, precision, spheres));
    }
  }
  // The solute lattice: the 2D sizes (the column's bed laid on them as for packed_bed, the
  // nodes inside its disks solid), and the 3D boxes of fluid3d and packed_bed3d.
  for (const auto& size : o.sizes) {
    const std::array<int, 3> n{size[0], size[1], 1};
    for (const lbm::Precision precision : o.precisions) {
      if (wanted("solute")) {
        for (int t : o.threads)
          finish(measureSolute<lbm::D2Q5>(comm, n, t, seconds, {}, precision));
      }
      if (wanted("solute_bed")) {
        const auto disks = columnDisks(packing, size[0], size[1]);
        for (int t : o.threads)
          finish(measureSolute<lbm::D2Q5>(comm, n, t, seconds, disks, precision));
      }
    }
  }
  const std::array<int, 3> soluteBox =
      o.quick ? std::array<int, 3>{32, 32, 32} : std::array<int, 3>{128, 128, 128};
  if (wanted("solute3d")) {
    const std::vector<std::array<int, 3>> sizes3d =
        o.quick ? std::vector<std::array<int, 3>>{soluteBox} : o.sizes3d;
    for (const lbm::Precision precision : o.precisions) {
      for (const auto& size : sizes3d) {
        for (int t : o.threads)
          finish(measureSolute<lbm::D3Q7>(comm, size, t, seconds, {}, precision));
      }
    }
  }
  if (wanted("solute_bed3d")) {
    const auto spheres = randomSpheres(soluteBox, o.quick ? 4.0 : 6.0, 0.3);
    for (const lbm::Precision precision : o.precisions) {
      for (int t : o.threads)
        finish(measureSolute<lbm::D3Q7>(comm, soluteBox, t, seconds, spheres, precision));
    }
  }
  if (wanted("coupled")) {
    for (int t : o.threads) finish(measureCoupled(comm, coupledCase, t, o.quick ? 10 : 600));
  }
  if (wanted("coupled3d")) {
    // Quick: the same bed on a lattice twice as coarse (52 x 52 x 100, the same time step), a
    // few steps.
    const std::vector<std::string> quick = {"domain.dx=1.2e-3", "fluid.tau=0.503125"};
    for (int t : o.threads) {
      finish(measureCoupled(comm, coupled3dCase, t, o.quick ? 3 : 40,
                            o.quick ? quick : std::vector<std::string>{}));
    }
  }

  if (root && !o.jsonFile.empty()) {
    nlohmann::json j;
    j["note"] =
        "lbdem bench: bandwidth in bytes/s (the largest of the non-temporal copy and triad and the "
        "in-place "
        "update, all ranks); "
        "fraction_of_limit = mlups * bytes_per_update / bandwidth at the row's threads";
    j["ranks"] = ranks;
    j["cpu"] = cpuModel();
    j["built_for"] = builtFor();
    j["cores"] = omp_get_num_procs();
    j["bandwidth_bytes_per_s"] = 0.0;
    for (const Bandwidth& b : bandwidth) {
      j["bandwidth_by_threads"].push_back({{"threads", b.threads},
                                           {"copy_bytes_per_s", b.copy},
                                           {"triad_bytes_per_s", b.triad},
                                           {"update_bytes_per_s", b.update}});
      j["bandwidth_bytes_per_s"] = std::max(j["bandwidth_bytes_per_s"].get<double>(), b.best());
    }
    for (const BenchRow& r : rows) {
      nlohmann::json row = {{"case", r.name},
                            {"precision", std::string(lbm::precisionName(r.precision))},
                            {"nx", r.nx},
                            {"ny", r.ny},
                            {"nz", r.nz},
                            {"ranks", r.ranks},
                            {"threads", r.threads},
                            {"team", r.team},
                            {"mlups", r.mlups},
                            {"bytes_per_update", r.bytesPerUpdate},
                            {"fraction_of_limit", r.fractionOfLimit},
                            {"seconds_per_step", r.seconds}};
      const bool coupled = r.kind == BenchRow::Case::Coupled || r.kind == BenchRow::Case::Coupled3D;
      if (r.kind == BenchRow::Case::PackedBed || r.kind == BenchRow::Case::PackedBed3D ||
          r.kind == BenchRow::Case::SoluteBed || r.kind == BenchRow::Case::SoluteBed3D)
        row["covered_fraction"] = r.coveredFraction;
      if (r.kind == BenchRow::Case::PackedBed3D)
        row["solid_field_bytes_per_node"] = r.solidBytesPerNode;
      if (r.kind == BenchRow::Case::PackedBed3D)
        row["update_list_bytes_per_node"] = r.passBytesPerNode;
      if (!coupled) {
        row["peak_rss_bytes_per_node"] = r.peakRssBytesPerNode;
        row["solver_bytes_per_node"] = r.solverBytesPerNode;
      }
      if (coupled) {
        row["particles"] = r.particles;
        row["lbm_seconds_per_step"] = r.lbmSeconds;
        row["mapping_seconds_per_step"] = r.mapSeconds;
        row["dem_seconds_per_step"] = r.demSeconds;
        row["coupled_over_lbm"] = r.seconds / r.lbmSeconds;
      }
      j["results"].push_back(row);
    }
    writeAtomically(o.jsonFile, j.dump(2) + "\n");  // io::WriteError: one line, exit 1
    fmt::print("wrote {}\n", o.jsonFile);
  }
  return 0;
}

}  // namespace lbdem::coupling
