#include "conserving_carrier.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace lbdem::leach {

namespace {

constexpr long kClosed = -1;  // a link into a solid node or through a closed side
constexpr long kOpen = -2;    // a link through an inlet or an outlet

// The lattice's links: for each fluid node, its neighbour along each axis and end (2 a for -,
// 2 a + 1 for +): a node index, kClosed or kOpen.
struct Links {
  int directions = 4;
  std::vector<long> fluid;      // the fluid nodes
  std::vector<long> neighbour;  // directions per fluid node, in fluid's order
};

Links links(const CarrierLattice& l, const std::vector<std::uint8_t>& solid) {
  Links k;
  k.directions = 2 * l.dimension;
  const std::array<long, 3> n = {l.n[0], l.n[1], l.n[2]};
  const std::array<long, 3> stride = {1, n[0], n[0] * n[1]};
  for (long z = 0; z < n[2]; ++z) {
    for (long y = 0; y < n[1]; ++y) {
      for (long x = 0; x < n[0]; ++x) {
        const long node = x + n[0] * (y + n[1] * z);
        if (solid[std::size_t(node)]) continue;
        k.fluid.push_back(node);
        const std::array<long, 3> c = {x, y, z};
        for (int a = 0; a < l.dimension; ++a) {
          for (int end = 0; end < 2; ++end) {
            long to = c[std::size_t(a)] + (end ? 1 : -1);
            long link;
            if (to < 0 || to >= n[std::size_t(a)]) {
              if (l.periodic[std::size_t(a)]) {
                to = (to + n[std::size_t(a)]) % n[std::size_t(a)];
              } else {
                k.neighbour.push_back(l.open[std::size_t(2 * a + end)] ? kOpen : kClosed);
                continue;
              }
            }
            link = node + (to - c[std::size_t(a)]) * stride[std::size_t(a)];
            k.neighbour.push_back(solid[std::size_t(link)] ? kClosed : link);
          }
        }
      }
    }
  }
  return k;
}

// The net outflow of each fluid node per unit concentration, into out: over a link from x to a
// fluid neighbour along +-a, s (u_a(x) + u_a(y)) / 2 + (u_a(x)^2 - u_a(y)^2) / 2 (s = +-1); through
// an open side s u_a(x).
void outflow(const Links& k, const std::vector<std::vector<double>>& u, std::vector<double>& out) {
  const int dirs = k.directions;
  for (std::size_t f = 0; f < k.fluid.size(); ++f) {
    const long node = k.fluid[f];
    double sum = 0.0;
    for (int d = 0; d < dirs; ++d) {
      const long to = k.neighbour[f * std::size_t(dirs) + std::size_t(d)];
      const std::vector<double>& ua = u[std::size_t(d / 2)];
      const double s = d % 2 ? 1.0 : -1.0, here = ua[std::size_t(node)];
      if (to >= 0) {
        const double there = ua[std::size_t(to)];
        sum += s * 0.5 * (here + there) + 0.5 * (here * here - there * there);
      } else if (to == kOpen) {
        sum += s * here;
      }
    }
    out[std::size_t(node)] = sum;
  }
}

// The outflow's derivative at v applied to a change dv (J dv), into out: a link's flux changes
// by (s/2 + v_a(x)) dv_a(x) + (s/2 - v_a(y)) dv_a(y).
void linearOutflow(const Links& k, const std::vector<std::vector<double>>& v,
                   const std::vector<std::vector<double>>& dv, std::vector<double>& out) {
  const int dirs = k.directions;
  for (std::size_t f = 0; f < k.fluid.size(); ++f) {
    const long node = k.fluid[f];
    double sum = 0.0;
    for (int d = 0; d < dirs; ++d) {
      const long to = k.neighbour[f * std::size_t(dirs) + std::size_t(d)];
      const std::vector<double>& va = v[std::size_t(d / 2)];
      const std::vector<double>& da = dv[std::size_t(d / 2)];
      const double s = d % 2 ? 1.0 : -1.0;
      if (to >= 0) {
        sum += (0.5 * s + va[std::size_t(node)]) * da[std::size_t(node)] +
               (0.5 * s - va[std::size_t(to)]) * da[std::size_t(to)];
      } else if (to == kOpen) {
        sum += s * da[std::size_t(node)];
      }
    }
    out[std::size_t(node)] = sum;
  }
}

// Its transpose at v (J^T lambda), per axis, into w (its fluid nodes): node y's velocity along a
// enters the links of y in both directions, as either end, sum over s of
// (s/2 + v_a(y)) (lambda(y) - lambda(y + s e_a)).
void transposedOutflow(const Links& k, const std::vector<std::vector<double>>& v,
                       const std::vector<double>& lambda, std::vector<std::vector<double>>& w) {
  const int dirs = k.directions;
  for (std::size_t f = 0; f < k.fluid.size(); ++f) {
    const long node = k.fluid[f];
    for (auto& wa : w) wa[std::size_t(node)] = 0.0;
    for (int d = 0; d < dirs; ++d) {
      const long to = k.neighbour[f * std::size_t(dirs) + std::size_t(d)];
      const double s = d % 2 ? 1.0 : -1.0;
      double& wa = w[std::size_t(d / 2)][std::size_t(node)];
      if (to >= 0) {
        wa += (0.5 * s + v[std::size_t(d / 2)][std::size_t(node)]) *
              (lambda[std::size_t(node)] - lambda[std::size_t(to)]);
      } else if (to == kOpen) {
        wa += s * lambda[std::size_t(node)];
      }
    }
  }
}

double largest(const Links& k, const std::vector<double>& v) {
  double m = 0.0;
  for (long node : k.fluid) m = std::max(m, std::abs(v[std::size_t(node)]));
  return m;
}

double dot(const Links& k, const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (long node : k.fluid) s += a[std::size_t(node)] * b[std::size_t(node)];
  return s;
}

void fitOnce(const Links& k, const CarrierLattice& lattice, std::vector<std::vector<double>>& u,
             double speed, double target, CarrierFit& fit) {
  // Gauss-Newton: the least change dv with J dv = -outflow(u), J at u, by conjugate gradients on
  // J J^T mu = outflow(u) (dv = -J^T mu), each solved to a thousandth of the outflow (or the
  // target), until the outflow is at most the target. J is B plus the second-order part's
  // derivative, which is of the order of the speed: two to four steps.
  const std::size_t nodes = u[0].size();
  std::vector<double> rhs(nodes, 0.0), mu(nodes, 0.0), r(nodes, 0.0), p(nodes, 0.0), ap(nodes, 0.0);
  std::vector<std::vector<double>> w(u.size(), std::vector<double>(nodes, 0.0));
  const int maxIterations = 50 * int(std::max({lattice.n[0], lattice.n[1], lattice.n[2]})) + 1000;
  outflow(k, u, rhs);
  fit.before = largest(k, rhs) / speed;
  for (int step = 0; step < 12; ++step) {
    const double now = largest(k, rhs);
    if (now <= target) break;
    for (long node : k.fluid) {
      mu[std::size_t(node)] = 0.0;
      r[std::size_t(node)] = p[std::size_t(node)] = rhs[std::size_t(node)];
    }
    double rr = dot(k, r, r);
    const double enough = std::max(0.25 * target, 1e-3 * now);
    for (int it = 0; it < maxIterations && largest(k, r) > enough; ++it) {
      transposedOutflow(k, u, p, w);
      linearOutflow(k, u, w, ap);
      const double pap = dot(k, p, ap);
      if (!(pap > 0.0)) break;
      const double alpha = rr / pap;
      for (long node : k.fluid) {
        mu[std::size_t(node)] += alpha * p[std::size_t(node)];
        r[std::size_t(node)] -= alpha * ap[std::size_t(node)];
      }
      const double next = dot(k, r, r);
      const double beta = next / rr;
      rr = next;
      for (long node : k.fluid)
        p[std::size_t(node)] = r[std::size_t(node)] + beta * p[std::size_t(node)];
      ++fit.iterations;
    }
    transposedOutflow(k, u, mu, w);
    for (std::size_t a = 0; a < u.size(); ++a) {
      for (long node : k.fluid) u[a][std::size_t(node)] -= w[a][std::size_t(node)];
    }
    outflow(k, u, rhs);
  }
  fit.after = largest(k, rhs) / speed;
}

}  // namespace

