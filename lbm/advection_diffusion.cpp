#include "advection_diffusion.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "solute_kernel.h"

namespace lbdem::lbm {

namespace {
// What step() relies on: pair a is the +1 direction along axis a, every moving weight equal.
template <class L>
constexpr bool pairsAlongTheAxes() {
  for (int a = 0; a < L::D; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (L::c[std::size_t(L::pairs[std::size_t(a)])][std::size_t(b)] != (a == b ? 1 : 0)) {
        return false;
      }
    }
  }
  for (int i = 2; i < L::Q; ++i) {
    if (L::w[std::size_t(i)] != L::w[1]) return false;
  }
  return true;
}
static_assert(pairsAlongTheAxes<D2Q5>() && pairsAlongTheAxes<D3Q7>());
}  // namespace

namespace {

// n values of T, 64-byte aligned, zero-filled.
template <class T = double>
std::unique_ptr<T[], void (*)(void*)> alignedZeros(std::size_t n) {
  const std::size_t bytes = std::max<std::size_t>(64, (n * sizeof(T) + 63) / 64 * 64);
  auto* p = static_cast<T*>(std::aligned_alloc(64, bytes));
  if (!p) throw std::bad_alloc();
  std::fill(p, p + bytes / sizeof(T), T(0));
  return {p, std::free};
}

constexpr long kRingGuard = 8;  // doubles before and after each row of the ring
// How far ahead (nodes) the collision of a row prefetches its populations and velocity: the
// hardware's prefetchers did not follow the update's streams (3D 128^3, one thread: 87-102 MLUPS
// without, 113-155 with 64 nodes ahead, alternated runs on a shared host).
constexpr std::size_t kPrefetchNodes = 64;

}  // namespace

template <class L>
AdvectionDiffusion<L>::AdvectionDiffusion(std::array<int, 3> n,
                                          const TransportParameters& parameters)
    : n_(n), sides_(parameters.sides), precision_(parameters.precision) {
  if (D == 2) n_[2] = 1;
  for (int a = 0; a < 3; ++a) {
    if (n_[a] < 1) throw std::invalid_argument("AdvectionDiffusion: a lattice size is below 1");
  }
  if (n_[0] > 65536 * detail::kBlock)  // a line's index in its row is 16 bits
    throw std::invalid_argument("AdvectionDiffusion: more than 524288 nodes along x");
  if (!(parameters.diffusivity > 0.0) || !std::isfinite(parameters.diffusivity)) {
    throw std::invalid_argument("AdvectionDiffusion: the diffusivity must be positive");
  }
  if (!(parameters.magic > 0.0) || !std::isfinite(parameters.magic)) {
    throw std::invalid_argument("AdvectionDiffusion: Lambda must be positive");
  }
  for (int a = 0; a < D; ++a) {
    const bool low = sides_[2 * a].type == TransportSideType::Periodic;
    const bool high = sides_[2 * a + 1].type == TransportSideType::Periodic;
    if (low != high) {
      throw std::invalid_argument("AdvectionDiffusion: a periodic side's opposite side is not");
    }
  }
  for (int side = 0; side < kSides; ++side) {
    if (sides_[std::size_t(side)].type != TransportSideType::Neighbour) continue;
    if (side >= 2 * D) throw std::invalid_argument("AdvectionDiffusion: a z side in 2D");
    entering_[std::size_t(side)].assign(faceNodes(Side(side)), 0.0);
    leaving_[std::size_t(side)].assign(faceNodes(Side(side)), 0.0);
    neighbourSolid_[std::size_t(side)].assign(faceNodes(Side(side)), 0);
  }
  nodes_ = std::size_t(n_[0]) * std::size_t(n_[1]) * std::size_t(n_[2]);
  tauMinus_ = parameters.diffusivity / L::cs2 + 0.5;
  tauPlus_ = 0.5 + parameters.magic / (tauMinus_ - 0.5);
  stride_ = (std::size_t(n_[0]) + detail::kBlock - 1) / detail::kBlock * detail::kBlock;
  plane_ = stride_ * std::size_t(rows());
  if (precision_ == Precision::Single) {
    g_ = {alignedZeros<float>(std::size_t(Q) * plane_).release(), std::free};
  } else {
    g_ = {alignedZeros<double>(std::size_t(Q) * plane_).release(), std::free};
  }
  u_.assign(std::size_t(D) * plane_, 0.0f);
  solid_.assign(nodes_, 0);
  rowFlow_.assign(std::size_t(rows()) * 2 * kSides, 0.0);
  describeLines();
}

