#include "flow_statistics.h"

#include <algorithm>
#include <cmath>

namespace lbdem::coupling {

namespace {

// Inward unit normal of each side, as (x, y).
constexpr std::array<std::array<int, 2>, 4> inwardNormal = {{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};

// Calls fn(k, u_n) for the local nodes of the first layer along a side of the domain (this
// rank must touch it), with k the node in m and u_n its outward normal velocity.
template <class Fn>
void forEachSideNode(lbm::Side side, const lbm::MacroscopicFields& m, Fn&& fn) {
  const int s = int(side);
  const bool vertical = s < 2;
  const int along = vertical ? m.ny : m.nx;
  for (int a = 0; a < along; ++a) {
    const int x = vertical ? (s == 0 ? 0 : m.nx - 1) : a;
    const int y = vertical ? a : (s == 2 ? 0 : m.ny - 1);
    const std::size_t k = m.at(x, y);
    fn(k, -(m.ux[k] * inwardNormal[s][0] + m.uy[k] * inwardNormal[s][1]));
  }
}

}  // namespace

double outwardLatticeFlux(const lbm::Decomposition& decomposition, lbm::Side side,
                          const lbm::MacroscopicFields& m) {
  double flux = 0.0;
  if (decomposition.touches(side)) {
    forEachSideNode(side, m, [&](std::size_t, double un) { flux += un; });
  }
  MPI_Allreduce(MPI_IN_PLACE, &flux, 1, MPI_DOUBLE, MPI_SUM, decomposition.comm());
  return flux;
}

FlowStatistics flowStatistics(const CaseConfig& config, const lbm::Decomposition& decomposition,
                              const lbm::MacroscopicFields& m, const lbm::SolidField* solids) {
  const lbm::Units& u = config.units;
  // weighted speed, fluid area; per side: outward volume flux, mass flux / rho_0, mean density
  double sums[14] = {};
  double maxSpeed = 0.0;
  for (int y = 0; y < m.ny; ++y) {
    for (int x = 0; x < m.nx; ++x) {
      const std::size_t k = m.at(x, y);
      const double fluid = solids ? 1.0 - solids->fraction(x, y) : 1.0;
      const double s = u.velocityToSI(std::hypot(m.ux[k], m.uy[k]));
      sums[0] += fluid * s;
      sums[1] += fluid;
      if (fluid > 0.0) maxSpeed = std::max(maxSpeed, s);
    }
  }
  for (lbm::Side side : lbm::allSides) {
    const int s = int(side);
    if (!decomposition.touches(side) || config.sides[s].type == lbm::BoundaryType::Periodic) {
      continue;
    }
    const double nodes = s < 2 ? config.domain.ny : config.domain.nx;
    // A bounce-back wall carries no flux by construction: every population leaving through a wall
    // link comes back on the opposite link, so the link flux is exactly zero. The first layer of
    // nodes, half a cell inside, has a small u_n (2.7e-4 of the throughflow in the default
    // column) that is not a flux through the wall: walls report zero, open sides the node sum.
    const bool wall = config.sides[s].type == lbm::BoundaryType::Wall;
    forEachSideNode(side, m, [&](std::size_t k, double un) {
      if (!wall) {
        sums[2 + s] += u.velocityToSI(un) * config.domain.dx;
        sums[6 + s] += u.velocityToSI(un) * config.domain.dx * m.rho[k];  // mass flux / rho_0
      }
      sums[10 + s] += m.rho[k] / nodes;
    });
  }
  const MPI_Comm comm = decomposition.comm();
  MPI_Allreduce(MPI_IN_PLACE, sums, 14, MPI_DOUBLE, MPI_SUM, comm);
  MPI_Allreduce(MPI_IN_PLACE, &maxSpeed, 1, MPI_DOUBLE, MPI_MAX, comm);
  FlowStatistics f;
  f.meanSpeed = sums[1] > 0 ? sums[0] / sums[1] : 0.0;
  f.maxSpeed = maxSpeed;
  for (int s = 0; s < 4; ++s) {
    f.outwardFlux[s] = sums[2 + s];
    f.outwardMassFlux[s] = sums[6 + s];
    f.sidePressure[s] = u.pressureToSI(sums[10 + s]);
  }
  return f;
}

}  // namespace lbdem::coupling
