#include "lattice.h"

#include <algorithm>
#include <array>

namespace lbdem::lbm {

namespace {

std::size_t roundUp(std::size_t n, std::size_t multiple) {
  return (n + multiple - 1) / multiple * multiple;
}

}  // namespace

// One guard line before and after the arrays: the update reads whole cache lines, and a line at
// the block's first or last node reaches up to a line beyond them.
Lattice::Lattice(int nx, int ny)
    : nx_(nx),
      ny_(ny),
      stride_(nx + 2),
      cells_(roundUp(std::size_t(nx + 2) * std::size_t(ny + 2), kAlignment)),
      storage_(d2q9::Q * cells_ + 2 * kAlignment),
      data_(storage_.data() + kAlignment) {}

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
  // Before an odd step: x over the interior rows, then y over whole rows including the x halo,
  // so that the second pass carries the corners on. Before an even step the populations
  // travel the other way round (halo to first layer), so y goes first and x carries them on.
  if (lattice.oddNext()) {
    exchangeAxis(lattice, 0);
    exchangeAxis(lattice, 1);
  } else {
    exchangeAxis(lattice, 1);
    exchangeAxis(lattice, 0);
  }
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
  // Layers and slots (see Lattice): before an odd step the last node layer's slot -i goes to
  // the neighbour's halo, before an even step the halo's slot i goes to its first node layer.
  const bool odd = lattice.oddNext();
  const int sendHighLayer = odd ? n - 1 : n, recvLowLayer = odd ? -1 : 0;
  const int sendLowLayer = odd ? 0 : -1, recvHighLayer = odd ? n : n - 1;
  auto slotOf = [&](int i) { return odd ? d2q9::opposite[i] : i; };

  for (int k = 0; k < 3; ++k) {
    const double* fh = lattice.slot(slotOf(toHigh[k]));
    const double* fl = lattice.slot(slotOf(toLow[k]));
    for (int s = first; s <= last; ++s) {
      sendHigh_[k * count + (s - first)] = fh[node(sendHighLayer, s)];
      sendLow_[k * count + (s - first)] = fl[node(sendLowLayer, s)];
    }
  }
  const MPI_Comm comm = decomposition_.comm();
  MPI_Sendrecv(sendHigh_.data(), 3 * count, MPI_DOUBLE, high, 10 + axis, recvLow_.data(), 3 * count,
               MPI_DOUBLE, low, 10 + axis, comm, MPI_STATUS_IGNORE);
  MPI_Sendrecv(sendLow_.data(), 3 * count, MPI_DOUBLE, low, 20 + axis, recvHigh_.data(), 3 * count,
               MPI_DOUBLE, high, 20 + axis, comm, MPI_STATUS_IGNORE);
  for (int k = 0; k < 3; ++k) {
    double* fh = lattice.slot(slotOf(toHigh[k]));
    double* fl = lattice.slot(slotOf(toLow[k]));
    for (int s = first; s <= last; ++s) {
      if (low != MPI_PROC_NULL) fh[node(recvLowLayer, s)] = recvLow_[k * count + (s - first)];
      if (high != MPI_PROC_NULL) fl[node(recvHighLayer, s)] = recvHigh_[k * count + (s - first)];
    }
  }
}

}  // namespace lbdem::lbm