template <class L>
std::size_t AdvectionDiffusion<L>::at(std::size_t n) const {
  const std::size_t nx = std::size_t(n_[0]);
  return n % nx + stride_ * (n / nx);
}

// w_i C (1 + c_i.u / cs2), plus the axis part of C u u: C u_a^2 / 2 on each link along axis a
// and -C |u|^2 at rest (sum over i unchanged, second moment C (cs2 I + diag(u u))).
template <class L>
double AdvectionDiffusion<L>::equilibrium(int i, double c, const double* u) {
  double cu = 0.0, uu = 0.0;
  for (int a = 0; a < D; ++a) {
    cu += L::c[std::size_t(i)][std::size_t(a)] * u[a];
    uu += u[a] * u[a];
  }
  if (i == 0) return c * (L::w[0] - uu);
  int axis = 0;
  while (L::c[std::size_t(i)][std::size_t(axis)] == 0) ++axis;
  return c * (L::w[std::size_t(i)] * (1.0 + cu / L::cs2) + 0.5 * u[axis] * u[axis]);
}

template <class L>
std::size_t AdvectionDiffusion<L>::faceNodes(Side s) const {
  const auto t = tangentialAxes(axisOf(s));
  return std::size_t(n_[std::size_t(t[0])]) * std::size_t(n_[std::size_t(t[1])]);
}

template <class L>
std::size_t AdvectionDiffusion<L>::faceIndex(Side s, int x, int y, int z) const {
  const auto t = tangentialAxes(axisOf(s));
  const int at[3] = {x, y, z};
  return std::size_t(at[t[0]]) + std::size_t(n_[std::size_t(t[0])]) * std::size_t(at[t[1]]);
}

template <class L>
std::size_t AdvectionDiffusion<L>::faceNode(Side s, std::size_t f) const {
  const int axis = axisOf(s);
  const auto t = tangentialAxes(axis);
  const std::size_t first = std::size_t(n_[std::size_t(t[0])]);
  int at[3] = {0, 0, 0};
  at[axis] = endOf(s) > 0 ? n_[std::size_t(axis)] - 1 : 0;
  at[t[0]] = int(f % first);
  at[t[1]] = int(f / first);
  return node(at[0], at[1], at[2]);
}

// The collision of the Neighbour sides' face nodes: what leaves through each, one population
// per face node (0 at the solid ones).
template <class L>
void AdvectionDiffusion<L>::collide() {
  const double omegaPlus = 1.0 / tauPlus_, omegaMinus = 1.0 / tauMinus_;
  for (int s = 0; s < kSides; ++s) {
    if (!facesNeighbour(Side(s))) continue;
    const int axis = axisOf(Side(s));
    const int i = endOf(Side(s)) > 0 ? L::pairs[std::size_t(axis)]
                                     : L::opposite[std::size_t(L::pairs[std::size_t(axis)])];
    std::vector<double>& out = leaving_[std::size_t(s)];
    const std::ptrdiff_t faces = std::ptrdiff_t(out.size());
    withStored([&](const auto* stored) {
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t f = 0; f < faces; ++f) {
        const std::size_t n = faceNode(Side(s), std::size_t(f));
        if (solid_[n]) {
          out[std::size_t(f)] = 0.0;
          continue;
        }
        const std::size_t k = at(n);
        double g[Q], u[D];
        for (int j = 0; j < Q; ++j) g[j] = double(stored[std::size_t(j) * plane_ + k]);
        for (int a = 0; a < D; ++a) u[a] = double(u_[std::size_t(a) * plane_ + k]);
        detail::collideSolute<L>(g, u, omegaPlus, omegaMinus);
        out[std::size_t(f)] = g[i];
      }
    });
  }
}

