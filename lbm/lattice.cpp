#include "lattice.h"

#include <algorithm>
#include <array>
#include <type_traits>

namespace lbdem::lbm {

namespace {

std::size_t roundUp(std::size_t n, std::size_t multiple) {
  return (n + multiple - 1) / multiple * multiple;
}

// How many directions of L cross a face normal to `axis` towards its high side.
template <class L>
constexpr int crossingCount(int axis) {
  int n = 0;
  for (int i = 0; i < L::Q; ++i) n += L::c[i][axis] > 0 ? 1 : 0;
  return n;
}
static_assert(crossingCount<D2Q9>(0) == 3 && crossingCount<D2Q9>(1) == 3);
static_assert(crossingCount<D3Q19>(0) == 5 && crossingCount<D3Q19>(1) == 5 &&
              crossingCount<D3Q19>(2) == 5);

}  // namespace

LatticeLayout::LatticeLayout(int nx, int ny, int nz, bool haloZ)
    : nx_(nx),
      ny_(ny),
      nz_(nz),
      stride_(nx + 2),
      strideZ_(std::ptrdiff_t(nx + 2) * (ny + 2)),
      origin_((haloZ ? strideZ_ : 0) + stride_ + 1),
      cells_(roundUp(std::size_t(nx + 2) * std::size_t(ny + 2) * std::size_t(nz + (haloZ ? 2 : 0)),
                     kAlignment)) {}

// One guard line before the arrays and eight after: the update reads whole cache lines, and a
// line at the block's first or last node reaches up to a line beyond them; the software
// prefetches of the last lines reach up to five lines ahead (line_kernel.h, kPrefetchNodes).
// (Lines of kAlignment nodes: in single precision half a cache line each, so the guards are at
// least as wide as they need to be.)
template <class L, class S>
BasicLattice<L, S>::BasicLattice(int nx, int ny, int nz)
    : LatticeLayout(nx, ny, nz, L::D == 3),
      storage_(L::Q * cellsWithHalo() + 9 * kAlignment),
      data_(storage_.data() + kAlignment) {}

template <class L, class S>
BasicHaloExchange<L, S>::BasicHaloExchange(const Decomposition& decomposition,
                                           const BasicLattice<L, S>& lattice)
    : decomposition_(decomposition) {
  // The largest face, halo included (axis 0: y z, axis 1: x z, axis 2 in 3D: x y), times the
  // directions that cross it.
  const std::size_t x = lattice.nx() + 2, y = lattice.ny() + 2,
                    z = L::D == 3 ? lattice.nz() + 2 : 1;
  std::size_t face = std::max(y * z, x * z);
  if (L::D == 3) face = std::max(face, x * y);
  const std::size_t n = std::size_t(kCrossing) * face;
  for (int axis = 0; axis < L::D; ++axis) {
    int h = 0, l = 0;
    for (int i = 0; i < L::Q; ++i) {
      if (L::c[i][axis] > 0) toHigh_[axis][h++] = i;
      if (L::c[i][axis] < 0) toLow_[axis][l++] = i;
    }
  }
  sendLow_.resize(n);
  sendHigh_.resize(n);
  recvLow_.resize(n);
  recvHigh_.resize(n);
}

template <class L, class S>
void BasicHaloExchange<L, S>::exchange(BasicLattice<L, S>& lattice) {
  // Before an odd step the populations leave the last node layers for the neighbours' halo:
  // x over the interior, then y over whole rows including the x halo (and z over whole
  // planes), so that the later axes carry the edges and corners on. Before an even step they
  // travel the other way (halo to first layer), so the order is reversed.
  if (lattice.oddNext()) {
    for (int a = 0; a < L::D; ++a) exchangeAxis(lattice, a);
  } else {
    for (int a = L::D - 1; a >= 0; --a) exchangeAxis(lattice, a);
  }
}

template <class L, class S>
void BasicHaloExchange<L, S>::exchangeAxis(BasicLattice<L, S>& lattice, int axis) {
  const Side lowSide = sideOf(axis, false), highSide = sideOf(axis, true);
  const int low = decomposition_.neighbour(lowSide);
  const int high = decomposition_.neighbour(highSide);
  if (low == MPI_PROC_NULL && high == MPI_PROC_NULL) return;

  const auto& toHigh = toHigh_[axis];
  const auto& toLow = toLow_[axis];
  constexpr int crossing = kCrossing;
  const std::array<int, 3> n = {lattice.nx(), lattice.ny(), lattice.nz()};
  // The face's two other axes: with the halo below `axis`, interior above it (in 2D the z
  // "axis" is the single plane z = 0).
  const auto [u, v] = tangentialAxes(axis);
  const int uFirst = u < axis ? -1 : 0, uLast = u < axis ? n[u] : n[u] - 1;
  const int vFirst = (L::D == 3 && v < axis) ? -1 : 0;
  const int vLast = L::D == 3 ? (v < axis ? n[v] : n[v] - 1) : 0;
  const std::size_t count = std::size_t(uLast - uFirst + 1) * std::size_t(vLast - vFirst + 1);
  // Memory strides along x, y, z: the face's nodes are origin + layer s_axis + a s_u + b s_v,
  // contiguous along a for the y and z faces.
  const std::ptrdiff_t step[3] = {1, lattice.stride(), lattice.strideZ()};
  const std::ptrdiff_t origin = lattice.index(0, 0, 0);
  const std::ptrdiff_t su = step[u], sv = step[v];
  auto row = [&](int layer, int b) { return origin + layer * step[axis] + b * sv; };
  // Layers and slots (see BasicLattice): before an odd step the last node layer's slot -i goes
  // to the neighbour's halo, before an even step the halo's slot i goes to its first layer.
  const bool odd = lattice.oddNext();
  const int last = n[axis];
  const int sendHighLayer = odd ? last - 1 : last, recvLowLayer = odd ? -1 : 0;
  const int sendLowLayer = odd ? 0 : -1, recvHighLayer = odd ? last : last - 1;
  auto slotOf = [&](int i) { return odd ? L::opposite[i] : i; };

  // A periodic axis that this rank spans alone: each face copied straight to the other side's
  // halo or first layer, direction by direction (the same values to the same places as through
  // the buffers and MPI_Sendrecv to itself). On the 600 x 200 bed the exchange took 7.5 us
  // instead of 11.8 (the x faces, one cache line per node, are most of it); copied node by node,
  // the directions interleaved, it took 15 us.
  if (low == decomposition_.rank() && high == low) {
    const auto copy = [&](S* f, int toLayer, int fromLayer) {
      for (int b = vFirst; b <= vLast; ++b) {
        S* to = f + row(toLayer, b);
        const S* from = f + row(fromLayer, b);
        for (int a = uFirst; a <= uLast; ++a) to[a * su] = from[a * su];
      }
    };
    for (int k = 0; k < crossing; ++k) {
      copy(lattice.slot(slotOf(toHigh[k])), recvLowLayer, sendHighLayer);
      copy(lattice.slot(slotOf(toLow[k])), recvHighLayer, sendLowLayer);
    }
    return;
  }

  for (int k = 0; k < crossing; ++k) {
    const S* fh = lattice.slot(slotOf(toHigh[k]));
    const S* fl = lattice.slot(slotOf(toLow[k]));
    std::size_t m = std::size_t(k) * count;
    for (int b = vFirst; b <= vLast; ++b) {
      const S* h = fh + row(sendHighLayer, b);
      const S* l = fl + row(sendLowLayer, b);
      for (int a = uFirst; a <= uLast; ++a, ++m) {
        sendHigh_[m] = h[a * su];
        sendLow_[m] = l[a * su];
      }
    }
  }
  const MPI_Comm comm = decomposition_.comm();
  const int size = int(std::size_t(crossing) * count);
  const MPI_Datatype type = std::is_same_v<S, float> ? MPI_FLOAT : MPI_DOUBLE;
  MPI_Sendrecv(sendHigh_.data(), size, type, high, 10 + axis, recvLow_.data(), size, type, low,
               10 + axis, comm, MPI_STATUS_IGNORE);
  MPI_Sendrecv(sendLow_.data(), size, type, low, 20 + axis, recvHigh_.data(), size, type, high,
               20 + axis, comm, MPI_STATUS_IGNORE);
  for (int k = 0; k < crossing; ++k) {
    S* fh = lattice.slot(slotOf(toHigh[k]));
    S* fl = lattice.slot(slotOf(toLow[k]));
    std::size_t m = std::size_t(k) * count;
    for (int b = vFirst; b <= vLast; ++b, m += std::size_t(uLast - uFirst + 1)) {
      S* h = fh + row(recvLowLayer, b);
      S* l = fl + row(recvHighLayer, b);
      if (low != MPI_PROC_NULL) {
        for (int a = uFirst; a <= uLast; ++a) h[a * su] = recvLow_[m + std::size_t(a - uFirst)];
      }
      if (high != MPI_PROC_NULL) {
        for (int a = uFirst; a <= uLast; ++a) l[a * su] = recvHigh_[m + std::size_t(a - uFirst)];
      }
    }
  }
}

template class BasicLattice<D2Q9, double>;
template class BasicLattice<D3Q19, double>;
template class BasicLattice<D2Q9, float>;
template class BasicLattice<D3Q19, float>;
template class BasicHaloExchange<D2Q9, double>;
template class BasicHaloExchange<D3Q19, double>;
template class BasicHaloExchange<D2Q9, float>;
template class BasicHaloExchange<D3Q19, float>;

}  // namespace lbdem::lbm
