#include "advection_diffusion.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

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

template <class L>
AdvectionDiffusion<L>::AdvectionDiffusion(std::array<int, 3> n,
                                          const TransportParameters& parameters)
    : n_(n), sides_(parameters.sides) {
  if (D == 2) n_[2] = 1;
  for (int a = 0; a < 3; ++a) {
    if (n_[a] < 1) throw std::invalid_argument("AdvectionDiffusion: a lattice size is below 1");
  }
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
    neighbourSolid_[std::size_t(side)].assign(faceNodes(Side(side)), 0);
  }
  nodes_ = std::size_t(n_[0]) * std::size_t(n_[1]) * std::size_t(n_[2]);
  tauMinus_ = parameters.diffusivity / L::cs2 + 0.5;
  tauPlus_ = 0.5 + parameters.magic / (tauMinus_ - 0.5);
  g_.assign(std::size_t(Q) * nodes_, 0.0);
  next_.assign(std::size_t(Q) * nodes_, 0.0);
  for (auto& component : u_) component.assign(nodes_, 0.0);
  solid_.assign(nodes_, 0);
  rowFlow_.assign(std::size_t(n_[1]) * std::size_t(n_[2]) * 2 * kSides, 0.0);
  linkSources();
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

// For every fluid node and direction, where the population that arrives along c_i comes from.
template <class L>
void AdvectionDiffusion<L>::linkSources() {
  source_.assign(std::size_t(Q) * nodes_, kBounce);
  for (int z = 0; z < n_[2]; ++z) {
    for (int y = 0; y < n_[1]; ++y) {
      for (int x = 0; x < n_[0]; ++x) {
        const std::size_t here = node(x, y, z);
        if (solid_[here]) continue;
        for (int i = 1; i < Q; ++i) {
          int from[3] = {x, y, z};
          int side = -1;
          for (int a = 0; a < D; ++a) {
            from[a] -= L::c[std::size_t(i)][std::size_t(a)];
            if (from[a] >= 0 && from[a] < n_[a]) continue;
            side = 2 * a + (from[a] >= n_[a] ? 1 : 0);
            if (sides_[std::size_t(side)].type == TransportSideType::Periodic) {
              from[a] = (from[a] + n_[a]) % n_[a];
              side = -1;
            }
          }
          std::int32_t& s = source_[std::size_t(i) * nodes_ + here];
          if (side >= 0) {
            const TransportSideType t = sides_[std::size_t(side)].type;
            const bool wall =
                t == TransportSideType::ZeroFlux ||
                (t == TransportSideType::Neighbour &&
                 neighbourSolid_[std::size_t(side)][faceIndex(Side(side), x, y, z)] != 0);
            s = wall ? kBounce : kSide + side;
          } else {
            const std::size_t there = node(from[0], from[1], from[2]);
            s = solid_[there] ? kBounce : std::int32_t(there);
          }
        }
      }
    }
  }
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

template <class L>
void AdvectionDiffusion<L>::leaving(Side s, std::vector<double>& out) const {
  const int axis = axisOf(s);
  const int i = endOf(s) > 0 ? L::pairs[std::size_t(axis)]
                             : L::opposite[std::size_t(L::pairs[std::size_t(axis)])];
  const std::size_t faces = faceNodes(s);
  out.resize(faces);
  for (std::size_t f = 0; f < faces; ++f) out[f] = g_[std::size_t(i) * nodes_ + faceNode(s, f)];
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
  linkSources();
}

template <class L>
void AdvectionDiffusion<L>::setVelocity(std::array<std::vector<double>, D> u) {
  for (int a = 0; a < D; ++a) {
    if (u[std::size_t(a)].size() != nodes_) {
      throw std::invalid_argument("AdvectionDiffusion::setVelocity: not one value per node");
    }
  }
  u_ = std::move(u);
}

template <class L>
void AdvectionDiffusion<L>::setSolid(const std::vector<std::uint8_t>& solid) {
  if (solid.size() != nodes_) {
    throw std::invalid_argument("AdvectionDiffusion::setSolid: not one value per node");
  }
  solid_ = solid;
  // Both population arrays hold 0 at the solid nodes, which step() then leaves alone.
  for (std::size_t n = 0; n < nodes_; ++n) {
    if (!solid_[n]) continue;
    for (int i = 0; i < Q; ++i)
      g_[std::size_t(i) * nodes_ + n] = next_[std::size_t(i) * nodes_ + n] = 0.0;
  }
  linkSources();
}

template <class L>
void AdvectionDiffusion<L>::setConcentration(const std::vector<double>& c) {
  if (c.size() != nodes_) {
    throw std::invalid_argument("AdvectionDiffusion::setConcentration: not one value per node");
  }
  for (std::size_t n = 0; n < nodes_; ++n) {
    double u[3] = {0.0, 0.0, 0.0};
    for (int a = 0; a < D; ++a) u[a] = u_[std::size_t(a)][n];
    for (int i = 0; i < Q; ++i) {
      g_[std::size_t(i) * nodes_ + n] = solid_[n] ? 0.0 : equilibrium(i, c[n], u);
    }
  }
}

// Collision (TRT, in place) at every fluid node, then streaming by pull from source_; the open
// sides' incoming populations are their equilibrium (a concentration side) or the node's own
// outgoing one in that direction (an outflow), and what leaves through them is the node's
// population in the opposite direction.
template <class L>
void AdvectionDiffusion<L>::collide() {
  const double omegaPlus = 1.0 / tauPlus_, omegaMinus = 1.0 / tauMinus_;
  const std::size_t N = nodes_;
  // Per pair (i, -i) along axis a (the descriptors list +x, +y (, +z) as their pairs): the
  // equilibria's sum c (2 w + u_a^2) and difference 2 w c u_a / cs2.
  constexpr double w0 = L::w[0], w = L::w[1], twoW = 2.0 * w / L::cs2;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t node = 0; node < std::ptrdiff_t(N); ++node) {
    const std::size_t n = std::size_t(node);
    if (solid_[n]) continue;
    double c = 0.0;
    for (int i = 0; i < Q; ++i) c += g_[std::size_t(i) * N + n];
    double uu = 0.0;
    for (int a = 0; a < D; ++a) uu += u_[std::size_t(a)][n] * u_[std::size_t(a)][n];
    double& g0 = g_[n];
    g0 -= omegaPlus * (g0 - c * (w0 - uu));
    for (int a = 0; a < D; ++a) {
      const int i = L::pairs[std::size_t(a)], o = L::opposite[std::size_t(i)];
      const double ua = u_[std::size_t(a)][n];
      double& gi = g_[std::size_t(i) * N + n];
      double& go = g_[std::size_t(o) * N + n];
      const double plus = 0.5 * ((gi + go) - c * (2.0 * w + ua * ua));
      const double minus = 0.5 * ((gi - go) - c * twoW * ua);
      gi -= omegaPlus * plus + omegaMinus * minus;
      go -= omegaPlus * plus - omegaMinus * minus;
    }
  }
}

