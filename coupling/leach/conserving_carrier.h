#pragma once
// The carrier a solute lattice can take: the flow's velocity made to conserve volume on the
// solute's own nodes.
//
// The leach's solute lattices see the particles as solid where a node is at least half covered,
// and bounce back on the links into them; the flow's velocity, from the partially saturated
// cells, also runs through the nodes the solute sees as solid, and a staircase surface meets the
// flow along a circle at an angle. A D2Q5 / D3Q7 solute carries C (u(x) + u(x + c)) / 2 (plus
// C (u_a(x)^2 - u_a(x + c)^2) / 2 from the second-order equilibrium) over the link from x to a
// fluid neighbour x + c, nothing over a link into a solid node, and C u(x).c through an open side
// (an inlet or an outlet, whose incoming populations are at the node's own velocity). Where
// these volume fluxes do not sum to zero at a node, a uniform solute does not stay uniform: it
// piles up on the faces the flow meets (up to 1.4 times the feed on the tests' beds, 5 % on the
// column's) and thins where the flow leaves the solid, and the effluent of a bed that takes up
// nothing falls short of the feed (0.6 % on the column).
//
// conservingCarrier() changes the velocity by the least (in the sum of squares over the nodes)
// that makes these fluxes sum to zero at every fluid node, by Gauss-Newton steps: each the least
// change dv with J dv = -(the nodes' net outflow), J the outflow's derivative (the linear part B
// plus the second-order part's, of the order of the speed), dv = -J^T mu with J J^T mu solved by
// conjugate gradients; two to four steps. Where the flow through an outlet is to be kept (the
// run's irrigation rate: the fit takes out what ran into the solid, some percent of the flow
// past a staircase), the fitted velocity is scaled back to it and fitted again, which converges
// in a few rounds. The solute balance itself is exact with any carrier (bounce-back conserves
// it); what the fit restores is that a uniform field is steady, to the stated tolerance of the
// largest speed (and the scheme's own second-order error where the velocity varies).
//
// Serial, on the whole lattice (the leach gathers it on one rank and hands each block its part,
// so that any split gives the same carrier to the bit). Lattice units; nodes x + nx (y + ny z).

#include <array>
#include <cstdint>
#include <vector>

#include "decomposition.h"

namespace lbdem::leach {

struct CarrierLattice {
  std::array<int, 3> n{1, 1, 1};  // nodes per axis (n[2] = 1 in 2D)
  int dimension = 2;
  std::array<bool, 3> periodic{};        // per axis: the links across wrap
  std::array<bool, lbm::kSides> open{};  // per side: an inlet or an outlet (else closed)
  // An open side whose flow the fit keeps (the sum of the outward velocity over its fluid
  // nodes: the run's flow rate), or -1 to let it change with the rest.
  int keepFlowThrough = -1;
};

struct CarrierFit {
  double before = 0.0;     // the largest net outflow of a fluid node, over the largest speed
  double after = 0.0;      // the same after the fit
  int iterations = 0;      // conjugate-gradient iterations, all passes
  double flowScale = 1.0;  // the last round's scaling to the kept flow (1 with none kept)
  double speedBefore = 0.0,
         speedAfter = 0.0;  // the largest speed of a fluid node, before and after
};

// u: one array per axis (dimension of them), a value per node; solid: nonzero at solid nodes
// (their velocity is set to 0). Fits u in place until the largest net outflow is at most
// `tolerance` of the largest speed; throws std::runtime_error when the iteration does not get
// there (a lattice with no fluid, or a flow that cannot be made to conserve, such as one with
// no open side and a net flux through it).
CarrierFit conservingCarrier(const CarrierLattice& lattice, const std::vector<std::uint8_t>& solid,
                             std::vector<std::vector<double>>& u, double tolerance = 1e-8);

}  // namespace lbdem::leach
