// The solute lattice's one-pass line update (lbm/advection_diffusion.h) against a node-by-node
// reference update kept here (the scheme as it was first written: a collision pass and a pull
// through a table of sources): random fields, every side type, 1 to 3 threads, both precisions;
// the populations and the side counts agree to the bit.
#include <gtest/gtest.h>
#include <omp.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "advection_diffusion.h"

using namespace lbdem::lbm;

namespace reference {

// The solute update as it was first written (one pass colliding every node in place, a second
// streaming by pull from a table of sources), kept here to check the one-pass line update
// against: the same scheme node by node, the carrier's velocity in double precision. `single`:
// every population rounded to float where it is stored (the start, and after each streaming;
// what enters through an open side counted rounded), the rest in double.
template <class L>
struct Solute {
  static constexpr int D = L::D, Q = L::Q;
  std::array<int, 3> n;
  std::size_t N;
  double tauMinus, tauPlus;
  std::array<TransportSide, kSides> sides;
  std::vector<double> g, next;
  std::array<std::vector<double>, D> u;
  std::vector<std::uint8_t> solid;
  std::vector<std::int32_t> source;  // >= 0 a node, -1 bounce-back, -16 + s side s
  std::array<double, kSides> in{}, out{}, inLost{}, outLost{};
  bool single;