template <class L>
void AdvectionDiffusion<L>::leaving(Side s, std::vector<double>& out) const {
  out = leaving_[std::size_t(int(s))];
}

template <class L>
std::vector<std::uint8_t> AdvectionDiffusion<L>::faceSolid(Side s) const {
  std::vector<std::uint8_t> flags(faceNodes(s));
  for (std::size_t f = 0; f < flags.size(); ++f) flags[f] = solid_[faceNode(s, f)];
  return flags;
}

template <class L>
void AdvectionDiffusion<L>::setNeighbourSolid(
    const std::array<std::vector<std::uint8_t>, kSides>& solid) {
  for (int s = 0; s < kSides; ++s) {
    if (!facesNeighbour(Side(s))) continue;
    if (solid[std::size_t(s)].size() != faceNodes(Side(s))) {
      throw std::invalid_argument(
          "AdvectionDiffusion::setNeighbourSolid: not one flag per face node of a Neighbour side");
    }
    neighbourSolid_[std::size_t(s)] = solid[std::size_t(s)];
  }
  describeLines();
}

// Stored in single precision: each component within a relative 2^-24 (6e-8) of the given one.
template <class L>
void AdvectionDiffusion<L>::setVelocity(std::array<std::vector<double>, D> u) {
  for (int a = 0; a < D; ++a) {
    if (u[std::size_t(a)].size() != nodes_) {
      throw std::invalid_argument("AdvectionDiffusion::setVelocity: not one value per node");
    }
  }
  for (int a = 0; a < D; ++a) {
    for (std::size_t n = 0; n < nodes_; ++n) {
      u_[std::size_t(a) * plane_ + at(n)] = float(u[std::size_t(a)][n]);
    }
  }
}

template <class L>
void AdvectionDiffusion<L>::setSolid(const std::vector<std::uint8_t>& solid) {
  if (solid.size() != nodes_) {
    throw std::invalid_argument("AdvectionDiffusion::setSolid: not one value per node");
  }
  solid_ = solid;
  sinks_.clear();
  sources_.clear();
  consumed_.clear();
  // Both population arrays hold 0 at the solid nodes, which step() then leaves alone (or writes
  // 0 to, in a line with fluid nodes).
  withStored([&](auto* g) {
    for (std::size_t n = 0; n < nodes_; ++n) {
      if (!solid_[n]) continue;
      for (int i = 0; i < Q; ++i) g[std::size_t(i) * plane_ + at(n)] = 0;
    }
  });
  describeLines();
}

template <class L>
void AdvectionDiffusion<L>::setConcentration(const std::vector<double>& c) {
  if (c.size() != nodes_) {
    throw std::invalid_argument("AdvectionDiffusion::setConcentration: not one value per node");
  }
  withStored([&](auto* g) {
    using S = std::remove_reference_t<decltype(*g)>;
    for (std::size_t n = 0; n < nodes_; ++n) {
      const std::size_t k = at(n);
      double u[3] = {0.0, 0.0, 0.0};
      for (int a = 0; a < D; ++a) u[a] = double(u_[std::size_t(a) * plane_ + k]);
      for (int i = 0; i < Q; ++i) {
        g[std::size_t(i) * plane_ + k] = S(solid_[n] ? 0.0 : equilibrium(i, c[n], u));
      }
    }
  });
}

