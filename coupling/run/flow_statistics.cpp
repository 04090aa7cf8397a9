#include "flow_statistics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "block_slabs.h"

namespace lbdem::coupling {

namespace {

// Calls fn(k, u_n) for the nodes of m that lie in the first layer along a side of the domain
// (this rank must touch it), with k the node in m and u_n its outward normal velocity. m holds
// the part `region` of the local block (local coordinates), whose sizes are `block`'s.
template <class Fn>
void forEachSideNode(lbm::Side side, const lbm::MacroscopicFields& m, const lbm::Box& region,
                     const lbm::Box& block, Fn&& fn) {
  const int axis = lbm::axisOf(side);
  const int layer = lbm::endOf(side) < 0 ? 0 : block.size(axis) - 1;  // in the block
  if (layer < region.start(axis) || layer >= region.start(axis) + region.size(axis)) return;
  const std::array<int, 3> normal = lbm::inwardNormal(side);
  int first[3] = {0, 0, 0}, last[3] = {m.nx - 1, m.ny - 1, m.nz - 1};
  first[axis] = last[axis] = layer - region.start(axis);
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

// The whole of m as the region of a block of its own sizes.
lbm::Box wholeOf(const lbm::MacroscopicFields& m) { return lbm::Box{0, 0, m.nx, m.ny, 0, m.nz}; }

// The sums behind FlowStatistics, added a part of the local block at a time (the whole block at
// once, or slab by slab) and reduced over ranks by result(): the formulas exist only here.
// Each node's order within each sum is that of the block's node order (x fastest, then y, then
// z) whenever the parts are added in that order, as both overloads do.
class FlowSums {
 public:
  // block: the local block's sizes (origin 0); solids: none without particles.
  FlowSums(const CaseConfig& config, const lbm::Decomposition& decomposition, const lbm::Box& block,
           const lbm::SolidField* solids)
      : config_(config), decomposition_(decomposition), block_(block), solids_(solids) {}

  // The moments m of the part `region` of the block (local coordinates).
  void add(const lbm::MacroscopicFields& m, const lbm::Box& region) {
    const lbm::Units& u = config_.units;
    if (solids_) {
      fluid_.resize(std::size_t(region.cells()));
      solids_->fractions(region, fluid_.data());
    }
    for (int z = 0; z < m.nz; ++z) {
      for (int y = 0; y < m.ny; ++y) {
        for (int x = 0; x < m.nx; ++x) {
          const std::size_t k = m.at(x, y, z);
          const double fluid = solids_ ? 1.0 - fluid_[k] : 1.0;
          const double s = u.velocityToSI(m.threeD() ? std::hypot(m.ux[k], m.uy[k], m.uz[k])
                                                     : std::hypot(m.ux[k], m.uy[k]));
          sums_[0] += fluid * s;
          sums_[1] += fluid;
          if (fluid > 0.0) maxSpeed_ = std::max(maxSpeed_, s);
        }
      }
    }
    const auto& d = config_.domain;
    // The area of a node's face: dx^2 in 3D, dx per unit depth in 2D.
    const double face = d.threeD() ? d.dx * d.dx : d.dx;
    const int n[3] = {d.nx, d.ny, d.nz};
    const bool incompressible = config_.fluid.equilibrium == lbm::EquilibriumModel::Incompressible;
    for (int s = 0; s < 2 * d.dimension; ++s) {
      const lbm::Side side = lbm::Side(s);
      if (!decomposition_.touches(side) || config_.sides[s].type == lbm::BoundaryType::Periodic) {
        continue;
      }
      double nodes = 1.0;
      for (int a = 0; a < d.dimension; ++a) {
        if (a != lbm::axisOf(side)) nodes *= n[a];
      }
      // A bounce-back wall carries no flux by construction: every population leaving through a
      // wall link comes back on the opposite link, so the link flux is exactly zero. The first
      // layer of nodes, half a cell inside, has a small u_n (2.7e-4 of the throughflow in the
      // default column) that is not a flux through the wall: walls report zero, open sides the
      // node sum.
      const bool wall = config_.sides[s].type == lbm::BoundaryType::Wall;
      forEachSideNode(side, m, region, block_, [&](std::size_t k, double un) {
        if (!wall) {
          sums_[2 + s] += u.velocityToSI(un) * face;
          // Mass flux / rho_0: j = rho u, or rho_0 u with the incompressible equilibrium.
          const double rhoJ = incompressible ? 1.0 : m.rho[k];
          sums_[2 + kS + s] += u.velocityToSI(un) * face * rhoJ;
        }
        sums_[2 + 2 * kS + s] += m.rho[k] / nodes;
      });
    }
  }

  // Collective: the statistics of every part added on every rank.
  FlowStatistics result() {
    const MPI_Comm comm = decomposition_.comm();
    MPI_Allreduce(MPI_IN_PLACE, sums_, 2 + 3 * kS, MPI_DOUBLE, MPI_SUM, comm);
    MPI_Allreduce(MPI_IN_PLACE, &maxSpeed_, 1, MPI_DOUBLE, MPI_MAX, comm);
    const lbm::Units& u = config_.units;
    FlowStatistics f;
    f.meanSpeed = sums_[1] > 0 ? sums_[0] / sums_[1] : 0.0;
    f.maxSpeed = maxSpeed_;
    for (int s = 0; s < kS; ++s) {
      f.outwardFlux[s] = sums_[2 + s];
      f.outwardMassFlux[s] = sums_[2 + kS + s];
      f.sidePressure[s] = u.pressureToSI(sums_[2 + 2 * kS + s]);
    }
    return f;
  }

 private:
  static constexpr int kS = lbm::kSides;
  const CaseConfig& config_;
  const lbm::Decomposition& decomposition_;
  lbm::Box block_;
  const lbm::SolidField* solids_;
  std::vector<double> fluid_;  // the part's solid fractions (then read as 1 - eps)
  // weighted speed, fluid volume; per side: outward volume flux, mass flux / rho_0, mean density
  double sums_[2 + 3 * kS] = {};
  double maxSpeed_ = 0.0;
};

}  // namespace

double outwardLatticeFlux(const lbm::Decomposition& decomposition, lbm::Side side,
                          const lbm::MacroscopicFields& m) {
  double flux = 0.0;
  if (decomposition.touches(side)) {
    forEachSideNode(side, m, wholeOf(m), wholeOf(m), [&](std::size_t, double un) { flux += un; });
  }
  MPI_Allreduce(MPI_IN_PLACE, &flux, 1, MPI_DOUBLE, MPI_SUM, decomposition.comm());
  return flux;
}

FlowStatistics flowStatistics(const CaseConfig& config, const lbm::Decomposition& decomposition,
                              const lbm::MacroscopicFields& m, const lbm::SolidField* solids) {
  FlowSums sums(config, decomposition, wholeOf(m), solids);
  sums.add(m, wholeOf(m));
  return sums.result();
}

FlowStatistics flowStatistics(const CaseConfig& config, const lbm::Decomposition& decomposition,
                              lbm::FluidSolver& solver, const lbm::SolidField* solids) {
  const lbm::Box& local = decomposition.local();
  const lbm::Box block{0, 0, local.nx, local.ny, 0, local.nz};
  FlowSums sums(config, decomposition, block, solids);
  forEachSlab(solver, [&](const lbm::MacroscopicFields& slab, const lbm::Box& region, std::size_t) {
    sums.add(slab, region);
  });
  return sums.result();
}

}  // namespace lbdem::coupling