  Solute(std::array<int, 3> size, const TransportParameters& p)
      : n(size), sides(p.sides), single(p.precision == Precision::Single) {
    if (D == 2) n[2] = 1;
    N = std::size_t(n[0]) * n[1] * n[2];
    tauMinus = p.diffusivity / L::cs2 + 0.5;
    tauPlus = 0.5 + p.magic / (tauMinus - 0.5);
    g.assign(Q * N, 0.0);
    next.assign(Q * N, 0.0);
    for (auto& c : u) c.assign(N, 0.0);
    solid.assign(N, 0);
  }
  std::size_t node(int x, int y, int z) const {
    return std::size_t(x) + std::size_t(n[0]) * (std::size_t(y) + std::size_t(n[1]) * z);
  }
  void sources() {
    source.assign(Q * N, -1);
    for (int z = 0; z < n[2]; ++z) {
      for (int y = 0; y < n[1]; ++y) {
        for (int x = 0; x < n[0]; ++x) {
          if (solid[node(x, y, z)]) continue;
          for (int i = 1; i < Q; ++i) {
            int from[3] = {x, y, z}, side = -1;
            for (int a = 0; a < D; ++a) {
              from[a] -= L::c[i][a];
              if (from[a] >= 0 && from[a] < n[a]) continue;
              side = 2 * a + (from[a] >= n[a] ? 1 : 0);
              if (sides[side].type == TransportSideType::Periodic) {
                from[a] = (from[a] + n[a]) % n[a];
                side = -1;
              }
            }
            std::int32_t& s = source[i * N + node(x, y, z)];
            if (side >= 0) {
              s = sides[side].type == TransportSideType::ZeroFlux ? -1 : -16 + side;
            } else {
              s = solid[node(from[0], from[1], from[2])]
                      ? -1
                      : std::int32_t(node(from[0], from[1], from[2]));
            }
          }
        }
      }
    }
  }
  void step() {
    const double op = 1.0 / tauPlus, om = 1.0 / tauMinus;
    constexpr double w0 = L::w[0], w = L::w[1], twoW = 2.0 * w / L::cs2;
    for (std::size_t k = 0; k < N; ++k) {
      if (solid[k]) continue;
      double c = 0.0;
      for (int i = 0; i < Q; ++i) c += g[i * N + k];
      double uu = 0.0;
      for (int a = 0; a < D; ++a) uu += u[a][k] * u[a][k];
      double& g0 = g[k];
      g0 -= op * (g0 - c * (w0 - uu));
      for (int a = 0; a < D; ++a) {
        const int i = L::pairs[a], o = L::opposite[i];
        const double ua = u[a][k];
        double& gi = g[i * N + k];
        double& go = g[o * N + k];
        const double plus = 0.5 * ((gi + go) - c * (2.0 * w + ua * ua));
        const double minus = 0.5 * ((gi - go) - c * twoW * ua);
        gi -= op * plus + om * minus;
        go -= op * plus - om * minus;
      }
    }
    // What crosses the open sides summed per row, then over the rows in order, into
    // compensated totals.
    std::vector<std::array<double, 2 * kSides>> rows(std::size_t(n[1]) * n[2]);
    for (std::size_t k = 0; k < N; ++k) {
      if (solid[k]) continue;
      double* rowIn = rows[k / std::size_t(n[0])].data();
      double* rowOut = rowIn + kSides;
      next[k] = g[k];
      for (int i = 1; i < Q; ++i) {
        const std::int32_t s = source[i * N + k];
        const int o = L::opposite[i];
        double& incoming = next[i * N + k];
        if (s >= 0) {
          incoming = g[i * N + std::size_t(s)];
        } else if (s == -1) {
          incoming = g[o * N + k];
        } else {
          const int side = s + 16;
          if (sides[side].type == TransportSideType::Concentration) {
            double v[3] = {0.0, 0.0, 0.0};
            for (int a = 0; a < D; ++a) v[a] = u[a][k];
            incoming = AdvectionDiffusion<L>::equilibrium(i, sides[side].concentration, v);
          } else {
            // An outflow copies the node's own population, but none where the carrier points in
            // through the side or where the node onwards along c_i is solid (or behind a
            // zero-flux side), which would also bounce that population back.
            double inward = 0.0;
            for (int a = 0; a < D; ++a) inward += L::c[i][a] * u[a][k];
            const std::size_t nx = std::size_t(n[0]), ny = std::size_t(n[1]);
            int to[3] = {int(k % nx), int(k / nx % ny), int(k / (nx * ny))};
            int across = -1;
            for (int a = 0; a < D; ++a) {
              to[a] += L::c[i][a];
              if (to[a] >= 0 && to[a] < n[a]) continue;
              const int beyond = 2 * a + (to[a] >= n[a] ? 1 : 0);
              if (sides[beyond].type == TransportSideType::Periodic) {
                to[a] = (to[a] + n[a]) % n[a];
              } else {
                across = beyond;
              }
            }
            const bool walled = across >= 0 ? sides[across].type == TransportSideType::ZeroFlux
                                            : solid[node(to[0], to[1], to[2])] != 0;
            incoming = inward > 0.0 || walled ? 0.0 : g[i * N + k];
          }
          if (single) incoming = double(float(incoming));
          rowIn[side] += incoming;
          rowOut[side] += g[o * N + k];
        }
      }
    }
    std::array<double, kSides> stepIn{}, stepOut{};
    for (const auto& row : rows) {
      for (int s = 0; s < kSides; ++s) {
        stepIn[s] += row[s];
        stepOut[s] += row[kSides + s];
      }
    }
    auto add = [](double& total, double& lost, double value) {
      const double y = value - lost, t = total + y;
      lost = (t - total) - y;
      total = t;
    };
    for (int s = 0; s < kSides; ++s) {
      add(in[s], inLost[s], stepIn[s]);
      add(out[s], outLost[s], stepOut[s]);
    }
    g.swap(next);
    if (single) {
      for (double& v : g) v = double(float(v));
    }
  }
  std::vector<double> concentration() const {
    std::vector<double> c(N, 0.0);
    for (int i = 0; i < Q; ++i) {
      for (std::size_t k = 0; k < N; ++k) c[k] += g[i * N + k];
    }
    return c;
  }
};

}  // namespace reference