// Virtual row v: row v of the block, or across the slowest axis (y in 2D, z in 3D) where it is
// periodic the row it wraps to; none otherwise (then `row` is left as it is). Its lines with fluid
// are collided into `row` (Q rows of the ring's width); along a periodic x, the guards before and
// after the row take its other end.
template <class L>
template <class S>
void AdvectionDiffusion<L>::collideRow(double* row, long v) const {
  const long rowCount = rows();
  long p = v;
  if (p < 0 || p >= rowCount) {
    if (sides_[std::size_t(2 * (D - 1))].type != TransportSideType::Periodic) return;
    p = ((p % rowCount) + rowCount) % rowCount;
  }
  const std::size_t width = stride_ + 2 * kRingGuard;
  double* slot = row + kRingGuard;
  const double omegaPlus = 1.0 / tauPlus_, omegaMinus = 1.0 / tauMinus_;
  using detail::NodeVector;
  const S* g = stored<S>() + std::size_t(p) * stride_;
  const float* u = u_.data() + std::size_t(p) * stride_;
  for (std::uint32_t k = rowLines_[std::size_t(p)]; k < rowLines_[std::size_t(p) + 1]; ++k) {
    const std::size_t x0 = std::size_t(lines_[k].line) * detail::kBlock;
#pragma GCC unroll 7
    for (int i = 0; i < Q; ++i)
      __builtin_prefetch(g + std::size_t(i) * plane_ + x0 + kPrefetchNodes, 0, 0);
#pragma GCC unroll 3
    for (int a = 0; a < D; ++a)
      __builtin_prefetch(u + std::size_t(a) * plane_ + x0 + kPrefetchNodes, 0, 0);
    for (std::size_t h = 0; h < std::size_t(detail::kBlock); h += detail::kVectorDoubles) {
      NodeVector f[Q], w[D];
#pragma GCC unroll 7
      for (int i = 0; i < Q; ++i) f[i] = detail::loadStored(g + std::size_t(i) * plane_ + x0 + h);
#pragma GCC unroll 3
      for (int a = 0; a < D; ++a) w[a] = detail::loadStored(u + std::size_t(a) * plane_ + x0 + h);
      detail::collideSolute<L>(f, w, omegaPlus, omegaMinus);
#pragma GCC unroll 7
      for (int i = 0; i < Q; ++i) detail::storeNodes(slot + std::size_t(i) * width + x0 + h, f[i]);
    }
  }
  if (sides_[std::size_t(int(Side::Left))].type == TransportSideType::Periodic) {
    const int px = L::pairs[0], mx = L::opposite[std::size_t(px)];
    slot[std::size_t(px) * width - 1] = slot[std::size_t(px) * width + std::size_t(n_[0]) - 1];
    slot[std::size_t(mx) * width + std::size_t(n_[0])] = slot[std::size_t(mx) * width];
  }
}

