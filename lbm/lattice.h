#pragma once
// Storage of the D2Q9 populations of one rank's block: structure of arrays (one contiguous
// array per direction), one halo layer on every side, one copy updated in place by the AA
// pattern (Bailey et al. 2009), which needs half the memory of two lattices and moves the
// same 144 bytes per node update:
//   even step: node k reads its nine populations from its own slots and writes each
//              post-collision f*_i into the opposite slot -i of the same node;
//   odd step:  node k reads f_i from slot -i of node k - c_i and writes f*_i into slot i of
//              node k + c_i.
// Every memory location is read and then written by one node only, so an update may visit the
// nodes in any order and on any number of threads. Between steps the lattice is in one of two
// layouts (oddNext()), and everything outside the update reaches the populations through
// outgoing() and incoming(), which hide it:
//   outgoing(i, k): the post-collision f*_i of node k, leaving it along c_i (checkpoints,
//                   output, bounce-back reads);
//   incoming(i, k): the population the next collision of node k reads along c_i; at a node
//                   beside the halo, the side conditions and the exchange write it.
// Every direction's array starts on a 64-byte boundary (cellsWithHalo() is a multiple of 8),
// so that node k of every direction shares its alignment.

#include <cstddef>
#include <vector>

#include "cache_lines.h"
#include "d2q9.h"
#include "decomposition.h"

namespace lbdem::lbm {

class Lattice {
 public:
  Lattice(int nx, int ny);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  // Distance in memory between (x, y) and (x, y + 1).
  std::ptrdiff_t stride() const { return stride_; }
  // Nodes per direction array, halo and padding included (a multiple of kAlignment).
  std::size_t cellsWithHalo() const { return cells_; }
  static constexpr std::size_t kAlignment = kLineDoubles;

  // Memory index of local node (x, y), x in [-1, nx], y in [-1, ny] (halo included).
  std::ptrdiff_t index(int x, int y) const { return std::ptrdiff_t(y + 1) * stride_ + (x + 1); }
  // Offset that takes a node to its neighbour along c_i: index(x + cx_i, y + cy_i) - index(x, y).
  std::ptrdiff_t offset(int i) const { return d2q9::cx[i] + d2q9::cy[i] * stride_; }

  // The array of slot i (the raw storage; its meaning depends on oddNext()).
  double* slot(int i) { return data_ + std::size_t(i) * cells_; }
  const double* slot(int i) const { return data_ + std::size_t(i) * cells_; }

  // True when the next step is an odd one (the last one was even).
  bool oddNext() const { return oddNext_; }

  // Base pointers: outgoingBase(i)[k] is outgoing(i, k) and incomingBase(i)[k] is
  // incoming(i, k) in the current layout; nextOutgoingBase(i)[k] is where an update writes the
  // post-collision f*_i of node k, which is outgoing(i, k) once flip() has been called.
  double* outgoingBase(int i) {
    return slot(outgoingSlot(i, oddNext_)) + outgoingShift(i, oddNext_);
  }
  const double* outgoingBase(int i) const {
    return slot(outgoingSlot(i, oddNext_)) + outgoingShift(i, oddNext_);
  }
  double* incomingBase(int i) { return oddNext_ ? slot(d2q9::opposite[i]) - offset(i) : slot(i); }
  double* nextOutgoingBase(int i) {
    return slot(outgoingSlot(i, !oddNext_)) + outgoingShift(i, !oddNext_);
  }

  double& outgoing(int i, std::ptrdiff_t k) { return outgoingBase(i)[k]; }
  double outgoing(int i, std::ptrdiff_t k) const { return outgoingBase(i)[k]; }
  double& incoming(int i, std::ptrdiff_t k) { return incomingBase(i)[k]; }

  // The post-collision population f*_i of local node (x, y).
  double& f(int i, int x, int y) { return outgoing(i, index(x, y)); }
  double f(int i, int x, int y) const { return outgoing(i, index(x, y)); }

  // After an update has written every node: its output becomes the current state.
  void flip() { oddNext_ = !oddNext_; }

 private:
  // Where f*_i of node k lies in the layout after an odd step (odd = false: slot i of node
  // k + c_i) or after an even one (odd = true: slot -i of node k).
  static int outgoingSlot(int i, bool odd) { return odd ? d2q9::opposite[i] : i; }
  std::ptrdiff_t outgoingShift(int i, bool odd) const { return odd ? 0 : offset(i); }

  int nx_, ny_;
  std::ptrdiff_t stride_;
  std::size_t cells_;
  AlignedDoubles storage_;  // Q * cells_, and a guard line at each end
  double* data_;
  bool oddNext_ = false;
};

// Fills, from the neighbouring ranks (and across periodic axes), the incoming populations
// that the next step reads from beyond the block: only the three directions that cross each
// side are sent. Before an odd step the senders' outgoing populations sit on their last node
// layer and the receivers read them from their halo; before an even step the senders' odd
// step has pushed them into their own halo and the receivers read them on their first layer.
class HaloExchange {
 public:
  HaloExchange(const Decomposition& decomposition, const Lattice& lattice);
  void exchange(Lattice& lattice);

 private:
  void exchangeAxis(Lattice& lattice, int axis);
  const Decomposition& decomposition_;
  std::vector<double> sendLow_, sendHigh_, recvLow_, recvHigh_;
};

}  // namespace lbdem::lbm
