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
// Inward unit normal of each side, as (x, y, z).
constexpr std::array<std::array<int, 3>, lbm::kSides> inwardNormal = {
    {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};

// A 3D bed of spheres of radius factor rh r as the fluid sees it, in the section A over the
// band its spheres span along the flow's axis: porosity 1 - sum V / (A band), and the
// specific-surface diameter 6 V / S.
struct SphereBed {
  double porosity = 1.0, diameter = 0.0;
};
SphereBed sphereBed(const std::vector<Particle>& bed, double rh, int axis, double section) {
  double volume = 0.0, surface = 0.0;
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const Particle& q : bed) {
    const double r = rh * q.radius, at = axis == 0 ? q.x : axis == 1 ? q.y : q.z;
    volume += 4.0 / 3.0 * M_PI * r * r * r;
    surface += 4.0 * M_PI * r * r;
    low = std::min(low, at - r);
    high = std::max(high, at + r);
  }
  SphereBed b;
  if (bed.empty() || !(high > low)) return b;
  b.porosity = 1.0 - volume / (section * (high - low));
  b.diameter = 6.0 * volume / surface;
  return b;
}
}  // namespace

Irrigation::Irrigation(const CaseConfig& config) : config_(config) {
  const auto& ir = config.irrigation;
  if (!ir.rate) return;
  active_ = true;
  controlled_ = ir.inlet == IrrigationInlet::Pressure;
  inlet_ = ir.side;
  const double dx = config.domain.dx;
  // The section in nodes (a length in 2D, an area in 3D): the target's lattice flux is U times it.
  const double across = config.domain.threeD()
                            ? irrigatedSection(config) / (dx * dx)
                            : (int(inlet_) < 2 ? config.domain.height : config.domain.width) / dx;
  targetFlux_ = config.units.velocityToLattice(ir.velocity) * across;
  fluxError_ = controlled_ ? std::numeric_limits<double>::infinity() : 0.0;
  if (controlled_) {
    const int n[3] = {config.domain.nx, config.domain.ny, config.domain.nz};
    const double length = n[int(outlet()) / 2];
    controlEvery_ = ir.controlInterval
                        ? std::max(2L, long(std::lround(*ir.controlInterval / config.units.dt())))
                        : long(std::ceil(2.0 * length * std::sqrt(3.0)));
  }
}

double Irrigation::targetFluxSI() const {
  return config_.domain.threeD() ? config_.units.fluxToSI(targetFlux_)
                                 : config_.units.fluxPerDepthToSI(targetFlux_);
}

lbm::SideCondition Irrigation::startingInlet(const std::vector<Particle>& bed) const {
  const CaseConfig& c = config_;
  const int s = int(inlet_);
  lbm::SideCondition in;
  in.type = controlled_ ? lbm::BoundaryType::Pressure : lbm::BoundaryType::Velocity;
  const double u = c.units.velocityToLattice(c.irrigation.velocity);
  if (!controlled_) {
    in.velocity = {u * inwardNormal[s][0], u * inwardNormal[s][1], u * inwardNormal[s][2]};
    return in;
  }
  const double dx = c.domain.dx;
  if (c.domain.threeD()) {
    // Hagen-Poiseuille in the column's wall (G = 8 nu U / R^2), plane Poiseuille across the
    // box's narrower side without one; Kozeny-Carman for a bed of spheres.
    const int axis = s / 2;
    const double extent[3] = {c.domain.width, c.domain.height, c.domain.depth};
    const double along = extent[axis] / dx;
    const double narrow = std::min(extent[(axis + 1) % 3], extent[(axis + 2) % 3]) / dx;
    const double radius =
        c.domain.cylinderDiameter && axis == 2 ? 0.5 * *c.domain.cylinderDiameter / dx : 0.0;
    double gradient = radius > 0.0 ? 8.0 * c.units.nuLattice() * u / (radius * radius)
                                   : 12.0 * c.units.nuLattice() * u / (narrow * narrow);
    const SphereBed b = sphereBed(bed, c.particles.hydraulicRadiusRatio, axis, irrigatedSection(c));
    if (!bed.empty() && b.diameter > 0.0) {
      const double n = std::clamp(b.porosity, 0.05, 0.95), d = b.diameter / dx;
      gradient = 180.0 * c.units.nuLattice() * u * (1 - n) * (1 - n) / (n * n * n * d * d);
    }
    in.density = 1.0 + std::min(0.25, gradient * along / lbm::d2q9::cs2);
    return in;
  }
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
        "the irrigation's pressure inlet needs more than {:.4g} Pa to reach {:.4g} {}; the bed "
        "is too tight for this rate at this lattice (reduce irrigation.rate or fluid.dt)",
        config_.units.pressureToSI(1.5), targetFluxSI(),
        config_.domain.threeD() ? "m^3/s" : "m^2/s"));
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