// Row r of the next step: each line's populations pulled out of the ring (the collided rows r -
// S ... r + S), bounce-back and the solid lanes chosen per lane, then the links through the
// sides: a prescribed concentration's equilibrium at the node's velocity, an outflow's own
// population in that direction, a Neighbour side's entering one. What crosses the open sides is
// summed into in[side] and out[side], node by node in x order; what comes in is counted as it is
// stored (rounded to S).
template <class L>
template <class S>
void AdvectionDiffusion<L>::streamRow(const double* ring, int r, double* in, double* out) {
  for (int s = 0; s < 2 * kSides; ++s) in[s] = 0.0;
  const int y = r % n_[1], z = r / n_[1];
  const long span = 2L * (D == 2 ? 1 : n_[1]) + 1;
  const std::size_t width = stride_ + 2 * kRingGuard;
  const long here = r % span;  // the slot of row r; the others within S of it
  auto slot = [&](long v) {
    long s = here + (v - r);
    s += s < 0 ? span : s >= span ? -span : 0;
    return ring + std::size_t(s) * Q * width + kRingGuard;
  };
  const bool periodicY = sides_[std::size_t(int(Side::Bottom))].type == TransportSideType::Periodic;
  // The rows the pulls along y (and z) come from; a row across a non-periodic side is never read
  // where it matters (those links bounce back or are fixes), the row itself stands in for it.
  long down = r - 1, up = r + 1, back = r, front = r;
  if constexpr (D == 3) {
    const long ny = n_[1];
    if (y == 0) down = periodicY ? r + ny - 1 : r;
    if (y == n_[1] - 1) up = periodicY ? r - ny + 1 : r;
    const bool periodicZ = sides_[std::size_t(int(Side::Back))].type == TransportSideType::Periodic;
    back = z > 0 || periodicZ ? r - ny : r;
    front = z < n_[2] - 1 || periodicZ ? r + ny : r;
  } else {
    if (y == 0 && !periodicY) down = r;
    if (y == n_[1] - 1 && !periodicY) up = r;
  }
  const double* own = slot(r);
  const double* src[Q];
  src[0] = own;
  {
    const int px = L::pairs[0], mx = L::opposite[std::size_t(px)];
    src[px] = own + std::size_t(px) * width - 1;
    src[mx] = own + std::size_t(mx) * width + 1;
    const int py = L::pairs[1], my = L::opposite[std::size_t(py)];
    src[py] = slot(down) + std::size_t(py) * width;
    src[my] = slot(up) + std::size_t(my) * width;
    if constexpr (D == 3) {
      const int pz = L::pairs[2], mz = L::opposite[std::size_t(pz)];
      src[pz] = slot(back) + std::size_t(pz) * width;
      src[mz] = slot(front) + std::size_t(mz) * width;
    }
  }
  S* next = stored<S>() + std::size_t(r) * stride_;  // in place: row r was collided S rows ago
  using detail::kBlock;
  using detail::kVectorDoubles;
  using detail::NodeVector;
  const NodeVector zero = NodeVector{} * 0.0;
  for (std::uint32_t k = rowLines_[std::size_t(r)]; k < rowLines_[std::size_t(r) + 1]; ++k) {
    const Line& line = lines_[k];
    const std::size_t x0 = std::size_t(line.line) * kBlock;
    if (line.plain) {
      for (std::size_t h = 0; h < std::size_t(kBlock); h += kVectorDoubles) {
#pragma GCC unroll 7
        for (int i = 0; i < Q; ++i) {
          detail::storeStored(next + std::size_t(i) * plane_ + x0 + h,
                              detail::loadNodes(src[i] + x0 + h));
        }
      }
      continue;
    }
    alignas(64) double tile[Q][kBlock];
    for (std::size_t h = 0; h < std::size_t(kBlock); h += kVectorDoubles) {
      const unsigned fluid = unsigned(line.fluid) >> h;
#pragma GCC unroll 7
      for (int i = 0; i < Q; ++i) {
        NodeVector v = detail::loadNodes(src[i] + x0 + h);
        if (i > 0) {
          const int o = L::opposite[std::size_t(i)];
          v = detail::select(unsigned(line.bounce[i - 1]) >> h,
                             detail::loadNodes(own + std::size_t(o) * width + x0 + h), v);
        }
        detail::storeNodes(tile[i] + h, detail::select(fluid, v, zero));
      }
    }
    for (std::uint32_t f = line.fixBegin; f < line.fixEnd; ++f) {
      const Fix& fix = fixes_[f];
      const int i = fix.i, o = L::opposite[std::size_t(i)], side = fix.side;
      const std::size_t x = fix.x;
      double& incoming = tile[i][x - x0];
      const TransportSideType type = sides_[std::size_t(side)].type;
      if (type == TransportSideType::Neighbour) {
        incoming = entering_[std::size_t(side)][fix.face];
        continue;
      }
      if (type == TransportSideType::Concentration) {
        double u[3] = {0.0, 0.0, 0.0};
        for (int a = 0; a < D; ++a)
          u[a] = double(u_[std::size_t(a) * plane_ + std::size_t(r) * stride_ + x]);
        incoming = equilibrium(i, sides_[std::size_t(side)].concentration, u);
      } else {
        // An outflow: where the flow leaves, the node's own population in that direction (zero
        // gradient); where it comes back in (a recirculation through the side), nothing: the
        // fluid that re-enters brings no solute; nothing either where the next node inwards is
        // solid, whose bounce-back already returns that population to the node. A copy there is
        // a second one of what also bounces back, and around a pocket that only the side feeds
        // (a node or two between a particle on the outlet and a wall) that loop gains solute
        // without bound.
        double inward = 0.0;
        for (int a = 0; a < D; ++a) {
          inward += L::c[std::size_t(i)][std::size_t(a)] *
                    double(u_[std::size_t(a) * plane_ + std::size_t(r) * stride_ + x]);
        }
        incoming = inward > 0.0 || fix.walled ? 0.0 : own[std::size_t(i) * width + x];
      }
      incoming = double(S(incoming));
      in[side] += incoming;
      out[side] += own[std::size_t(o) * width + x];
    }
#pragma GCC unroll 7
    for (int i = 0; i < Q; ++i) {
      for (std::size_t h = 0; h < std::size_t(kBlock); h += kVectorDoubles) {
        detail::storeStored(next + std::size_t(i) * plane_ + x0 + h,
                            detail::loadNodes(tile[i] + h));
      }
    }
  }
}

