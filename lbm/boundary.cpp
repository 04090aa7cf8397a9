#include "boundary.h"

namespace lbdem::lbm {

namespace {

// Directions of the descriptor, in ascending order (sums over them keep the order of i).
template <class L>
struct Directions {
  std::array<int, L::Q> i{};
  int count = 0;
  void add(int j) { i[count++] = j; }
};

// A side seen from inside the block: the axis it is normal to, its inward normal, its
// tangential axes, the nodes of its first layer, and its directions sorted by their component
// along the inward normal (built once per side and call, not per node).
template <class L>
struct Face {
  int axis;
  int inward;            // +1 on a low side, -1 on a high one
  std::array<int, 2> t;  // tangential axes (in 2D the second is z, a single plane)
  std::array<int, 3> n;  // local block size
  std::array<int, 3> normal{0, 0, 0};
  Directions<L> entering;  // c . n = 1: what the side condition writes
  Directions<L> inFace;    // c . n = 0
  Directions<L> leaving;   // c . n = -1
  // In the face and moving along t[k] (c_t != 0), for the tangential momentum S_t.
  std::array<Directions<L>, 2> alongT;

  Face(Side s, const LatticeLayout& l)
      : axis(axisOf(s)), inward(-endOf(s)), t(tangentialAxes(axis)), n{l.nx(), l.ny(), l.nz()} {
    normal[axis] = inward;
    for (int i = 0; i < L::Q; ++i) {
      const int cn = L::c[i][axis] * inward;
      if (cn == 1) entering.add(i);
      if (cn == -1) leaving.add(i);
      if (cn != 0) continue;
      inFace.add(i);
      for (int k = 0; k < 2; ++k) {
        if (L::c[i][t[k]] != 0) alongT[k].add(i);
      }
    }
  }
  // The first-layer node at positions (a, b) along t[0] and t[1].
  std::ptrdiff_t node(const LatticeLayout& l, int a, int b) const {
    std::array<int, 3> p{0, 0, 0};
    p[axis] = inward > 0 ? 0 : n[axis] - 1;
    p[t[0]] = a;
    p[t[1]] = b;
    return l.index(p[0], p[1], p[2]);
  }
};

}  // namespace

Boundaries::Boundaries(const Decomposition& decomposition, const SideConditions& sides,
                       EquilibriumModel equilibrium)
    : decomposition_(decomposition), sides_(sides), equilibrium_(equilibrium) {}

template <class L, class S>
void Boundaries::apply(BasicLattice<L, S>& lattice) const {
  const int sides = 2 * L::D;
  for (int s = 0; s < sides; ++s) {
    if (sides_[s].type == BoundaryType::Wall && decomposition_.touches(Side(s))) {
      applyWall(lattice, Side(s));
    }
  }
  for (int s = 0; s < sides; ++s) {
    const auto type = sides_[s].type;
    if ((type == BoundaryType::Pressure || type == BoundaryType::Velocity) &&
        decomposition_.touches(Side(s))) {
      applyZouHe(lattice, Side(s));
    }
  }
}

std::array<double, 3> Boundaries::inletVelocity(Side s, int alongGlobal, int acrossGlobal) const {
  const SideCondition& c = sides_[int(s)];
  if (c.profile == Profile::Uniform) return c.velocity;
  const std::array<int, 2> t = tangentialAxes(axisOf(s));
  // Walls of the adjoining sides sit half a node outside the first and last nodes.
  const double xi = (alongGlobal + 0.5) / decomposition_.globalSize(t[0]);
  double shape = 4.0 * xi * (1.0 - xi);
  if (decomposition_.dimension() == 3) {
    const double eta = (acrossGlobal + 0.5) / decomposition_.globalSize(t[1]);
    shape *= 4.0 * eta * (1.0 - eta);
  }
  return {c.velocity[0] * shape, c.velocity[1] * shape, c.velocity[2] * shape};
}

template <class L, class S>
void Boundaries::applyWall(BasicLattice<L, S>& lattice, Side s) const {
  const Face<L> face(s, lattice);
  const SideCondition& c = sides_[int(s)];
  for (int e = 0; e < face.entering.count; ++e) {
    const int i = face.entering.i[e];
    const int o = L::opposite[i];
    const double correction = 6.0 * L::w[i] * dot<L>(L::c[i], c.velocity);
    for (int b = 0; b < face.n[face.t[1]]; ++b) {
      for (int a = 0; a < face.n[face.t[0]]; ++a) {
        const auto d = face.node(lattice, a, b);
        lattice.incoming(i, d) = lattice.outgoing(o, d) + correction;
      }
    }
  }
}

template <class L, class S>
void Boundaries::applyZouHe(BasicLattice<L, S>& lattice, Side s) const {
  const Face<L> face(s, lattice);
  const SideCondition& c = sides_[int(s)];
  const Box& box = decomposition_.local();
  const bool pressure = c.type == BoundaryType::Pressure;
  const bool incompressible = equilibrium_ == EquilibriumModel::Incompressible;
  constexpr int tangents = L::D - 1;  // tangential axes carrying momentum (t[1] in 3D only)
  for (int b = 0; b < face.n[face.t[1]]; ++b) {
    for (int a = 0; a < face.n[face.t[0]]; ++a) {
      const auto k = face.node(lattice, a, b);
      double f[L::Q];
      for (int i = 0; i < L::Q; ++i) f[i] = lattice.incoming(i, k);
      double s0 = 0.0, sOut = 0.0;
      for (int j = 0; j < face.inFace.count; ++j) s0 += f[face.inFace.i[j]];
      for (int j = 0; j < face.leaving.count; ++j) sOut += f[face.leaving.i[j]];
      double rho, un;
      std::array<double, 3> u{0.0, 0.0, 0.0};
      // rho = S_0 + 2 S_out + j_n with the momentum j = rho u (compressible) or rho0 u.
      if (pressure) {
        rho = c.density;
        un = incompressible ? rho - (s0 + 2.0 * sOut) : 1.0 - (s0 + 2.0 * sOut) / rho;
      } else {
        u = inletVelocity(s, a + box.start(face.t[0]), b + box.start(face.t[1]));
        un = dot<L>(u, face.normal);
        rho = incompressible ? s0 + 2.0 * sOut + un : (s0 + 2.0 * sOut) / (1.0 - un);
      }
      // The density of the momentum j = rho_j u.
      const double rhoJ = incompressible ? 1.0 : rho;
      // Per tangential axis: (j_t - S_t) / 2, S_t summed from its first term on.
      double tangential[2] = {0.0, 0.0};
      for (int m = 0; m < tangents; ++m) {
        const Directions<L>& along = face.alongT[m];
        const int axis = face.t[m];
        double st = 0.0;
        for (int j = 0; j < along.count; ++j) {
          const int d = along.i[j];
          const double term = L::c[d][axis] > 0 ? f[d] : -f[d];
          st = j == 0 ? term : st + term;
        }
        tangential[m] = 0.5 * (rhoJ * (pressure ? 0.0 : u[axis]) - st);
      }
      for (int e = 0; e < face.entering.count; ++e) {
        const int i = face.entering.i[e];
        double value = f[L::opposite[i]] + 6.0 * L::w[i] * rhoJ * un;
        for (int m = 0; m < tangents; ++m) {
          const int ct = L::c[i][face.t[m]];
          if (ct != 0) value += ct * tangential[m];
        }
        lattice.incoming(i, k) = value;
      }
    }
  }
}

template void Boundaries::apply(BasicLattice<D2Q9, double>&) const;
template void Boundaries::apply(BasicLattice<D3Q19, double>&) const;
template void Boundaries::apply(BasicLattice<D2Q9, float>&) const;
template void Boundaries::apply(BasicLattice<D3Q19, float>&) const;

}  // namespace lbdem::lbm
