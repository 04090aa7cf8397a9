#pragma once
// Storage of the populations of one rank's block, for any descriptor L (descriptor.h):
// structure of arrays (one contiguous array per direction), one halo layer on every side (in
// 2D none along z), one copy updated in place by the AA pattern (Bailey et al. 2009), which
// needs half the memory of two lattices and moves the same 2 x 8 Q bytes per node update (144
// for D2Q9, 304 for D3Q19):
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
// so that node k of every direction shares its alignment. Nodes are stored x fastest, then y,
// then z; a row is the nx nodes of one (y, z).
// S is the type a population is stored as (precision.h): double holds f_i itself; float holds
// f_i - w_i, and the accessors below add and take away w_i, so that everything outside the
// update reads and writes f_i in either precision.

#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "cache_lines.h"
#include "decomposition.h"
#include "descriptor.h"

namespace lbdem::lbm {

// The memory layout of a block, which the lattices of both precisions (and the solid field
// over them) share: nodes x fastest, a halo layer on every side (in 2D none along z), rows of
// nx nodes.
class LatticeLayout {
 public:
  // nz is 1 in 2D (no halo along z).
  LatticeLayout(int nx, int ny, int nz, bool haloZ);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  // Rows of the block (nodes (0..nx-1, y, z)), row r at y = r % ny, z = r / ny.
  int rows() const { return ny_ * nz_; }
  // Distance in memory between (x, y) and (x, y + 1), and between (x, y, z) and (x, y, z + 1).
  std::ptrdiff_t stride() const { return stride_; }
  std::ptrdiff_t strideZ() const { return strideZ_; }
  // Nodes per direction array, halo and padding included (a multiple of kAlignment).
  std::size_t cellsWithHalo() const { return cells_; }
  static constexpr std::size_t kAlignment = kLineDoubles;

  // Memory index of local node (x, y, z), x in [-1, nx], y in [-1, ny], z in [-1, nz] (halo
  // included; z = 0 in 2D).
  std::ptrdiff_t index(int x, int y, int z) const {
    return origin_ + std::ptrdiff_t(z) * strideZ_ + std::ptrdiff_t(y) * stride_ + x;
  }
  std::ptrdiff_t index(int x, int y) const { return index(x, y, 0); }
  // Index of the first node of row r.
  std::ptrdiff_t rowStart(int r) const { return index(0, r % ny_, r / ny_); }

 private:
  int nx_, ny_, nz_;
  std::ptrdiff_t stride_, strideZ_, origin_;
  std::size_t cells_;
};

// One population of a single-precision lattice as the rest of lbdem sees it: f_i, stored as
// f_i - w_i.
template <class S>
class ShiftedPopulation {
 public:
  ShiftedPopulation(S& stored, double shift) : stored_(stored), shift_(shift) {}
  operator double() const { return double(stored_) + shift_; }
  ShiftedPopulation& operator=(double f) {
    stored_ = S(f - shift_);
    return *this;
  }
  ShiftedPopulation& operator=(const ShiftedPopulation& other) { return *this = double(other); }
  ShiftedPopulation& operator+=(double d) { return *this = double(*this) + d; }

 private:
  S& stored_;
  double shift_;
};

template <class L, class S = double>
class BasicLattice : public LatticeLayout {
 public:
  using Descriptor = L;
  using Storage = S;
  static constexpr int Q = L::Q;
  // Whether a slot holds f_i - w_i (single precision) rather than f_i.
  static constexpr bool kShifted = !std::is_same_v<S, double>;
  // A population of the lattice outside the update: double& in double precision.
  using Population = std::conditional_t<kShifted, ShiftedPopulation<S>, double&>;

  // nz is 1 in 2D (no halo along z).
  BasicLattice(int nx, int ny, int nz = 1);

  // Offset that takes a node to its neighbour along c_i: index(x + c_i) - index(x).
  std::ptrdiff_t offset(int i) const {
    return L::c[i][0] + L::c[i][1] * stride() + L::c[i][2] * strideZ();
  }

  // The array of slot i (the raw storage; its meaning depends on oddNext()).
  S* slot(int i) { return data_ + std::size_t(i) * cellsWithHalo(); }
  const S* slot(int i) const { return data_ + std::size_t(i) * cellsWithHalo(); }

