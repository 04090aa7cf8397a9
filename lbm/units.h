#pragma once
// Conversion between the SI units users type and read and the lattice units the solver uses.
// Built from the lattice spacing dx, the fluid density rho and two of (nu, dt, tau); the third
// follows from nu = c_s^2 (tau - 1/2) dx^2 / dt. The 2D model is per unit depth: forces are
// N/m, torques N (N m per m of depth), fluxes m^2/s.

#include <optional>
#include <stdexcept>
#include <string>

namespace lbdem::lbm {

struct UnitsInput {
  double dx = 0.0;            // lattice spacing [m]
  double rho = 0.0;           // fluid density [kg/m^3]
  std::optional<double> nu;   // kinematic viscosity [m^2/s]
  std::optional<double> dt;   // time step [s]
  std::optional<double> tau;  // BGK relaxation time (symmetric relaxation time for TRT) [-]
};

// Raised when the inputs cannot define a consistent set of units; what() says which values and why.
class UnitsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Units {
 public:
  // Derives the missing one of nu, dt, tau; refuses tau <= 1/2, non-positive values, fewer than
  // two of (nu, dt, tau), and all three given inconsistently (relative mismatch above 1e-6).
  static Units fromInput(const UnitsInput& in);

  double dx() const { return dx_; }
  double dt() const { return dt_; }
  double rho() const { return rho_; }
  double nu() const { return nu_; }
  double tau() const { return tau_; }
  double nuLattice() const;  // c_s^2 (tau - 1/2)

  // Which of nu, dt, tau was derived (the other two were given): "nu", "dt" or "tau".
  const std::string& derived() const { return derived_; }

  double latticeSpeed() const { return dx_ / dt_; }  // C = dx / dt [m/s]

  double lengthToLattice(double metres) const { return metres / dx_; }
  double timeToSteps(double seconds) const { return seconds / dt_; }
  double velocityToLattice(double ms) const { return ms * dt_ / dx_; }
  double velocityToSI(double lu) const { return lu * dx_ / dt_; }
  double accelerationToLattice(double ms2) const { return ms2 * dt_ * dt_ / dx_; }
  // Gauge pressure p = c_s^2 (rho_lu - 1) rho C^2 [Pa], relative to the reference density.
  double pressureToSI(double rhoLattice) const;
  double pressureToLatticeDensity(double pascal) const;
  double densityToSI(double rhoLattice) const { return rhoLattice * rho_; }
  // Per unit depth: force [N/m], torque [N], flux [m^2/s].
  double forcePerDepthToSI(double lu) const { return lu * rho_ * dx_ * dx_ * dx_ / (dt_ * dt_); }
  double torquePerDepthToSI(double lu) const { return forcePerDepthToSI(lu) * dx_; }
  double fluxPerDepthToSI(double lu) const { return lu * dx_ * dx_ / dt_; }
  // 3D: force [N], torque [N m], volume flux [m^3/s].
  double forceToSI(double lu) const { return forcePerDepthToSI(lu) * dx_; }
  double torqueToSI(double lu) const { return torquePerDepthToSI(lu) * dx_; }
  double fluxToSI(double lu) const { return fluxPerDepthToSI(lu) * dx_; }

  // Lattice Mach number u / c_s of a physical speed, and the Reynolds number U L / nu.
  double mach(double speedSI) const;
  double reynolds(double speedSI, double lengthSI) const { return speedSI * lengthSI / nu_; }

  // A multi-line human-readable description (printed at start-up); a lattice force is quoted
  // per unit depth for a 2D run and in newtons for a 3D one.
  std::string describe(int dimension = 2) const;
  // tau as describe() prints it: as given (the shortest text that reads back to the same
  // number), or to 6 digits when derived and not within 0.01 of 1/2.
  std::string tauText() const;
  // Below this tau - 1/2, validate() warns: BGK is unstable so close to 1/2 at any useful speed.
  static constexpr double kTauMargin = 0.01;

 private:
  double dx_ = 0, dt_ = 0, rho_ = 0, nu_ = 0, tau_ = 0;
  std::string derived_;
};

}  // namespace lbdem::lbm
