#pragma once
// The solute lattice split over the ranks of a Decomposition (advection_diffusion.h): which of a
// block's sides face another block, and the one population per face node that crosses each such
// face per step. The exchange is point to point with the face's neighbour (the same rank across
// a periodic axis the communicator wraps onto itself), so the results are those of one block to
// the last bit: the same populations arrive, only from another rank.

#include <vector>

#include "advection_diffusion.h"
#include "decomposition.h"

namespace lbdem::lbm {

// Sets every side of `sides` that faces another block (decomposition.neighbour(s) exists,
// periodic axes included) to Neighbour; leaves the others as they are.
void markNeighbourSides(const Decomposition& d, std::array<TransportSide, kSides>& sides);

template <class L>
class TransportExchange {
 public:
  explicit TransportExchange(const Decomposition& d) : d_(d) {}
  // Collective, once after the solid nodes are set: each block learns which of the neighbours'
  // face nodes are solid. Both calls exchange across the solute's Neighbour sides (those
  // markNeighbourSides set).
  void shareSolid(AdvectionDiffusion<L>& solute) const;
  // Collective: one step (the reactions, the collision of the faces, their exchange, the
  // streaming), as AdvectionDiffusion::step() on a block with no Neighbour side.
  void step(AdvectionDiffusion<L>& solute);

 private:
  const Decomposition& d_;
  std::vector<double> send_[kSides];
};

extern template class TransportExchange<D2Q5>;
extern template class TransportExchange<D3Q7>;

}  // namespace lbdem::lbm
