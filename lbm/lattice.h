#pragma once
// Storage of the D2Q9 populations of one rank's block: structure of arrays (one contiguous
// array per direction), one halo layer on every side, two copies for the two-lattice
// pull scheme. The layout lives in index() and nowhere else. Every direction's array starts
// on a 64-byte boundary (cellsWithHalo() is a multiple of 8), so that node k of every
// direction shares its alignment: the sweep writes whole cache lines with streaming stores.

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

  // Populations of direction i of the current state (src) and of the next one (dst).
  double* src(int i) { return src_ + std::size_t(i) * cells_; }
  const double* src(int i) const { return src_ + std::size_t(i) * cells_; }
  double* dst(int i) { return dst_ + std::size_t(i) * cells_; }

  double& f(int i, int x, int y) { return src(i)[index(x, y)]; }
  double f(int i, int x, int y) const { return src(i)[index(x, y)]; }

  // After a sweep has written dst: dst becomes the current state.
  void swap() { std::swap(src_, dst_); }

 private:
  int nx_, ny_;
  std::ptrdiff_t stride_;
  std::size_t cells_;
  AlignedDoubles storage_;  // both copies, 2 * Q * cells_, and a guard line at each end
  double* src_;
  double* dst_;
};

// Fills the halo of the current state from the neighbouring ranks (and across periodic axes):
// only the three directions that the pull of the next step reads from each side are sent.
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
