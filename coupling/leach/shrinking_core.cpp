#include "shrinking_core.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace lbdem::leach {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Throws std::invalid_argument naming the parameter and its value unless value is finite and > 0.
void requirePositive(const char* who, const char* name, double value) {
  if (std::isfinite(value) && value > 0.0) return;
  std::ostringstream m;
  m << who << ": " << name << " must be positive and finite, got " << value;
  throw std::invalid_argument(m.str());
}

// e + e^2/2 - ln(1 + e) for e >= 0: the series for small e, where the direct form cancels.
double logRemainder(double e) {
  if (e >= 0.1) return e + 0.5 * e * e - std::log1p(e);
  // e^2 + sum_{n>=3} (-1)^n e^n / n; the first term left off is below 1e-16 of the sum.
  double sum = 0.0;
  double power = e * e * e;
  for (int n = 3; n <= 18; ++n) {
    sum += (n % 2 == 0 ? power : -power) / n;
    power *= e;
  }
  return e * e + sum;
}

}  // namespace

LeachingLaw::LeachingLaw(Geometry geometry, ParticleModel model, const MineralProperties& mineral)
    : geometry_(geometry), model_(model), mineral_(mineral) {
  requirePositive("LeachingLaw", "molarDensity", mineral.molarDensity);
  requirePositive("LeachingLaw", "stoichiometry", mineral.stoichiometry);
  requirePositive("LeachingLaw", "rateConstant", mineral.rateConstant);
  if (model == ParticleModel::ShrinkingCore)
    requirePositive("LeachingLaw", "shellDiffusivity", mineral.shellDiffusivity);
}

LeachingParticle LeachingLaw::fresh(double radius, double molarDensity) {
  requirePositive("LeachingLaw::fresh", "radius", radius);
  if (molarDensity != 0.0) requirePositive("LeachingLaw::fresh", "molarDensity", molarDensity);
  return {radius, radius, radius, molarDensity};
}

double LeachingLaw::conversion(const LeachingParticle& p) const {
  const double r0 = p.initialRadius;
  const double rc = p.coreRadius;
  // (R0^d - rc^d) / R0^d factored: relative accuracy at small X as well.
  if (geometry_ == Geometry::Sphere)
    return (r0 - rc) * (r0 * r0 + r0 * rc + rc * rc) / (r0 * r0 * r0);
  return (r0 - rc) * (r0 + rc) / (r0 * r0);
}

double LeachingLaw::mineralBetween(double rhoB, double rc0, double rc1) const {
  const double du = rc0 - rc1;
  if (geometry_ == Geometry::Sphere)
    return rhoB * (4.0 / 3.0) * kPi * du * (rc0 * rc0 + rc0 * rc1 + rc1 * rc1);
  return rhoB * kPi * du * (rc0 + rc1);
}

double LeachingLaw::mineralHeld(const LeachingParticle& p) const {
  return mineralBetween(molarDensityOf(p), p.coreRadius, 0.0);
}

double LeachingLaw::shellFactor(double r, double R) const {
  if (model_ == ParticleModel::ShrinkingParticle || r <= 0.0) return 0.0;
  const double s = (R - r) / R;  // R - r exact for r >= R/2
  if (geometry_ == Geometry::Sphere) return r * s;
  return -r * std::log1p(-s);  // r ln(R/r)
}

double LeachingLaw::shellIntegral(double rc0, double u, double R) const {
  if (model_ == ParticleModel::ShrinkingParticle || u <= 0.0) return 0.0;
  const double rc1 = std::max(rc0 - u, 0.0);
  if (geometry_ == Geometry::Sphere) {
    // (1/R) integral of r (R - r) over [rc1, rc0] = (u/R) [m (R - m) - h^2/3], m the midpoint and
    // h = u/2; both terms >= 0 and the second at most a third of the first.
    const double h = 0.5 * u;
    const double m = rc0 - h;
    const double rMinusM = (R - rc0) + h;
    return u * (m * rMinusM - h * h / 3.0) / R;
  }
  // integral of r ln(R/r) over [rc1, rc0] = (rc0^2 - rc1^2)/2 ln(R/rc0)
  //   + [(rc0^2 - rc1^2)/4 - rc1^2/2 ln(rc0/rc1)], the bracket rc1^2/2 (e + e^2/2 - ln(1 + e))
  // with e = u/rc1 (rc0^2/4 for rc1 = 0).
  const double lnOuter = -std::log1p(-(R - rc0) / R);
  const double squares = u * (rc0 + rc1);
  const double bracket = rc1 > 0.0 ? 0.5 * rc1 * rc1 * logRemainder(u / rc1) : 0.25 * rc0 * rc0;
  return 0.5 * squares * lnOuter + bracket;
}

double LeachingLaw::reducedTime(double rc0, double u, double R) const {
  double t = u / mineral_.rateConstant;
  if (model_ == ParticleModel::ShrinkingCore)
    t += shellIntegral(rc0, u, R) / mineral_.shellDiffusivity;
  return t;
}

