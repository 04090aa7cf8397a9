#include "transport_exchange.h"

#include <mpi.h>

#include <stdexcept>

namespace lbdem::lbm {

void markNeighbourSides(const Decomposition& d, std::array<TransportSide, kSides>& sides) {
  for (int s = 0; s < 2 * d.dimension(); ++s) {
    if (d.neighbour(Side(s)) != MPI_PROC_NULL) {
      sides[std::size_t(s)].type = TransportSideType::Neighbour;
    }
  }
}

namespace {

// What side s of this block sends is what its neighbour receives through the opposite side:
// messages are tagged with the sending side.
template <class T>
void swapFaces(const Decomposition& d, const std::vector<T> (&send)[kSides],
               std::vector<T>* (&receive)[kSides], MPI_Datatype type) {
  MPI_Request requests[2 * kSides];
  int count = 0;
  for (int s = 0; s < kSides; ++s) {
    if (!receive[s]) continue;
    const int from = d.neighbour(Side(s)), sentAs = s ^ 1;
    MPI_Irecv(receive[s]->data(), int(receive[s]->size()), type, from, sentAs, d.comm(),
              &requests[count++]);
  }
  for (int s = 0; s < kSides; ++s) {
    if (!receive[s]) continue;
    MPI_Isend(send[s].data(), int(send[s].size()), type, d.neighbour(Side(s)), s, d.comm(),
              &requests[count++]);
  }
  if (MPI_Waitall(count, requests, MPI_STATUSES_IGNORE) != MPI_SUCCESS) {
    throw std::runtime_error("the solute lattice's face exchange failed");
  }
}

}  // namespace

template <class L>
void TransportExchange<L>::shareSolid(AdvectionDiffusion<L>& solute) const {
  std::vector<std::uint8_t> send[kSides];
  std::array<std::vector<std::uint8_t>, kSides> received;
  std::vector<std::uint8_t>* receive[kSides] = {};
  for (int s = 0; s < kSides; ++s) {
    if (!solute.facesNeighbour(Side(s))) continue;
    send[s] = solute.faceSolid(Side(s));
    received[std::size_t(s)].resize(send[s].size());
    receive[s] = &received[std::size_t(s)];
  }
  swapFaces(d_, send, receive, MPI_UINT8_T);
  solute.setNeighbourSolid(received);
}

template <class L>
void TransportExchange<L>::step(AdvectionDiffusion<L>& solute) {
  solute.react();  // the reactions first: the faces leaving below are collided after them
  solute.collide();
  std::vector<double>* receive[kSides] = {};
  for (int s = 0; s < kSides; ++s) {
    if (!solute.facesNeighbour(Side(s))) continue;
    solute.leaving(Side(s), send_[s]);
    receive[s] = &solute.entering(Side(s));
  }
  swapFaces(d_, send_, receive, MPI_DOUBLE);
  solute.stream();
}

template class TransportExchange<D2Q5>;
template class TransportExchange<D3Q7>;

}  // namespace lbdem::lbm
