#include "boundary.h"

#include "d2q9.h"

namespace lbdem::lbm {

namespace {

// Geometry of a side seen from inside the block: inward normal n, tangent t, and where its
// halo layer and first node layer are.
struct SideFrame {
  int normalX, normalY;    // inward normal
  int tangentX, tangentY;  // tangent (along the side)
  int along;               // number of local nodes along the side
  // Local node at along-side position s on layer `depth` (0 = first node layer, -1 = halo).
  int x(int s, int depth) const;
  int y(int s, int depth) const;
  Side side;
  int lnx, lny;  // local block size
};

int SideFrame::x(int s, int depth) const {
  switch (side) {
    case Side::Left:
      return depth;
    case Side::Right:
      return lnx - 1 - depth;
    default:
      return s;
  }
}
int SideFrame::y(int s, int depth) const {
  switch (side) {
    case Side::Bottom:
      return depth;
    case Side::Top:
      return lny - 1 - depth;
    default:
      return s;
  }
}

SideFrame frameOf(Side s, const Lattice& l) {
  switch (s) {
    case Side::Left:
      return {1, 0, 0, 1, l.ny(), s, l.nx(), l.ny()};
    case Side::Right:
      return {-1, 0, 0, 1, l.ny(), s, l.nx(), l.ny()};
    case Side::Bottom:
      return {0, 1, 1, 0, l.nx(), s, l.nx(), l.ny()};
    case Side::Top:
      return {0, -1, 1, 0, l.nx(), s, l.nx(), l.ny()};
  }
  return {};
}

int normalDot(const SideFrame& fr, int i) {
  return d2q9::cx[i] * fr.normalX + d2q9::cy[i] * fr.normalY;
}
int tangentDot(const SideFrame& fr, int i) {
  return d2q9::cx[i] * fr.tangentX + d2q9::cy[i] * fr.tangentY;
}

}  // namespace

Boundaries::Boundaries(const Decomposition& decomposition, const SideConditions& sides)
    : decomposition_(decomposition), sides_(sides) {}

void Boundaries::apply(Lattice& lattice) const {
  for (Side s : allSides) {
    if (sides_[int(s)].type == BoundaryType::Wall && decomposition_.touches(s)) {
      applyWall(lattice, s);
    }
  }
  for (Side s : allSides) {
    const auto type = sides_[int(s)].type;
    if ((type == BoundaryType::Pressure || type == BoundaryType::Velocity) &&
        decomposition_.touches(s)) {
      applyZouHe(lattice, s);
    }
  }
}

std::array<double, 2> Boundaries::inletVelocity(Side s, int alongGlobal) const {
  const SideCondition& c = sides_[int(s)];
  if (c.profile == Profile::Uniform) return c.velocity;
  const bool vertical = s == Side::Left || s == Side::Right;
  const double n = vertical ? decomposition_.globalNy() : decomposition_.globalNx();
  // Walls of the adjoining sides sit half a node outside the first and last nodes.
  const double xi = (alongGlobal + 0.5) / n;
  const double shape = 4.0 * xi * (1.0 - xi);
  return {c.velocity[0] * shape, c.velocity[1] * shape};
}

void Boundaries::applyWall(Lattice& lattice, Side s) const {
  const SideFrame fr = frameOf(s, lattice);
  const SideCondition& c = sides_[int(s)];
  for (int i = 1; i < d2q9::Q; ++i) {
    if (normalDot(fr, i) != 1) continue;
    const int o = d2q9::opposite[i];
    const double correction =
        6.0 * d2q9::w[i] * (d2q9::cx[i] * c.velocity[0] + d2q9::cy[i] * c.velocity[1]);
    for (int a = 0; a < fr.along; ++a) {
      const auto d = lattice.index(fr.x(a, 0), fr.y(a, 0));
      lattice.incoming(i, d) = lattice.outgoing(o, d) + correction;
    }
  }
}

void Boundaries::applyZouHe(Lattice& lattice, Side s) const {
  using namespace d2q9;
  const SideFrame fr = frameOf(s, lattice);
  const SideCondition& c = sides_[int(s)];
  const Box& box = decomposition_.local();
  const bool vertical = s == Side::Left || s == Side::Right;
  const int alongOffset = vertical ? box.y0 : box.x0;
  int tPlus = 0, tMinus = 0;  // the rest-layer directions along +t and -t
  for (int i = 1; i < Q; ++i) {
    if (normalDot(fr, i) == 0 && tangentDot(fr, i) == 1) tPlus = i;
    if (normalDot(fr, i) == 0 && tangentDot(fr, i) == -1) tMinus = i;
  }
  for (int a = 0; a < fr.along; ++a) {
    const int x = fr.x(a, 0), y = fr.y(a, 0);
    const auto b = lattice.index(x, y);
    double f[Q];
    double s0 = 0.0, sOut = 0.0;
    for (int i = 0; i < Q; ++i) {
      f[i] = lattice.incoming(i, b);
      const int cn = normalDot(fr, i);
      if (cn == 0) s0 += f[i];
      if (cn == -1) sOut += f[i];
    }
    double rho, un, ut;
    if (c.type == BoundaryType::Pressure) {
      rho = c.density;
      un = 1.0 - (s0 + 2.0 * sOut) / rho;
      ut = 0.0;
    } else {
      const auto u = inletVelocity(s, a + alongOffset);
      un = u[0] * fr.normalX + u[1] * fr.normalY;
      ut = u[0] * fr.tangentX + u[1] * fr.tangentY;
      rho = (s0 + 2.0 * sOut) / (1.0 - un);
    }
    const double tangential = 0.5 * (rho * ut - (f[tPlus] - f[tMinus]));
    for (int i = 1; i < Q; ++i) {
      if (normalDot(fr, i) != 1) continue;
      const double value = f[opposite[i]] + 6.0 * w[i] * rho * un + tangentDot(fr, i) * tangential;
      lattice.incoming(i, b) = value;
    }
  }
}

}  // namespace lbdem::lbm
