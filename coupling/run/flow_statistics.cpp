#include "flow_statistics.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace lbdem::coupling {

namespace {

// Calls fn(k, u_n) for the local nodes of the first layer along a side of the domain (this
// rank must touch it), with k the node in m and u_n its outward normal velocity.
template <class Fn>
void forEachSideNode(lbm::Side side, const lbm::MacroscopicFields& m, Fn&& fn) {
  const int axis = lbm::axisOf(side);
  const int n[3] = {m.nx, m.ny, m.nz};
  const std::array<int, 3> normal = lbm::inwardNormal(side);
  int first[3] = {0, 0, 0}, last[3] = {m.nx - 1, m.ny - 1, m.nz - 1};
  first[axis] = last[axis] = lbm::endOf(side) < 0 ? 0 : n[axis] - 1;
  for (int z = first[2]; z <= last[2]; ++z) {
    for (int y = first[1]; y <= last[1]; ++y) {
      for (int x = first[0]; x <= last[0]; ++x) {
        const std::size_t k = m.at(x, y, z);
        const double un = m.threeD()
                              ? m.ux[k] * normal[0] + m.uy[k] * normal[1] + m.uz[k] * normal[2]
                              : m.ux[k] * normal[0] + m.uy[k] * normal[1];
        fn(k, -un);
      }
    }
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
  constexpr int kS = lbm::kSides;
  double sums[2 + 3 * kS] = {};
  double maxSpeed = 0.0;
  const std::vector<double> solid = solids ? solids->fractionField() : std::vector<double>();
  std::size_t node = 0;  // x + nx (y + ny z), the order of fractionField()
  for (int z = 0; z < m.nz; ++z) {
    for (int y = 0; y < m.ny; ++y) {
      for (int x = 0; x < m.nx; ++x, ++node) {
        const std::size_t k = m.at(x, y, z);
        const double fluid = solids ? 1.0 - solid[node] : 1.0;
        const double s = u.velocityToSI(m.threeD() ? std::hypot(m.ux[k], m.uy[k], m.uz[k])
                                                   : std::hypot(m.ux[k], m.uy[k]));
        sums[0] += fluid * s;
        sums[1] += fluid;
        if (fluid > 0.0) maxSpeed = std::max(maxSpeed, s);
      }
    }
  }
  const auto& d = config.domain;
  // The area of a node's face: dx^2 in 3D, dx per unit depth in 2D.
  const double face = d.threeD() ? d.dx * d.dx : d.dx;
  const int n[3] = {d.nx, d.ny, d.nz};
  const bool incompressible = config.fluid.equilibrium == lbm::EquilibriumModel::Incompressible;
  for (int s = 0; s < 2 * d.dimension; ++s) {
    const lbm::Side side = lbm::Side(s);
    if (!decomposition.touches(side) || config.sides[s].type == lbm::BoundaryType::Periodic) {
      continue;
    }
    double nodes = 1.0;
    for (int a = 0; a < d.dimension; ++a) {
      if (a != lbm::axisOf(side)) nodes *= n[a];
    }
    // A bounce-back wall carries no flux by construction: every population leaving through a wall
    // link comes back on the opposite link, so the link flux is exactly zero. The first layer of
    // nodes, half a cell inside, has a small u_n (2.7e-4 of the throughflow in the default
    // column) that is not a flux through the wall: walls report zero, open sides the node sum.
    const bool wall = config.sides[s].type == lbm::BoundaryType::Wall;
    forEachSideNode(side, m, [&](std::size_t k, double un) {
      if (!wall) {
        sums[2 + s] += u.velocityToSI(un) * face;
        // Mass flux / rho_0: j = rho u, or rho_0 u with the incompressible equilibrium.
        const double rhoJ = incompressible ? 1.0 : m.rho[k];
        sums[2 + kS + s] += u.velocityToSI(un) * face * rhoJ;
      }
      sums[2 + 2 * kS + s] += m.rho[k] / nodes;
    });
  }
  const MPI_Comm comm = decomposition.comm();
  MPI_Allreduce(MPI_IN_PLACE, sums, 2 + 3 * kS, MPI_DOUBLE, MPI_SUM, comm);
  MPI_Allreduce(MPI_IN_PLACE, &maxSpeed, 1, MPI_DOUBLE, MPI_MAX, comm);
  FlowStatistics f;
  f.meanSpeed = sums[1] > 0 ? sums[0] / sums[1] : 0.0;
  f.maxSpeed = maxSpeed;
  for (int s = 0; s < kS; ++s) {
    f.outwardFlux[s] = sums[2 + s];
    f.outwardMassFlux[s] = sums[2 + kS + s];
    f.sidePressure[s] = u.pressureToSI(sums[2 + 2 * kS + s]);
  }
  return f;
}

}  // namespace lbdem::coupling