// The step in one pass, in place: the rows in contiguous shares, one per thread; in each share
// row r + S collided into the thread's ring and then row r streamed out of it into the same
// array, over the row it replaces (collided S rows before, its lines still in cache: no
// write-allocate traffic, one population array). The rows a share needs from its neighbours'
// (the S on either side of its ends, and across a periodic slowest axis the other end's) are
// overwritten by them during the pass: each share's first 2 S rows about its start are collided
// into an edge buffer before any row is written. What crosses the open sides is summed per row,
// then over the rows in order (the same sums for any number of threads).
template <class L>
void AdvectionDiffusion<L>::stream() {
  if (precision_ == Precision::Single) {
    streamStored<float>();
  } else {
    streamStored<double>();
  }
}

template <class L>
template <class S>
void AdvectionDiffusion<L>::streamStored() {
  const int rowCount = rows();
  const long reach = D == 2 ? 1 : n_[1];
  const long span = 2 * reach + 1;
  const std::size_t rowDoubles = std::size_t(Q) * (stride_ + 2 * kRingGuard);
  const int team = omp_get_max_threads();
  while (int(rings_.size()) < team) rings_.push_back(alignedZeros(std::size_t(span) * rowDoubles));
  while (int(edges_.size()) < team)
    edges_.push_back(alignedZeros(std::size_t(2 * reach) * rowDoubles));
#pragma omp parallel
  {
    const int thread = omp_get_thread_num(), threads = omp_get_num_threads();
    auto start = [&](int k) { return long(rowCount) * k / threads; };
    // Edge k: the collided virtual rows [start(k) - S, start(k) + S).
    for (long v = start(thread) - reach; v < start(thread) + reach; ++v) {
      collideRow<S>(
          edges_[std::size_t(thread)].get() + std::size_t(v - start(thread) + reach) * rowDoubles,
          v);
    }
#pragma omp barrier
    const long a = start(thread), b = start(thread + 1);
    double* ring = rings_[std::size_t(thread)].get();
    // Virtual row v into its slot: the share's own rows collided now (not written before row
    // v - S is streamed), the others' taken from their edges.
    auto place = [&](long v) {
      double* slot = ring + std::size_t(((v % span) + span) % span) * rowDoubles;
      if (v >= a && v < b) {
        collideRow<S>(slot, v);
        return;
      }
      const double* from;
      if (v < a) {
        from = edges_[std::size_t(thread)].get() + std::size_t(v - a + reach) * rowDoubles;
      } else if (thread + 1 < threads) {
        from = edges_[std::size_t(thread) + 1].get() + std::size_t(v - b + reach) * rowDoubles;
      } else {  // past the last row: across the slowest axis, the first share's edge
        from = edges_[0].get() + std::size_t(v - rowCount + reach) * rowDoubles;
      }
      std::copy(from, from + rowDoubles, slot);
    };
    if (a < b) {
      for (long v = a - reach; v < a + reach; ++v) place(v);
      for (long r = a; r < b; ++r) {
        place(r + reach);
        double* in = rowFlow_.data() + std::size_t(r) * 2 * kSides;
        streamRow<S>(ring, int(r), in, in + kSides);
      }
    }
  }
  std::array<double, kSides> in{}, out{};  // this step's, added to the totals below
  for (int row = 0; row < rowCount; ++row) {
    const double* flow = rowFlow_.data() + std::size_t(row) * 2 * kSides;
    for (int side = 0; side < kSides; ++side) {
      in[std::size_t(side)] += flow[side];
      out[std::size_t(side)] += flow[kSides + side];
    }
  }
  // Compensated (Kahan) sums: the totals of many steps keep the round-off of one.
  auto add = [](double& total, double& lost, double value) {
    const double y = value - lost, t = total + y;
    lost = (t - total) - y;
    total = t;
  };
  for (int side = 0; side < kSides; ++side) {
    add(in_[std::size_t(side)], inLost_[std::size_t(side)], in[std::size_t(side)]);
    add(out_[std::size_t(side)], outLost_[std::size_t(side)], out[std::size_t(side)]);
  }
  ++steps_;
}

