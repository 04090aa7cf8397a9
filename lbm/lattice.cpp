#include "lattice.h"

#include <algorithm>
#include <array>

namespace lbdem::lbm {

namespace {

std::size_t roundUp(std::size_t n, std::size_t multiple) {
  return (n + multiple - 1) / multiple * multiple;
}

}  // namespace

// One guard line before and after the two copies: the sweep reads whole cache lines, and a
// line at the block's first or last node reaches up to a line beyond the arrays.
Lattice::Lattice(int nx, int ny)
    : nx_(nx),
      ny_(ny),
      stride_(nx + 2),
      cells_(roundUp(std::size_t(nx + 2) * std::size_t(ny + 2), kAlignment)),
      storage_(2 * d2q9::Q * cells_ + 2 * kAlignment),
      src_(storage_.data() + kAlignment),
      dst_(src_ + d2q9::Q * cells_) {}

namespace {

// Directions that cross from a block into its neighbour on the high side of an axis
// (c > 0) and on the low side (c < 0); each list is what the receiving halo must hold.
constexpr std::array<int, 3> highX = {1, 5, 8};
constexpr std::array<int, 3> lowX = {3, 6, 7};
constexpr std::array<int, 3> highY = {2, 5, 6};
constexpr std::array<int, 3> lowY = {4, 7, 8};

}  // namespace

HaloExchange::HaloExchange(const Decomposition& decomposition, const Lattice& lattice)
    : decomposition_(decomposition) {
  const std::size_t n = 3 * std::size_t(std::max(lattice.nx(), lattice.ny()) + 2);
  sendLow_.resize(n);
  sendHigh_.resize(n);
  recvLow_.resize(n);
  recvHigh_.resize(n);
}

void HaloExchange::exchange(Lattice& lattice) {
  // x first over the interior rows, then y over whole rows including the x halo: the
  // second pass carries the corners.
  exchangeAxis(lattice, 0);
  exchangeAxis(lattice, 1);
}

void HaloExchange::exchangeAxis(Lattice& lattice, int axis) {
  const Side lowSide = axis == 0 ? Side::Left : Side::Bottom;
  const Side highSide = axis == 0 ? Side::Right : Side::Top;
  const int low = decomposition_.neighbour(lowSide);
  const int high = decomposition_.neighbour(highSide);
  if (low == MPI_PROC_NULL && high == MPI_PROC_NULL) return;

  const auto& toHigh = axis == 0 ? highX : highY;  // sent to the high neighbour
  const auto& toLow = axis == 0 ? lowX : lowY;     // sent to the low neighbour
  const int nx = lattice.nx(), ny = lattice.ny();
  // Positions along the face: interior rows for x, whole rows (halo columns too) for y.
  const int first = axis == 0 ? 0 : -1;
  const int last = axis == 0 ? ny - 1 : nx;
  const int count = last - first + 1;
  auto node = [&](int layer, int s) {
    return axis == 0 ? lattice.index(layer, s) : lattice.index(s, layer);
  };
  const int n = axis == 0 ? nx : ny;

  for (int k = 0; k < 3; ++k) {
    const double* fh = lattice.src(toHigh[k]);
    const double* fl = lattice.src(toLow[k]);
    for (int s = first; s <= last; ++s) {
      sendHigh_[k * count + (s - first)] = fh[node(n - 1, s)];
      sendLow_[k * count + (s - first)] = fl[node(0, s)];
    }
  }
  const MPI_Comm comm = decomposition_.comm();
  MPI_Sendrecv(sendHigh_.data(), 3 * count, MPI_DOUBLE, high, 10 + axis, recvLow_.data(), 3 * count,
               MPI_DOUBLE, low, 10 + axis, comm, MPI_STATUS_IGNORE);
  MPI_Sendrecv(sendLow_.data(), 3 * count, MPI_DOUBLE, low, 20 + axis, recvHigh_.data(), 3 * count,
               MPI_DOUBLE, high, 20 + axis, comm, MPI_STATUS_IGNORE);
  for (int k = 0; k < 3; ++k) {
    double* fh = lattice.src(toHigh[k]);
    double* fl = lattice.src(toLow[k]);
    for (int s = first; s <= last; ++s) {
      if (low != MPI_PROC_NULL) fh[node(-1, s)] = recvLow_[k * count + (s - first)];
      if (high != MPI_PROC_NULL) fl[node(n, s)] = recvHigh_[k * count + (s - first)];
    }
  }
}

}  // namespace lbdem::lbm