// The one-pass line update against the reference on random fields: random solid nodes (a
// quarter), random velocities (exact in single precision, as the lattice stores them) and
// concentrations, every side type (periodic pairs, zero flux, a prescribed concentration that
// changes from step to step, outflow), odd sizes (rows not a whole number of cache lines), on 1,
// 2 and 3 threads, in double and in single precision. The populations and the side counts agree
// to the bit.
template <class L>
void againstReference(std::array<int, 3> n, std::array<TransportSideType, kSides> types,
                      int threads, unsigned seed, Precision precision) {
  omp_set_num_threads(threads);
  TransportParameters p;
  p.diffusivity = 0.013;
  p.precision = precision;
  for (int s = 0; s < kSides; ++s) p.sides[s] = {types[s], 0.7};
  AdvectionDiffusion<L> lattice(n, p);
  reference::Solute<L> ref(n, p);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::uint8_t> solid(lattice.nodes());
  for (auto& s : solid) s = unit(rng) < 0.25;
  std::array<std::vector<double>, L::D> u;
  for (auto& c : u) {
    c.resize(lattice.nodes());
    for (double& v : c) v = double(float(0.08 * (unit(rng) - 0.5)));
  }
  std::vector<double> c0(lattice.nodes());
  for (double& v : c0) v = unit(rng);
  lattice.setVelocity(u);
  lattice.setSolid(solid);
  lattice.setConcentration(c0);
  ref.u = u;
  ref.solid = solid;
  ref.sources();
  for (std::size_t k = 0; k < ref.N; ++k) {
    for (int i = 0; i < L::Q; ++i) {
      double& g = ref.g[i * ref.N + k];
      g = solid[k] ? 0.0 : AdvectionDiffusion<L>::equilibrium(i, c0[k], [&] {
        static thread_local double v[3];
        for (int a = 0; a < 3; ++a) v[a] = a < L::D ? u[a][k] : 0.0;
        return v;
      }());
      if (ref.single) g = double(float(g));
    }
  }
  for (int t = 0; t < 60; ++t) {
    for (int s = 0; s < kSides; ++s) {
      const double c = 0.5 + 0.5 * std::sin(0.3 * t + s);
      lattice.setSideConcentration(Side(s), c);
      ref.sides[s].concentration = c;
    }
    lattice.step();
    ref.step();
  }
  omp_set_num_threads(1);
  const std::vector<double> byNode = lattice.populationsByNode();
  int differ = 0;
  for (std::size_t k = 0; k < ref.N; ++k) {
    for (int i = 0; i < L::Q; ++i) differ += byNode[k * L::Q + i] != ref.g[i * ref.N + k];
  }
  EXPECT_EQ(differ, 0) << L::name << " " << n[0] << " x " << n[1] << " x " << n[2] << ", "
                       << threads << " threads, " << precisionName(precision);
  EXPECT_EQ(lattice.concentration(), ref.concentration());
  for (int s = 0; s < kSides; ++s) {
    EXPECT_EQ(lattice.inflow()[s], ref.in[s]) << "side " << s;
    EXPECT_EQ(lattice.outflow()[s], ref.out[s]) << "side " << s;
  }
  double held = 0.0;
  for (double v : lattice.concentration()) held += v;
  EXPECT_GT(held, 0.1 * double(lattice.nodes()));  // the fields are not empty
}

TEST(AdvectionDiffusion, LineUpdateMatchesTheNodeByNodeReferenceToTheBit) {
  using T = TransportSideType;
  const std::array<T, kSides> open2d = {T::Concentration, T::Outflow,  T::ZeroFlux,
                                        T::Concentration, T::ZeroFlux, T::ZeroFlux};
  const std::array<T, kSides> periodic2d = {T::Periodic, T::Periodic, T::Concentration,
                                            T::Outflow,  T::ZeroFlux, T::ZeroFlux};
  const std::array<T, kSides> wrapped2d = {T::Outflow,  T::ZeroFlux, T::Periodic,
                                           T::Periodic, T::ZeroFlux, T::ZeroFlux};
  const std::array<T, kSides> periodic3d = {T::Periodic, T::Periodic, T::Periodic,
                                            T::Periodic, T::Periodic, T::Periodic};
  const std::array<T, kSides> open3d = {T::ZeroFlux, T::Outflow, T::Periodic,
                                        T::Periodic, T::Outflow, T::Concentration};
  const std::array<T, kSides> walls3d = {T::Concentration, T::ZeroFlux, T::Outflow,
                                         T::ZeroFlux,      T::Periodic, T::Periodic};
  for (Precision precision : {Precision::Double, Precision::Single}) {
    for (int threads : {1, 2, 3}) {
      againstReference<D2Q5>({37, 29, 1}, open2d, threads, 1, precision);
      againstReference<D2Q5>({16, 40, 1}, periodic2d, threads, 2, precision);
      againstReference<D2Q5>({21, 33, 1}, wrapped2d, threads, 3, precision);
      againstReference<D2Q5>({5, 3, 1}, wrapped2d, threads, 4, precision);
      againstReference<D3Q7>({13, 11, 9}, periodic3d, threads, 5, precision);
      againstReference<D3Q7>({16, 7, 10}, open3d, threads, 6, precision);
      againstReference<D3Q7>({9, 12, 11}, walls3d, threads, 7, precision);
    }
  }
}