double LeachingLaw::uptakeRate(const LeachingParticle& p, double cs) const {
  const double rc = p.coreRadius;
  if (!(cs > 0.0) || rc <= 0.0) return 0.0;
  const double area = geometry_ == Geometry::Sphere ? 4.0 * kPi * rc * rc : 2.0 * kPi * rc;
  double resistance = 1.0 / mineral_.rateConstant;
  if (model_ == ParticleModel::ShrinkingCore)
    resistance += shellFactor(rc, p.radius) / mineral_.shellDiffusivity;
  return area * cs / resistance;
}

LeachStep LeachingLaw::advance(LeachingParticle& p, double cs, double dt) const {
  if (!(std::isfinite(dt) && dt >= 0.0)) {
    std::ostringstream m;
    m << "LeachingLaw::advance: dt must be non-negative and finite, got " << dt;
    throw std::invalid_argument(m.str());
  }
  const double rc0 = p.coreRadius;
  if (!(cs > 0.0) || dt == 0.0 || rc0 <= 0.0) return {};
  const double R = p.radius;
  // The core shrinks by u in [0, rc0] with F(u) = reducedTime(u) - target = 0, F increasing.
  const double target = cs * dt / (mineral_.stoichiometry * molarDensityOf(p));
  double u = 0.0;
  if (model_ == ParticleModel::ShrinkingParticle) {
    u = std::min(rc0, mineral_.rateConstant * target);
  } else if (reducedTime(rc0, rc0, R) <= target) {
    u = rc0;  // the core is used up within dt
  } else {
    const auto slope = [&](double v) {
      return 1.0 / mineral_.rateConstant + shellFactor(rc0 - v, R) / mineral_.shellDiffusivity;
    };
    double lo = 0.0;
    double hi = rc0;
    u = std::min(target / slope(0.0), 0.5 * rc0);
    for (int iteration = 0; iteration < 200; ++iteration) {
      const double f = reducedTime(rc0, u, R) - target;
      if (f == 0.0) break;
      (f > 0.0 ? hi : lo) = u;
      double next = u - f / slope(u);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool converged = std::abs(next - u) <= 1e-15 * next || hi - lo <= 1e-15 * hi;
      u = next;
      if (converged) break;
    }
  }
  return shrinkCore(p, std::max(rc0 - u, 0.0));
}

LeachStep LeachingLaw::shrinkCore(LeachingParticle& p, double rc1) const {
  const double rc0 = p.coreRadius;
  p.coreRadius = rc1;
  if (model_ == ParticleModel::ShrinkingParticle) p.radius = rc1;
  LeachStep step;
  step.mineralDissolved = mineralBetween(molarDensityOf(p), rc0, rc1);
  step.reagentConsumed = mineral_.stoichiometry * step.mineralDissolved;
  return step;
}

LeachStep LeachingLaw::dissolve(LeachingParticle& p, double mineral) const {
  if (!(mineral >= 0.0) || !std::isfinite(mineral)) {
    std::ostringstream m;
    m << "LeachingLaw::dissolve: the mineral must be non-negative and finite, got " << mineral;
    throw std::invalid_argument(m.str());
  }
  const double rc0 = p.coreRadius, held = mineralHeld(p);
  double rc1 = 0.0;
  if (mineral < held) {
    // The core that holds what is left: rhoB (4/3) pi rc^3 (sphere), rhoB pi rc^2 (cylinder).
    const double left = (held - mineral) / molarDensityOf(p);
    rc1 =
        geometry_ == Geometry::Sphere ? std::cbrt(left * 3.0 / (4.0 * kPi)) : std::sqrt(left / kPi);
    rc1 = std::min(rc1, rc0);
  }
  return shrinkCore(p, rc1);
}

double LeachingLaw::timeToConvert(const LeachingParticle& p, double cs, double dX) const {
  if (!(dX >= 0.0)) {
    std::ostringstream m;
    m << "LeachingLaw::timeToConvert: dX must be non-negative, got " << dX;
    throw std::invalid_argument(m.str());
  }
  if (!(cs > 0.0)) return std::numeric_limits<double>::infinity();
  const double rc0 = p.coreRadius;
  if (rc0 <= 0.0 || dX == 0.0) return 0.0;
  // rc1^d = rc0^d - R0^d dX: rc1 = rc0 (1 - q)^(1/d), q = dX (R0/rc0)^d.
  const double d = geometry_ == Geometry::Sphere ? 3.0 : 2.0;
  const double q = dX * std::pow(p.initialRadius / rc0, d);
  const double u = q >= 1.0 ? rc0 : -rc0 * std::expm1(std::log1p(-q) / d);
  return reducedTime(rc0, u, p.radius) * mineral_.stoichiometry * molarDensityOf(p) / cs;
}

}  // namespace lbdem::leach
