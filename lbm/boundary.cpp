#include "boundary.h"

namespace lbdem::lbm {

namespace {

// A side seen from inside the block: the axis it is normal to, its inward normal, its
// tangential axes (t0, and t1 in 3D) and the nodes of its first layer.
template <class L>
struct Face {
  int axis;
  int inward;            // +1 on a low side, -1 on a high one
  int t0, t1;            // tangential axes (t1 = -1 in 2D)
  std::array<int, 3> n;  // local block size
  std::array<int, 3> normal{0, 0, 0};

  Face(Side s, const BasicLattice<L>& l)
      : axis(axisOf(s)), inward(-endOf(s)), n{l.nx(), l.ny(), l.nz()} {
    normal[axis] = inward;
    t0 = axis == 0 ? 1 : 0;
    t1 = L::D == 3 ? (axis == 2 ? 1 : 2) : -1;
  }
  int normalDot(int i) const { return L::c[i][axis] * inward; }
  int alongCount() const { return n[t0]; }
  int acrossCount() const { return t1 < 0 ? 1 : n[t1]; }
  // The first-layer node at positions (a, b) along t0 and t1.
  std::ptrdiff_t node(const BasicLattice<L>& l, int a, int b) const {
    std::array<int, 3> p{0, 0, 0};
    p[axis] = inward > 0 ? 0 : n[axis] - 1;
    p[t0] = a;
    if (t1 >= 0) p[t1] = b;
    return l.index(p[0], p[1], p[2]);
  }
};

int boxStart(const Box& b, int axis) { return axis == 0 ? b.x0 : axis == 1 ? b.y0 : b.z0; }
int globalSize(const Decomposition& d, int axis) {
  return axis == 0 ? d.globalNx() : axis == 1 ? d.globalNy() : d.globalNz();
}

}  // namespace

Boundaries::Boundaries(const Decomposition& decomposition, const SideConditions& sides)
    : decomposition_(decomposition), sides_(sides) {}

template <class L>
void Boundaries::apply(BasicLattice<L>& lattice) const {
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
  const int axis = axisOf(s);
  const int t0 = axis == 0 ? 1 : 0, t1 = axis == 2 ? 1 : 2;
  // Walls of the adjoining sides sit half a node outside the first and last nodes.
  const double xi = (alongGlobal + 0.5) / globalSize(decomposition_, t0);
  double shape = 4.0 * xi * (1.0 - xi);
  if (decomposition_.dimension() == 3) {
    const double eta = (acrossGlobal + 0.5) / globalSize(decomposition_, t1);
    shape *= 4.0 * eta * (1.0 - eta);
  }
  return {c.velocity[0] * shape, c.velocity[1] * shape, c.velocity[2] * shape};
}

template <class L>
void Boundaries::applyWall(BasicLattice<L>& lattice, Side s) const {
  const Face<L> face(s, lattice);
  const SideCondition& c = sides_[int(s)];
  for (int i = 1; i < L::Q; ++i) {
    if (face.normalDot(i) != 1) continue;
    const int o = L::opposite[i];
    const double correction = 6.0 * L::w[i] * dot<L>(L::c[i], c.velocity);
    for (int b = 0; b < face.acrossCount(); ++b) {
      for (int a = 0; a < face.alongCount(); ++a) {
        const auto d = face.node(lattice, a, b);
        lattice.incoming(i, d) = lattice.outgoing(o, d) + correction;
      }
    }
  }
}

template <class L>
void Boundaries::applyZouHe(BasicLattice<L>& lattice, Side s) const {
  constexpr int Q = L::Q;
  const Face<L> face(s, lattice);
  const SideCondition& c = sides_[int(s)];
  const Box& box = decomposition_.local();
  const int alongOffset = boxStart(box, face.t0);
  const int acrossOffset = face.t1 < 0 ? 0 : boxStart(box, face.t1);
  const int tangents[2] = {face.t0, face.t1};
  const int tangentCount = L::D - 1;
  for (int b = 0; b < face.acrossCount(); ++b) {
    for (int a = 0; a < face.alongCount(); ++a) {
      const auto k = face.node(lattice, a, b);
      double f[Q];
      double s0 = 0.0, sOut = 0.0;
      for (int i = 0; i < Q; ++i) {
        f[i] = lattice.incoming(i, k);
        const int cn = face.normalDot(i);
        if (cn == 0) s0 += f[i];
        if (cn == -1) sOut += f[i];
      }
      double rho, un;
      std::array<double, 3> u{0.0, 0.0, 0.0};
      if (c.type == BoundaryType::Pressure) {
        rho = c.density;
        un = 1.0 - (s0 + 2.0 * sOut) / rho;
      } else {
        u = inletVelocity(s, a + alongOffset, b + acrossOffset);
        un = dot<L>(u, face.normal);
        rho = (s0 + 2.0 * sOut) / (1.0 - un);
      }
      // Per tangential axis: (rho u_t - S_t) / 2, S_t over the populations in the face.
      double tangential[2] = {0.0, 0.0};
      for (int t = 0; t < tangentCount; ++t) {
        const int axis = tangents[t];
        double st = 0.0;
        bool started = false;
        for (int j = 0; j < Q; ++j) {
          if (face.normalDot(j) != 0 || L::c[j][axis] == 0) continue;
          const double term = L::c[j][axis] > 0 ? f[j] : -f[j];
          st = started ? st + term : term;
          started = true;
        }
        const double ut = c.type == BoundaryType::Pressure ? 0.0 : u[axis];
        tangential[t] = 0.5 * (rho * ut - st);
      }
      for (int i = 1; i < Q; ++i) {
        if (face.normalDot(i) != 1) continue;
        double value = f[L::opposite[i]] + 6.0 * L::w[i] * rho * un;
        for (int t = 0; t < tangentCount; ++t) {
          const int ct = L::c[i][tangents[t]];
          if (ct != 0) value += ct * tangential[t];
        }
        lattice.incoming(i, k) = value;
      }
    }
  }
}

template void Boundaries::apply(BasicLattice<D2Q9>&) const;
template void Boundaries::apply(BasicLattice<D3Q19>&) const;

}  // namespace lbdem::lbm