CarrierFit conservingCarrier(const CarrierLattice& lattice, const std::vector<std::uint8_t>& solid,
                             std::vector<std::vector<double>>& u, double tolerance) {
  const std::size_t nodes =
      std::size_t(lattice.n[0]) * std::size_t(lattice.n[1]) * std::size_t(lattice.n[2]);
  if (solid.size() != nodes || int(u.size()) != lattice.dimension) {
    throw std::invalid_argument("conservingCarrier: fields of another size than the lattice");
  }
  for (const auto& ua : u) {
    if (ua.size() != nodes) {
      throw std::invalid_argument("conservingCarrier: fields of another size than the lattice");
    }
  }
  const Links k = links(lattice, solid);
  if (k.fluid.empty()) throw std::runtime_error("conservingCarrier: no fluid node");
  for (auto& ua : u) {
    for (std::size_t node = 0; node < nodes; ++node) {
      if (solid[node]) ua[node] = 0.0;
    }
  }
  double speed = 0.0;
  for (long node : k.fluid) {
    double uu = 0.0;
    for (const auto& ua : u) uu += ua[std::size_t(node)] * ua[std::size_t(node)];
    speed = std::max(speed, std::sqrt(uu));
  }
  CarrierFit fit;
  if (!(speed > 0.0)) return fit;
  const double target = tolerance * speed;
  // The flow out through the kept side: its fluid nodes' outward velocity.
  auto flowThrough = [&](const std::vector<std::vector<double>>& v) {
    const int side = lattice.keepFlowThrough, axis = side / 2, end = side % 2;
    const long at = end ? lattice.n[std::size_t(axis)] - 1 : 0;
    double sum = 0.0;
    for (long node : k.fluid) {
      long c = node;
      for (int a = 0; a < axis; ++a) c /= lattice.n[std::size_t(a)];
      if (c % lattice.n[std::size_t(axis)] == at)
        sum += (end ? 1.0 : -1.0) * v[std::size_t(axis)][std::size_t(node)];
    }
    return sum;
  };
  const double keep = lattice.keepFlowThrough >= 0 ? flowThrough(u) : 0.0;
  double before = -1.0;
  for (int round = 0; round < 8; ++round) {
    fitOnce(k, lattice, u, speed, target, fit);
    if (before < 0.0) before = fit.before;
    // No flow out to keep: the caller's own check says so (the leach: "no flow leaves").
    if (lattice.keepFlowThrough < 0 || !(keep > 0.0)) break;
    const double now = flowThrough(u);
    if (!(now > 0.0)) {
      throw std::runtime_error("conservingCarrier: no flow left through the kept side");
    }
    fit.flowScale = keep / now;
    if (std::abs(fit.flowScale - 1.0) <= tolerance) break;
    if (round == 7) {
      throw std::runtime_error("conservingCarrier: the kept flow did not settle (scale " +
                               std::to_string(fit.flowScale) + ")");
    }
    for (auto& ua : u)
      for (long node : k.fluid) ua[std::size_t(node)] *= fit.flowScale;
  }
  fit.before = before;
  fit.speedBefore = speed;
  for (long node : k.fluid) {
    double uu = 0.0;
    for (const auto& ua : u) uu += ua[std::size_t(node)] * ua[std::size_t(node)];
    fit.speedAfter = std::max(fit.speedAfter, std::sqrt(uu));
  }
  if (!(fit.after <= tolerance)) {
    throw std::runtime_error("conservingCarrier: the carrier's volume balance reached only " +
                             std::to_string(fit.after) + " of the largest speed after " +
                             std::to_string(fit.iterations) + " iterations");
  }
  return fit;
}

}  // namespace lbdem::leach
