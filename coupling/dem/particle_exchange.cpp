#include "particle_exchange.h"

#include <algorithm>

namespace lbdem::coupling {

std::vector<Particle> gatherBed(const DemEngine& engine, MPI_Comm comm) {
  if (engine.replicated()) return engine.particles();
  // Each owned particle as kValues doubles (the id exact up to 2^53).
  constexpr int kValues = 12;
  std::vector<double> mine;
  for (const Particle& q : engine.particles()) {
    if (!q.ghost) {
      mine.insert(mine.end(), {double(q.id), q.x, q.y, q.radius, q.vx, q.vy, q.omega, q.z, q.vz,
                               q.omegaX, q.omegaY, double(q.clump)});
    }
  }
  int size = 1;
  MPI_Comm_size(comm, &size);
  int count = int(mine.size());
  std::vector<int> counts(size), displs(size);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  int total = 0;
  for (int r = 0; r < size; ++r) displs[r] = total, total += counts[r];
  std::vector<double> all(total);
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                 MPI_DOUBLE, comm);
  std::vector<Particle> out(std::size_t(total / kValues));
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double* v = &all[kValues * k];
    out[k] = {long(v[0]), v[1], v[2], v[3], v[4],  v[5],       v[6],
              false,      v[7], v[8], v[9], v[10], long(v[11])};
  }
  std::sort(out.begin(), out.end(),
            [](const Particle& a, const Particle& b) { return a.id < b.id; });
  return out;
}

std::vector<HydrodynamicLoad> loadsForEngine(const DemEngine& engine,
                                             const std::vector<Particle>& bed,
                                             const std::vector<HydrodynamicLoad>& loads) {
  if (engine.replicated()) return loads;
  const std::vector<Particle> local = engine.particles();
  std::vector<HydrodynamicLoad> out(local.size());
  for (std::size_t k = 0; k < local.size(); ++k) {
    if (local[k].ghost) continue;
    const auto it = std::lower_bound(bed.begin(), bed.end(), local[k].id,
                                     [](const Particle& p, long id) { return p.id < id; });
    if (it != bed.end() && it->id == local[k].id) out[k] = loads[std::size_t(it - bed.begin())];
  }
  return out;
}

}  // namespace lbdem::coupling