  // True when the next step is an odd one (the last one was even).
  bool oddNext() const { return oddNext_; }

  // Base pointers: outgoingBase(i)[k] is outgoing(i, k) and incomingBase(i)[k] is
  // incoming(i, k) in the current layout; nextOutgoingBase(i)[k] is where an update writes the
  // post-collision f*_i of node k, which is outgoing(i, k) once flip() has been called.
  S* outgoingBase(int i) { return slot(outgoingSlot(i, oddNext_)) + outgoingShift(i, oddNext_); }
  const S* outgoingBase(int i) const {
    return slot(outgoingSlot(i, oddNext_)) + outgoingShift(i, oddNext_);
  }
  S* incomingBase(int i) { return oddNext_ ? slot(L::opposite[i]) - offset(i) : slot(i); }
  S* nextOutgoingBase(int i) {
    return slot(outgoingSlot(i, !oddNext_)) + outgoingShift(i, !oddNext_);
  }

  Population outgoing(int i, std::ptrdiff_t k) { return population(outgoingBase(i)[k], i); }
  double outgoing(int i, std::ptrdiff_t k) const { return value(outgoingBase(i)[k], i); }
  // f_i from its stored value s.
  static double value(S s, int i) {
    if constexpr (kShifted) {
      return double(s) + L::w[i];
    } else {
      return s;
    }
  }
  Population incoming(int i, std::ptrdiff_t k) { return population(incomingBase(i)[k], i); }

  // The post-collision population f*_i of local node (x, y) or (x, y, z).
  Population f(int i, int x, int y) { return outgoing(i, index(x, y)); }
  double f(int i, int x, int y) const { return outgoing(i, index(x, y)); }
  Population f(int i, int x, int y, int z) { return outgoing(i, index(x, y, z)); }
  double f(int i, int x, int y, int z) const { return outgoing(i, index(x, y, z)); }

  // After an update has written every node: its output becomes the current state.
  void flip() { oddNext_ = !oddNext_; }

 private:
  // Where f*_i of node k lies in the layout after an odd step (odd = false: slot i of node
  // k + c_i) or after an even one (odd = true: slot -i of node k).
  static int outgoingSlot(int i, bool odd) { return odd ? L::opposite[i] : i; }
  std::ptrdiff_t outgoingShift(int i, bool odd) const { return odd ? 0 : offset(i); }
  static Population population(S& stored, int i) {
    if constexpr (kShifted) {
      return ShiftedPopulation<S>(stored, L::w[i]);
    } else {
      return stored;
    }
  }

  AlignedArray<S> storage_;  // Q * cellsWithHalo(), and guard lines at each end
  S* data_;
  bool oddNext_ = false;
};

using Lattice = BasicLattice<D2Q9>;

// Fills, from the neighbouring ranks (and across periodic axes), the incoming populations
// that the next step reads from beyond the block: only the directions that cross each face
// are sent (3 of D2Q9, 5 of D3Q19). Before an odd step the senders' outgoing populations sit on
// their last node layer and the receivers read them from their halo; before an even step the
// senders' odd step has pushed them into their own halo and the receivers read them on their first
// layer. Axes go x, y, z before an odd step and z, y, x before an even one; the face of axis a
// covers the halo of the axes below a and the interior of those above, so that corners and
// edges are carried on by the later axes.
template <class L, class S = double>
class BasicHaloExchange {
 public:
  BasicHaloExchange(const Decomposition& decomposition, const BasicLattice<L, S>& lattice);
  void exchange(BasicLattice<L, S>& lattice);

 private:
  void exchangeAxis(BasicLattice<L, S>& lattice, int axis);
  // Per axis, the directions that cross a face towards the high neighbour (c > 0) and towards
  // the low one (c < 0): kCrossing of each, the same number on every axis.
  static constexpr int kCrossing = L::D == 3 ? 5 : 3;
  std::array<std::array<int, kCrossing>, L::D> toHigh_{}, toLow_{};
  const Decomposition& decomposition_;
  std::vector<S> sendLow_, sendHigh_, recvLow_, recvHigh_;
};

using HaloExchange = BasicHaloExchange<D2Q9>;

}  // namespace lbdem::lbm