template <class L>
std::vector<double> AdvectionDiffusion<L>::concentration() const {
  std::vector<double> c(nodes_, 0.0);
  withStored([&](const auto* g) {
    for (int i = 0; i < Q; ++i) {
      for (std::size_t n = 0; n < nodes_; ++n) c[n] += double(g[std::size_t(i) * plane_ + at(n)]);
    }
  });
  return c;
}

template <class L>
double AdvectionDiffusion<L>::mass() const {
  double sum = 0.0;
  withStored([&](const auto* g) {
    for (int i = 0; i < Q; ++i) {
      for (std::size_t n = 0; n < nodes_; ++n) sum += double(g[std::size_t(i) * plane_ + at(n)]);
    }
  });
  return sum;
}

template <class L>
std::vector<double> AdvectionDiffusion<L>::populationsByNode() const {
  std::vector<double> f(std::size_t(Q) * nodes_);
  withStored([&](const auto* g) {
    for (std::size_t n = 0; n < nodes_; ++n) {
      for (int i = 0; i < Q; ++i) {
        f[n * Q + std::size_t(i)] = double(g[std::size_t(i) * plane_ + at(n)]);
      }
    }
  });
  return f;
}

template <class L>
void AdvectionDiffusion<L>::population(int i, double* values) const {
  if (i < 0 || i >= Q) throw std::invalid_argument("AdvectionDiffusion: no such direction");
  withStored([&](const auto* g) {
    for (std::size_t n = 0; n < nodes_; ++n) values[n] = double(g[std::size_t(i) * plane_ + at(n)]);
  });
}

template <class L>
std::array<double, 4 * kSides> AdvectionDiffusion<L>::sideCounts() const {
  std::array<double, 4 * kSides> counts{};
  for (std::size_t s = 0; s < std::size_t(kSides); ++s) {
    counts[s] = in_[s];
    counts[kSides + s] = out_[s];
    counts[2 * kSides + s] = inLost_[s];
    counts[3 * kSides + s] = outLost_[s];
  }
  return counts;
}

template <class L>
void AdvectionDiffusion<L>::restore(const std::vector<double>& byNode,
                                    const std::array<double, 4 * kSides>& counts, long steps) {
  if (byNode.size() != std::size_t(Q) * nodes_) {
    throw std::invalid_argument("AdvectionDiffusion::restore: not Q populations per node");
  }
  withStored([&](auto* g) {
    using S = std::remove_reference_t<decltype(*g)>;
    for (std::size_t n = 0; n < nodes_; ++n) {
      for (int i = 0; i < Q; ++i) {
        g[std::size_t(i) * plane_ + at(n)] = S(solid_[n] ? 0.0 : byNode[n * Q + std::size_t(i)]);
      }
    }
  });
  for (std::size_t s = 0; s < std::size_t(kSides); ++s) {
    in_[s] = counts[s];
    out_[s] = counts[kSides + s];
    inLost_[s] = counts[2 * kSides + s];
    outLost_[s] = counts[3 * kSides + s];
  }
  steps_ = steps;
}

template class AdvectionDiffusion<D2Q5>;
template class AdvectionDiffusion<D3Q7>;

}  // namespace lbdem::lbm
