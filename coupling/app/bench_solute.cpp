// lbdem bench's solute rows (measureSolute): the solute lattice alone (D2Q5, D3Q7) in a periodic
// box split over the ranks, pure or with a bed of disks or spheres solid, in double or single
// precision, its MLUPS, the bytes a step moves per node and its resident set.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "advection_diffusion.h"
#include "bench_internal.h"
#include "decomposition.h"
#include "thread_governor.h"
#include "transport_exchange.h"

namespace lbdem::coupling::detail {

template <class L>
BenchRow measureSolute(MPI_Comm comm, std::array<int, 3> n, int threads, double seconds,
                       const std::vector<lbm::Disk>& bed, lbm::Precision precision) {
  constexpr int D = L::D;
  const TeamChoice team = chooseTeam(threads, comm);
  omp_set_num_threads(team.count);
  resetPeakRss();
  const double rssBefore = currentRss();
  std::optional<lbm::Decomposition> decomposition;
  if (D == 2) {
    decomposition.emplace(comm, n[0], n[1], std::array<bool, 2>{true, true});
  } else {
    decomposition.emplace(comm, n, std::array<bool, 3>{true, true, true});
  }
  const lbm::Box& box = decomposition->local();
  lbm::TransportParameters p;
  p.diffusivity = 0.01;
  p.precision = precision;
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  for (auto& side : p.sides) side.type = lbm::TransportSideType::Periodic;
  if (ranks > 1) {
    for (auto& side : p.sides) side.type = lbm::TransportSideType::ZeroFlux;
    lbm::markNeighbourSides(*decomposition, p.sides);
  }
  lbm::AdvectionDiffusion<L> solute({box.nx, box.ny, box.nz}, p);
  const std::size_t nodes = solute.nodes();
  std::array<std::vector<double>, D> u;
  const double speed[3] = {0.02, 0.01, 0.005};
  for (int a = 0; a < D; ++a) u[std::size_t(a)].assign(nodes, speed[a]);
  solute.setVelocity(std::move(u));
  std::vector<std::uint8_t> solid(nodes, 0);
  double covered = 0.0;
  for (const lbm::Disk& d : bed) {
    const int r = int(std::ceil(d.r));
    const double centre[3] = {d.x, d.y, d.z};
    int lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    for (int a = 0; a < D; ++a) {
      lo[a] = int(std::floor(centre[a])) - r;
      hi[a] = int(std::floor(centre[a])) + r + 2;
    }
    for (int z = lo[2]; z < hi[2]; ++z) {
      for (int y = lo[1]; y < hi[1]; ++y) {
        for (int x = lo[0]; x < hi[0]; ++x) {
          const int g[3] = {x, y, z};
          double dist2 = 0.0;
          int local[3] = {0, 0, 0};
          bool inside = true;
          for (int a = 0; a < D; ++a) {
            const double dd = g[a] + 0.5 - centre[a];
            dist2 += dd * dd;
            const int wrapped = ((g[a] % n[a]) + n[a]) % n[a];
            local[a] = wrapped - box.start(a);
            inside = inside && local[a] >= 0 && local[a] < box.size(a);
          }
          if (inside && dist2 < d.r * d.r) solid[solute.node(local[0], local[1], local[2])] = 1;
        }
      }
    }
  }
  for (std::uint8_t s : solid) covered += s;
  solute.setSolid(solid);
  solute.setConcentration(std::vector<double>(nodes, 1.0));
  lbm::TransportExchange<L> exchange(*decomposition);
  exchange.shareSolid(solute);
  BenchRow row;
  const bool threeD = D == 3;
  row.kind = threeD ? (bed.empty() ? BenchRow::Case::Solute3D : BenchRow::Case::SoluteBed3D)
                    : (bed.empty() ? BenchRow::Case::Solute : BenchRow::Case::SoluteBed);
  row.name = threeD ? (bed.empty() ? "solute3d" : "solute_bed3d")
                    : (bed.empty() ? "solute" : "solute_bed");
  row.precision = precision;
  row.nx = n[0];
  row.ny = n[1];
  row.nz = D == 3 ? n[2] : 1;
  row.ranks = ranks;
  row.threads = threads;
  row.team = team.count;
  const double total = double(n[0]) * n[1] * (D == 3 ? n[2] : 1);
  const auto step = [&] { exchange.step(solute); };
  const int warmup = 5;
  for (int k = 0; k < warmup; ++k) step();
  const double probe = timed(comm, [&] {
    for (int k = 0; k < warmup; ++k) step();
  });
  const long steps = std::max(long(warmup), long(seconds / std::max(probe / warmup, 1e-9)));
  const double elapsed = timed(comm, [&] {
    for (long k = 0; k < steps; ++k) step();
  });
  row.seconds = elapsed / double(steps);
  row.mlups = total / row.seconds / 1e6;
  double sums[4] = {solute.bytesPerUpdate() * double(nodes), covered, peakRss(),
                    peakRss() - rssBefore};
  MPI_Allreduce(MPI_IN_PLACE, sums, 4, MPI_DOUBLE, MPI_SUM, comm);
  row.bytesPerUpdate = sums[0] / total;
  row.coveredFraction = sums[1] / total;
  row.peakRssBytesPerNode = sums[2] / total;
  row.solverBytesPerNode = sums[3] / total;
  return row;
}

template BenchRow measureSolute<lbm::D2Q5>(MPI_Comm, std::array<int, 3>, int, double,
                                           const std::vector<lbm::Disk>&, lbm::Precision);
template BenchRow measureSolute<lbm::D3Q7>(MPI_Comm, std::array<int, 3>, int, double,
                                           const std::vector<lbm::Disk>&, lbm::Precision);

}  // namespace lbdem::coupling::detail
