#include "units.h"

#include <fmt/format.h>

#include <cmath>

#include "d2q9.h"

namespace lbdem::lbm {

namespace {

void requirePositive(const char* key, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw UnitsError(fmt::format("{} = {} must be a positive number", key, v));
  }
}

void requireTau(double tau) {
  if (!(tau > 0.5) || !std::isfinite(tau)) {
    throw UnitsError(fmt::format(
        "fluid.tau = {} must be greater than 0.5 (tau = 1/2 is zero viscosity; below it the "
        "viscosity is negative and the scheme unstable)",
        tau));
  }
}

}  // namespace

double Units::nuLattice() const { return d2q9::cs2 * (tau_ - 0.5); }

Units Units::fromInput(const UnitsInput& in) {
  requirePositive("domain.dx", in.dx);
  requirePositive("fluid.rho", in.rho);
  const int given = int(in.nu.has_value()) + int(in.dt.has_value()) + int(in.tau.has_value());
  if (given < 2) {
    throw UnitsError(
        "two of fluid.nu, fluid.dt and fluid.tau are needed to define the time scale; the third "
        "follows from nu = (tau - 1/2) dx^2 / (3 dt)");
  }
  if (in.nu) requirePositive("fluid.nu", *in.nu);
  if (in.dt) requirePositive("fluid.dt", *in.dt);
  if (in.tau) requireTau(*in.tau);

  Units u;
  u.dx_ = in.dx;
  u.rho_ = in.rho;
  const double dx2 = in.dx * in.dx;
  auto nuFrom = [&](double dt, double tau) { return d2q9::cs2 * (tau - 0.5) * dx2 / dt; };
  auto dtFrom = [&](double nu, double tau) { return d2q9::cs2 * (tau - 0.5) * dx2 / nu; };
  auto tauFrom = [&](double nu, double dt) { return 0.5 + nu * dt / (d2q9::cs2 * dx2); };

  if (given == 3) {
    const double tauImplied = tauFrom(*in.nu, *in.dt);
    if (std::abs(tauImplied - *in.tau) > 1e-6 * *in.tau) {
      throw UnitsError(fmt::format(
          "fluid.nu = {:g} m^2/s, fluid.dt = {:g} s and fluid.tau = {:g} conflict at "
          "domain.dx = {:g} m (nu = (tau - 1/2) dx^2 / (3 dt)): nu and dt imply tau = {:.6g}; "
          "nu and tau imply dt = {:.6g} s; dt and tau imply nu = {:.6g} m^2/s. Give only two "
          "of them.",
          *in.nu, *in.dt, *in.tau, in.dx, tauImplied, dtFrom(*in.nu, *in.tau),
          nuFrom(*in.dt, *in.tau)));
    }
    u.nu_ = *in.nu;
    u.dt_ = *in.dt;
    u.tau_ = *in.tau;
    u.derived_ = "none";
  } else if (!in.tau) {
    u.nu_ = *in.nu;
    u.dt_ = *in.dt;
    u.tau_ = tauFrom(u.nu_, u.dt_);
    requireTau(u.tau_);
    u.derived_ = "tau";
  } else if (!in.dt) {
    u.nu_ = *in.nu;
    u.tau_ = *in.tau;
    u.dt_ = dtFrom(u.nu_, u.tau_);
    u.derived_ = "dt";
  } else {
    u.dt_ = *in.dt;
    u.tau_ = *in.tau;
    u.nu_ = nuFrom(u.dt_, u.tau_);
    u.derived_ = "nu";
  }
  // Values that are each positive but together leave no usable scale: the lattice speed
  // dx / dt and the pressure scale rho (dx / dt)^2 must be normal numbers. Named by the key
  // that sets the time scale: tau when given, else dt.
  const double c = u.latticeSpeed();
  if (!std::isnormal(u.dt_) || !std::isnormal(u.nu_) || !std::isnormal(c) ||
      !std::isnormal(d2q9::cs2 * u.rho_ * c * c) || !std::isfinite(u.tau_)) {
    const std::string key = in.tau ? "fluid.tau" : "fluid.dt";
    const double value = in.tau ? *in.tau : *in.dt;
    throw UnitsError(fmt::format(
        "{} = {} gives dt = {:.3g} s, nu = {:.3g} m^2/s and a lattice speed dx/dt = {:.3g} m/s "
        "at domain.dx = {:g} m: the conversion to lattice units under- or overflows; choose {} "
        "so that tau lies between 0.5 and a few (tau - 1/2 = 3 nu dt / dx^2)",
        key, value, u.dt_, u.nu_, c, in.dx, key));
  }
  return u;
}

double Units::pressureToSI(double rhoLattice) const {
  const double c = latticeSpeed();
  return d2q9::cs2 * (rhoLattice - 1.0) * rho_ * c * c;
}

double Units::pressureToLatticeDensity(double pascal) const {
  const double c = latticeSpeed();
  return 1.0 + pascal / (d2q9::cs2 * rho_ * c * c);
}

double Units::mach(double speedSI) const {
  return velocityToLattice(speedSI) / std::sqrt(d2q9::cs2);
}

std::string Units::tauText() const {
  // A given tau as typed (the shortest text that reads back to it); a derived one to 6 digits,
  // unless that would hide how close to 1/2 it is.
  if (derived_ != "tau" || tau_ - 0.5 < kTauMargin) return fmt::format("{}", tau_);
  return fmt::format("{:.6g}", tau_);
}

std::string Units::describe(int dimension) const {
  return fmt::format(
      "units: dx = {:.6g} m, dt = {:.6g} s, tau = {}, nu = {:.6g} m^2/s, rho = {:.6g} kg/m^3 "
      "({} derived)\n"
      "       lattice speed C = dx/dt = {:.6g} m/s, c_s = {:.6g} m/s, nu_lattice = {:.6g}\n"
      "       1 lattice velocity = {:.6g} m/s, 1 lattice force = {:.6g} {}, "
      "lattice density 1 + 1e-3 = {:.6g} Pa gauge",
      dx_, dt_, tauText(), nu_, rho_, derived_, latticeSpeed(),
      latticeSpeed() * std::sqrt(d2q9::cs2), nuLattice(), velocityToSI(1.0),
      dimension == 3 ? forceToSI(1.0) : forcePerDepthToSI(1.0),
      dimension == 3 ? "N" : "N/m per unit depth", pressureToSI(1.001));
}

}  // namespace lbdem::lbm
