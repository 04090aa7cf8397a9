#include "irrigation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "bed_builder.h"
#include "block_slabs.h"
#include "d2q9.h"
#include "flow_statistics.h"
#include "health_check.h"
#include "packing.h"

namespace lbdem::coupling {

namespace {

// The bed as the fluid sees it (disks or spheres of R_h r), for Kozeny-Carman: its porosity and
// diameter [m]. 2D: bedPorosity's, and the specific-surface diameter 4 A / P of the disks
// (2 sum r^2 / sum r); 3D: 1 - sum V / (A band) over the band the spheres span along the flow's
// axis in the irrigated section A, and the mean diameter (bedShape's, as the speed estimate).
struct PorousBed {
  double porosity, diameter;
};
PorousBed porousBed(const CaseConfig& c, const std::vector<Particle>& bed, int axis) {
  if (c.domain.threeD()) {
    const BedShape shape = bedShape(c, bed);
    const double band = shape.high[std::size_t(axis)] - shape.low[std::size_t(axis)];
    return {1.0 - shape.solid / (irrigatedSection(c) * band), 2.0 * shape.meanRadius};
  }
  const double rh = c.particles.hydraulicRadiusRatio;
  double area = 0.0, perimeter = 0.0;
  for (const Particle& q : bed) {
    area += (rh * q.radius) * (rh * q.radius);
    perimeter += rh * q.radius;
  }
  return {bedPorosity(bed, rh, c.domain.width, c.domain.height), 2.0 * area / perimeter};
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
  lbm::SideCondition in;
  in.type = controlled_ ? lbm::BoundaryType::Pressure : lbm::BoundaryType::Velocity;
  const double u = c.units.velocityToLattice(c.irrigation.velocity);
  if (!controlled_) {
    const std::array<int, 3> normal = lbm::inwardNormal(inlet_);
    in.velocity = {u * normal[0], u * normal[1], u * normal[2]};
    return in;
  }
  const double dx = c.domain.dx, nu = c.units.nuLattice();
  const int axis = lbm::axisOf(inlet_);
  const double extent[3] = {c.domain.width, c.domain.height, c.domain.depth};
  // Without a bed: Hagen-Poiseuille in the column's wall (G = 8 nu U / R^2), else plane
  // Poiseuille between the walls across the flow (the narrower pair in 3D).
  double across = std::numeric_limits<double>::infinity();
  for (int b = 0; b < c.domain.dimension; ++b) {
    if (b != axis) across = std::min(across, extent[b]);
  }
  const double width = across / dx;
  double gradient = 12.0 * nu * u / (width * width);
  if (c.domain.cylinderDiameter && axis == 2) {
    const double radius = 0.5 * *c.domain.cylinderDiameter / dx;
    gradient = 8.0 * nu * u / (radius * radius);
  }
  if (!bed.empty()) {
    // Kozeny-Carman: G = 180 nu U (1 - n)^2 / (n^3 d^2).
    const PorousBed b = porousBed(c, bed, axis);
    const double n = std::clamp(b.porosity, 0.05, 0.95), d = b.diameter / dx;
    gradient = 180.0 * nu * u * (1 - n) * (1 - n) / (n * n * n * d * d);
  }
  // A guess only: the control corrects it, within the densities the scheme takes.
  in.density = 1.0 + std::min(0.25, gradient * (extent[axis] / dx) / lbm::d2q9::cs2);
  return in;
}

void Irrigation::afterStep(long step, lbm::FluidSolver& solver) {
  if (!controlled_ || step % controlEvery_ != 0) return;
  // The outlet's layer only (collective: every rank calls, with an empty layer if it has none).
  solver.computeMoments(moments_, sideLayer(solver.decomposition(), outlet()));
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