template <class L>
void AdvectionDiffusion<L>::stream() {
  const std::size_t N = nodes_;
  // Streaming, the rows shared among the threads; what crosses the open sides is summed per
  // row, then over the rows in order (the same sums for any number of threads).
  const int rows = n_[1] * n_[2];
#pragma omp parallel for schedule(static)
  for (int row = 0; row < rows; ++row) {
    double* in = rowFlow_.data() + std::size_t(row) * 2 * kSides;
    double* out = in + kSides;
    for (int side = 0; side < 2 * kSides; ++side) in[side] = 0.0;
    const std::size_t begin = std::size_t(row) * std::size_t(n_[0]);
    const int y = row % n_[1], z = row / n_[1];
    for (std::size_t n = begin; n < begin + std::size_t(n_[0]); ++n) {
      if (solid_[n]) continue;
      next_[n] = g_[n];
      for (int i = 1; i < Q; ++i) {
        const std::int32_t s = source_[std::size_t(i) * N + n];
        const int o = L::opposite[std::size_t(i)];
        double& incoming = next_[std::size_t(i) * N + n];
        if (s >= 0) {
          incoming = g_[std::size_t(i) * N + std::size_t(s)];
        } else if (s == kBounce) {
          incoming = g_[std::size_t(o) * N + n];
        } else {
          const int side = s - kSide;
          const TransportSideType type = sides_[std::size_t(side)].type;
          if (type == TransportSideType::Neighbour) {
            incoming = entering_[std::size_t(side)][faceIndex(Side(side), int(n - begin), y, z)];
            continue;
          }
          if (type == TransportSideType::Concentration) {
            double u[3] = {0.0, 0.0, 0.0};
            for (int a = 0; a < D; ++a) u[a] = u_[std::size_t(a)][n];
            incoming = equilibrium(i, sides_[std::size_t(side)].concentration, u);
          } else {
            incoming = g_[std::size_t(i) * N + n];
          }
          in[side] += incoming;
          out[side] += g_[std::size_t(o) * N + n];
        }
      }
    }
  }
  std::array<double, kSides> in{}, out{};  // this step's, added to the totals below
  for (int row = 0; row < rows; ++row) {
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
  g_.swap(next_);
  ++steps_;
}

template <class L>
std::vector<double> AdvectionDiffusion<L>::concentration() const {
  std::vector<double> c(nodes_, 0.0);
  for (int i = 0; i < Q; ++i) {
    for (std::size_t n = 0; n < nodes_; ++n) c[n] += g_[std::size_t(i) * nodes_ + n];
  }
  return c;
}

template <class L>
double AdvectionDiffusion<L>::mass() const {
  double sum = 0.0;
  for (double v : g_) sum += v;
  return sum;
}

template <class L>
std::vector<double> AdvectionDiffusion<L>::populationsByNode() const {
  std::vector<double> f(std::size_t(Q) * nodes_);
  for (std::size_t n = 0; n < nodes_; ++n) {
    for (int i = 0; i < Q; ++i) f[n * Q + std::size_t(i)] = g_[std::size_t(i) * nodes_ + n];
  }
  return f;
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
  for (std::size_t n = 0; n < nodes_; ++n) {
    for (int i = 0; i < Q; ++i) {
      g_[std::size_t(i) * nodes_ + n] = solid_[n] ? 0.0 : byNode[n * Q + std::size_t(i)];
    }
  }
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
