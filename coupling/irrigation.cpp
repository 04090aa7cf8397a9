#include "irrigation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "d2q9.h"
#include "flow_statistics.h"
#include "health_check.h"
#include "packing.h"

namespace lbdem::coupling {

namespace {
// Inward unit normal of each side, as (x, y).
constexpr std::array<std::array<int, 2>, 4> inwardNormal = {{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
}  // namespace

Irrigation::Irrigation(const CaseConfig& config) : config_(config) {
  const auto& ir = config.irrigation;
  if (!ir.rate) return;
  active_ = true;
  controlled_ = ir.inlet == IrrigationInlet::Pressure;
  inlet_ = ir.side;
  const double across = int(inlet_) < 2 ? config.domain.height : config.domain.width;
  targetFlux_ = config.units.velocityToLattice(ir.velocity) * (across / config.domain.dx);
  fluxError_ = controlled_ ? std::numeric_limits<double>::infinity() : 0.0;
  if (controlled_) {
    const double length = int(outlet()) < 2 ? config.domain.nx : config.domain.ny;
    controlEvery_ = ir.controlInterval
                        ? std::max(2L, long(std::lround(*ir.controlInterval / config.units.dt())))
                        : long(std::ceil(2.0 * length * std::sqrt(3.0)));
  }
}

double Irrigation::targetFluxSI() const { return config_.units.fluxPerDepthToSI(targetFlux_); }

lbm::SideCondition Irrigation::startingInlet(const std::vector<Particle>& bed) const {
  const CaseConfig& c = config_;
  const int s = int(inlet_);
  lbm::SideCondition in;
  in.type = controlled_ ? lbm::BoundaryType::Pressure : lbm::BoundaryType::Velocity;
  const double u = c.units.velocityToLattice(c.irrigation.velocity);
  if (!controlled_) {
    in.velocity = {u * inwardNormal[s][0], u * inwardNormal[s][1]};
    return in;
  }
  const double dx = c.domain.dx;
  const double length = (s < 2 ? c.domain.width : c.domain.height) / dx;
  const double width = (s < 2 ? c.domain.height : c.domain.width) / dx;
  double gradient = 12.0 * c.units.nuLattice() * u / (width * width);
  if (!bed.empty()) {
    // Kozeny-Carman: G = 180 nu U (1 - n)^2 / (n^3 d^2).
    const double rh = c.particles.hydraulicRadiusRatio;
    const double n = std::clamp(bedPorosity(bed, rh, c.domain.width, c.domain.height), 0.05, 0.95);
    double area = 0.0, perimeter = 0.0;
    for (const Particle& q : bed) {
      area += (rh * q.radius) * (rh * q.radius);
      perimeter += rh * q.radius;
    }
    const double d = 2.0 * area / perimeter / dx;
    gradient = 180.0 * c.units.nuLattice() * u * (1 - n) * (1 - n) / (n * n * n * d * d);
  }
  // A guess only: the control corrects it, within the densities the scheme takes.
  in.density = 1.0 + std::min(0.25, gradient * length / lbm::d2q9::cs2);
  return in;
}

void Irrigation::afterStep(long step, lbm::FluidSolver& solver) {
  if (!controlled_ || step % controlEvery_ != 0) return;
  solver.computeMoments(moments_);
  const double flux = outwardLatticeFlux(solver.decomposition(), outlet(), moments_);
  const double ratio = flux / targetFlux_;
  fluxError_ = std::abs(ratio - 1.0);
  if (fluxError_ < 0.5 * config_.irrigation.tolerance) return;
  lbm::SideCondition in = solver.parameters().sides[int(inlet_)];
  const double gauge = in.density - 1.0;
  in.density = 1.0 + (ratio > 0.05 ? gauge * (1.0 + 0.7 * (1.0 / ratio - 1.0)) : 2.0 * gauge);
  if (!(in.density < 1.5)) {
    throw RunFailure(fmt::format(
        "the irrigation's pressure inlet needs more than {:.4g} Pa to reach {:.4g} m^2/s; the bed "
        "is too tight for this rate at this lattice (reduce irrigation.rate or fluid.dt)",
        config_.units.pressureToSI(1.5), targetFluxSI()));
  }
  solver.setSide(inlet_, in);
  ++pressureUpdates_;
}

void Irrigation::save(io::CheckpointContents& c) const {
  c.numbers["flux_error"] = fluxError_;
  c.numbers["pressure_updates"] = pressureUpdates_;
}

void Irrigation::restore(const io::CheckpointReader& reader) {
  fluxError_ = reader.number("flux_error");
  pressureUpdates_ = int(reader.number("pressure_updates"));
}

}  // namespace lbdem::coupling
