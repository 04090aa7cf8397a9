// validate(): every check of a case that involves more than one key, and the values derived
// from several keys (node counts, units, the irrigation's inflow, DEM sub-steps). Each refusal
// names the key a user can change.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "case_config.h"
#include "case_validate_detail.h"

namespace lbdem::coupling {

namespace {

using lbm::BoundaryType;

using detail::refuseSideAcrossCylinder;
using detail::refuseZSideIn2D;
using detail::sideKey;
using detail::validateBed;
using detail::validateLeach;
using detail::validateSidesAcrossCylinder;
using detail::validateTracer;

// Nodes along one length: a whole number (at least 3) of dx.
int nodesAlong(const CaseConfig& c, const char* key, double length) {
  const double n = length / c.domain.dx;
  const double r = std::round(n);
  if (std::abs(n - r) > 1e-6 * std::max(1.0, r) || r < 3) {
    throw InputError(c.sourceFile, fmt::format("domain.{}", key),
                     fmt::format("{} m is not a whole number (at least 3) of domain.dx = {} m "
                                 "({:.6g} nodes)",
                                 length, c.domain.dx, n));
  }
  if (r > 1e8) {
    throw InputError(c.sourceFile, fmt::format("domain.{}", key),
                     fmt::format("{} m gives {:.3g} nodes, more than lbdem handles", length, r));
  }
  return int(r);
}

// The length of a vector of the case (2 or 3 components; z = 0 in 2D).
double norm(const std::array<double, 3>& v) {
  return v[2] == 0.0 ? std::hypot(v[0], v[1]) : std::hypot(v[0], v[1], v[2]);
}

void validateDomain(CaseConfig& c) {
  c.domain.nx = nodesAlong(c, "width", c.domain.width);
  c.domain.ny = nodesAlong(c, "height", c.domain.height);
  c.domain.nz = c.domain.threeD() ? nodesAlong(c, "depth", c.domain.depth) : 1;
  if (double(c.domain.nx) * c.domain.ny * c.domain.nz > 2e9) {
    throw InputError(c.sourceFile, "domain.width",
                     fmt::format("{} nodes: the lattice exceeds 2e9 nodes", c.domain.sizeText()));
  }
  if (const auto& diameter = c.domain.cylinderDiameter) {
    // A wall of at least 4 nodes across (a pipe of fewer carries no flow worth the name), inside
    // the box's section.
    const double across = std::min(c.domain.width, c.domain.height);
    if (*diameter > across * (1.0 + 1e-12)) {
      throw InputError(
          c.sourceFile, "domain.cylinder_diameter",
          fmt::format("{} m is wider than the box's section ({} m across)", *diameter, across));
    }
    if (*diameter < 4.0 * c.domain.dx) {
      throw InputError(
          c.sourceFile, "domain.cylinder_diameter",
          fmt::format("{} m is under 4 nodes of dx = {} m across", *diameter, c.domain.dx));
    }
  }
  try {
    c.units =
        lbm::Units::fromInput({c.domain.dx, c.fluid.rho, c.fluid.nu, c.fluid.dt, c.fluid.tau});
  } catch (const lbm::UnitsError& e) {
    throw InputError(c.sourceFile, "", e.what());
  }
  const double margin = c.units.tau() - 0.5;
  if (margin < lbm::Units::kTauMargin) {
    c.warnings.push_back(fmt::format(
        "{}: fluid.tau = {}{} is within {} of 1/2 (tau - 1/2 = {:.3g}, dt = {:.3g} s): BGK is "
        "unstable so close to 1/2 at any useful lattice speed; keep tau >= {} (a larger fluid.dt "
        "or a smaller domain.dx)",
        c.sourceFile, c.units.tauText(), c.fluid.tau ? "" : " (derived from nu and dt)",
        lbm::Units::kTauMargin, margin, c.units.dt(), 0.5 + lbm::Units::kTauMargin));
  }
}

// What works but is unlikely to be meant: an output interval shorter than a time step, a step
// cap the end time never reaches, or one that stops the run before the end time.
void validateSchedule(CaseConfig& c) {
  const double dt = c.units.dt();
  if (c.output.interval && *c.output.interval < dt) {
    c.warnings.push_back(fmt::format(
        "{}: output.interval = {} s is shorter than the time step dt = {:.6g} s: the fields are "
        "written every step",
        c.sourceFile, *c.output.interval, dt));
  }
  if (!c.run.endTime) return;
  const double steps = std::ceil(*c.run.endTime / dt - 1e-9);
  if (c.run.maxStepsGiven && double(c.run.maxSteps) > steps) {
    c.warnings.push_back(fmt::format(
        "{}: run.max_steps = {} is more than the {:.0f} steps of run.end_time = {} s (dt = "
        "{:.6g} s): the run ends at the end time, max_steps has no effect",
        c.sourceFile, c.run.maxSteps, steps, *c.run.endTime, dt));
  } else if (double(c.run.maxSteps) < steps) {
    c.warnings.push_back(fmt::format(
        "{}: run.end_time = {} s is {:.0f} steps of dt = {:.6g} s, more than run.max_steps = {}: "
        "the run stops at t = {:.6g} s",
        c.sourceFile, *c.run.endTime, steps, dt, c.run.maxSteps, double(c.run.maxSteps) * dt));
  }
}

// run.coarse_levels: refused where the case asks for a coarse start it cannot have; chosen
// where the case leaves it out (the seepage runs users run most start from a coarse lattice).
void validateCoarseStart(CaseConfig& c) {
  if (!c.run.coarseLevels) {
    int levels = 0;
    if (c.irrigation.rate) {
      while (levels < kAutomaticCoarseLevels && coarseStartObstacle(c, levels + 1).empty())
        ++levels;
    }
    c.run.coarseLevels = levels;
    return;
  }
  const int levels = *c.run.coarseLevels;
  if (levels == 0) return;
  const std::string why = coarseStartObstacle(c, levels);
  if (!why.empty()) {
    throw InputError(c.sourceFile, "run.coarse_levels",
                     fmt::format("{}: no coarse start here: {} (set it to 0)", levels, why));
  }
}

void validatePeriodicPairs(const CaseConfig& c) {
  for (int axis = 0; axis < c.domain.dimension; ++axis) {
    const lbm::Side lowSide = lbm::Side(2 * axis), highSide = lbm::Side(2 * axis + 1);
    const bool low = c.sides[2 * axis].type == BoundaryType::Periodic;
    const bool high = c.sides[2 * axis + 1].type == BoundaryType::Periodic;
    if (low != high) {
      const lbm::Side periodic = low ? lowSide : highSide, other = low ? highSide : lowSide;
      throw InputError(c.sourceFile, sideKey(other, "type"),
                       fmt::format("boundary.{} is periodic, so boundary.{} must be periodic too",
                                   lbm::sideName(periodic), lbm::sideName(other)));
    }
  }
}

// The 2D model's choices a 3D case refuses.
void validateThreeD(const CaseConfig& c) {
  if (!c.domain.threeD()) return;
  if (c.packing.source == PackingSource::Image && c.packing.method != ImageMethod::Distance) {
    throw InputError(c.sourceFile, "packing.method",
                     fmt::format("\"{}\" finds circles in a 2D section; the spheres of a 3D "
                                 "image stack are found on its distance map (\"distance\")",
                                 choiceName(c.packing.method)));
  }
  if (c.irrigation.rate && c.irrigation.mapping == IrrigationMapping::Slab) {
    throw InputError(c.sourceFile, "irrigation.mapping",
                     "\"slab\" is the 2D model's (a slab standing for the column): a 3D case's "
                     "irrigation is the flux through its own section (remove the key)");
  }
  if (c.irrigation.rate && c.irrigation.inlet == IrrigationInlet::Velocity) {
    throw InputError(c.sourceFile, "irrigation.inlet",
                     "\"velocity\": a 3D case is irrigated through the pressure inlet for now (a "
                     "uniform velocity face would also push water into the solid outside the "
                     "column's wall)");
  }
}

// The irrigation rate Q [mL/s] as the section's inflow. 2D: the superficial velocity over the
// column's circular cross-section, U = Q / (pi D^2 / 4), or over the slab the 2D model stands
// for, U = Q / (width depth). 3D: over the case's own section normal to the inflow, the
// cylinder's (domain.cylinder_diameter, which is then the column's diameter) or the box's face.
// The inlet and the outlet (the opposite side, p = 0) are set.
void validateIrrigation(CaseConfig& c) {
  auto& ir = c.irrigation;
  // In 3D the cylinder is the column: its diameter is the column's (also in the case as printed,
  // which then reads back the same), and an irrigated case may give no other.
  if (const auto& wall = c.domain.cylinderDiameter; wall && c.domain.threeD()) {
    if (ir.rate && ir.columnDiameterGiven && std::abs(ir.columnDiameter - *wall) > 1e-9 * *wall) {
      throw InputError(c.sourceFile, "irrigation.column_diameter",
                       fmt::format("{} m disagrees with domain.cylinder_diameter = {} m, the "
                                   "column's wall the 3D case is irrigated through (U = Q / (pi "
                                   "D^2 / 4) over its section): remove the key, or give the same "
                                   "diameter",
                                   ir.columnDiameter, *wall));
    }
    ir.columnDiameter = *wall;
  }
  if (!ir.rate) return;
  refuseZSideIn2D(c, "irrigation.side", ir.side);
  refuseSideAcrossCylinder(c, "irrigation.side", ir.side);
  const lbm::Side in = ir.side, out = lbm::Side(int(in) ^ 1);
  const double q = *ir.rate * 1e-6;  // m^3/s
  const double across = int(in) < 2 ? c.domain.height : c.domain.width;
  if (c.domain.threeD()) {
    ir.velocity = q / irrigatedSection(c);
  } else {
    ir.velocity = ir.mapping == IrrigationMapping::Superficial
                      ? q / (M_PI * ir.columnDiameter * ir.columnDiameter / 4.0)
                      : q / (across * c.domain.depth);
  }
  const double lu = c.units.velocityToLattice(ir.velocity);
  if (!(lu <= 0.3)) {
    throw InputError(c.sourceFile, "irrigation.rate",
                     fmt::format("{} mL/s is a mean inflow of {:.3g} m/s ({} mapping), {:.3g} in "
                                 "lattice units, above the 0.3 the scheme tolerates; lower the "
                                 "rate, or reduce fluid.dt (or tau) or domain.dx",
                                 *ir.rate, ir.velocity, choiceName(ir.mapping), lu));
  }
  for (lbm::Side s : {in, out}) {
    if (c.sides[int(s)].type == BoundaryType::Periodic) {
      throw InputError(
          c.sourceFile, "irrigation.side",
          fmt::format("the {} side is periodic; irrigation needs an inlet and an outlet",
                      lbm::sideName(s)));
    }
  }
  c.sides[int(in)] = {
      ir.inlet == IrrigationInlet::Velocity ? BoundaryType::Velocity : BoundaryType::Pressure,
      {0.0, 0.0},
      0.0,
      lbm::Profile::Uniform};
  c.sides[int(out)] = {BoundaryType::Pressure, {0.0, 0.0}, 0.0, lbm::Profile::Uniform};
}

// Lattice speeds: refused above 0.3, warned about above 0.1 (compressibility errors of order
// Ma^2); a pressure side's lattice density near 1.
void validateSpeeds(CaseConfig& c) {
  const lbm::Units& u = c.units;
  auto checkSpeed = [&](const std::string& key, const std::array<double, 3>& v) {
    const double lu = u.velocityToLattice(norm(v));
    if (lu > 0.3) {
      throw InputError(c.sourceFile, key,
                       fmt::format("{} m/s is {:.3g} in lattice units, above the 0.3 the "
                                   "scheme tolerates; reduce fluid.dt (or tau) or domain.dx",
                                   vectorText(c.domain.dimension, v), lu));
    }
    if (lu > 0.1) {
      c.warnings.push_back(
          fmt::format("{}: {} = {} m/s is {:.3g} in lattice units (above "
                      "0.1: compressibility errors of order Ma^2 = {:.2g})",
                      c.sourceFile, key, vectorText(c.domain.dimension, v), lu, lu * lu * 3.0));
    }
  };
  checkSpeed("fluid.initial_velocity", c.fluid.initialVelocity);
  for (int index = 0; index < 2 * c.domain.dimension; ++index) {
    const lbm::Side s = lbm::Side(index);
    const SideConfig& side = c.sides[int(s)];
    if (side.type == BoundaryType::Wall || side.type == BoundaryType::Velocity) {
      checkSpeed(sideKey(s, "velocity"), side.velocity);
    }
    const double density = u.pressureToLatticeDensity(side.pressure);
    if (side.type == BoundaryType::Pressure && !(density > 0.1 && density < 1.9)) {
      throw InputError(c.sourceFile, sideKey(s, "pressure"),
                       fmt::format("{} Pa is a lattice density of {:.4g}; the weakly compressible "
                                   "scheme needs it close to 1 (pressure differences well below "
                                   "rho c_s^2 = {:.4g} Pa)",
                                   side.pressure, density, u.pressureToSI(2.0)));
    }
  }
  // With a bed, the estimate needs the bed (checkCase and the run give it).
  if (!c.hasParticles()) {
    const double speed = speedEstimate(c);
    const std::string w = speedWarning(c, speed);
    if (!w.empty()) c.warnings.push_back(w);
    for (std::string& p : precisionWarnings(c, speed, densityDeviation(c)))
      c.warnings.push_back(std::move(p));
  }
}

}  // namespace

std::string CaseConfig::Domain::sizeText() const {
  return threeD() ? fmt::format("{} x {} x {}", nx, ny, nz) : fmt::format("{} x {}", nx, ny);
}

std::string vectorText(int dimension, const std::array<double, 3>& v) {
  return dimension == 3 ? fmt::format("[{}, {}, {}]", v[0], v[1], v[2])
                        : fmt::format("[{}, {}]", v[0], v[1]);
}

void validate(CaseConfig& c) {
  c.warnings.clear();
  validateDomain(c);
  validatePeriodicPairs(c);
  validateThreeD(c);
  validateBed(c);
  validateIrrigation(c);
  validateSidesAcrossCylinder(c);
  validateTracer(c);
  validateLeach(c);
  validateSpeeds(c);
  validateSchedule(c);
  validateCoarseStart(c);
}

std::string coarseStartObstacle(const CaseConfig& c, int levels) {
  if (c.run.steadyTolerance <= 0.0) {
    return "the run has no steady state to reach (run.steady_tolerance = 0)";
  }
  if (!c.dem.deck.empty()) return "the particles move with the DEM (dem.deck)";
  if (c.hasParticles() && c.particles.motion != ParticleMotion::Fixed) {
    return "the particles move (particles.motion)";
  }
  const int factor = 1 << levels;
  const char* keys[3] = {"width", "height", "depth"};
  const int n[3] = {c.domain.nx, c.domain.ny, c.domain.nz};
  for (int axis = 0; axis < c.domain.dimension; ++axis) {
    if (n[axis] % factor != 0) {
      return fmt::format("domain.{} is {} nodes, not a multiple of {}", keys[axis], n[axis],
                         factor);
    }
    if (n[axis] / factor < 8) {
      return fmt::format("domain.{} would be {} nodes on the coarsest lattice (at least 8)",
                         keys[axis], n[axis] / factor);
    }
  }
  return {};
}

std::string speedWarning(const CaseConfig& c, double speed) {
  const double lu = c.units.velocityToLattice(speed);
  if (!(lu > 0.1)) return {};
  return fmt::format(
      "{}: the estimated flow speed {:.3g} m/s is {:.3g} in lattice units (above 0.1)",
      c.sourceFile, speed, lu);
}

double speedEstimate(const CaseConfig& c, const BedShape* bed) {
  double u = norm(c.fluid.initialVelocity);
  for (const auto& side : c.sides) u = std::max(u, norm(side.velocity));
  const double mu = c.units.rho() * c.units.nu();
  if (c.hasParticles()) {
    // The superficial velocity; pores run faster, by 1 / n and the peak factor where the bed
    // is known.
    if (!bed || !(bed->meanRadius > 0.0)) return std::max(u, c.irrigation.velocity);
    const double d = 2.0 * bed->meanRadius;
    const int dims = c.domain.dimension;
    const double extent[3] = {c.domain.width, c.domain.height, c.domain.depth};
    for (int axis = 0; axis < dims; ++axis) {
      const double length = extent[axis];
      // The cross-section normal to the axis (a length in 2D, per unit depth), and its smallest
      // width (for the channel estimate).
      double across = 1.0, narrow = std::numeric_limits<double>::infinity();
      for (int b = 0; b < dims; ++b) {
        if (b == axis) continue;
        across *= extent[b];
        narrow = std::min(narrow, extent[b]);
      }
      const double band =
          std::clamp(bed->high[axis] - bed->low[axis], c.domain.dx, length);  // the bed's length
      const double n = 1.0 - bed->solid / (band * across);
      if (!(n > 0.0 && n < 1.0)) continue;
      // The pressure drop falls across the bed (the clear fluid around it resists far less).
      const double dp = std::abs(c.sides[2 * axis].pressure - c.sides[2 * axis + 1].pressure);
      double superficial = dp / band * n * n * n * d * d / (180.0 * mu * (1.0 - n) * (1.0 - n));
      if (c.irrigation.rate && (int(c.irrigation.side) / 2 == axis))
        superficial = c.irrigation.velocity;
      // A sparse bed (n near 1, where Kozeny-Carman fails) is no faster than the empty channel.
      const double channel = dp / length * narrow * narrow / (8.0 * mu);
      const double peak = kPorePeakFactor * superficial / n;
      u = std::max(u, c.irrigation.rate ? peak : std::min(peak, channel));
    }
    if (c.fluid.bodyAcceleration[0] == 0.0 && c.fluid.bodyAcceleration[1] == 0.0) return u;
  } else {
    u = std::max(u, c.irrigation.velocity);
  }
  // Plane Poiseuille peak between walls a distance h apart: G h^2 / (8 rho nu), G the driving
  // force density (body force, or pressure drop per length). A body force drives the clear
  // fluid around a bed as hard: the same estimate then.
  // In 3D the plane estimate across the narrowest extent bounds a duct's peak from above, and
  // a pipe's (G D^2 / (16 rho nu)) with h its diameter D. The extents across the body force
  // confine it (a short periodic slab along the force does not).
  const std::array<double, 3> extent = {c.domain.width, c.domain.height,
                                        c.domain.threeD() ? c.domain.depth : c.domain.height};
  const double g = norm(c.fluid.bodyAcceleration);
  double h = std::numeric_limits<double>::infinity();
  for (int b = 0; b < c.domain.dimension; ++b) {
    if (std::abs(c.fluid.bodyAcceleration[std::size_t(b)]) < g * (1.0 - 1e-12))
      h = std::min(h, extent[std::size_t(b)]);
  }
  if (c.domain.cylinderDiameter) h = std::min(h, *c.domain.cylinderDiameter);
  if (g > 0.0) u = std::max(u, g * h * h / (8.0 * c.units.nu()));
  if (c.hasParticles()) return u;
  for (int axis = 0; axis < c.domain.dimension; ++axis) {
    const double dp = std::abs(c.sides[2 * axis].pressure - c.sides[2 * axis + 1].pressure);
    const double length = extent[axis];
    double across = 0.0;
    for (int b = 0; b < c.domain.dimension; ++b) {
      if (b != axis) across = across == 0.0 ? extent[b] : std::min(across, extent[b]);
    }
    u = std::max(u, dp / length * across * across / (8.0 * mu));
  }
  return u;
}

double densityDeviation(const CaseConfig& c) {
  const lbm::Units& u = c.units;
  double deviation = 0.0;
  for (int index = 0; index < 2 * c.domain.dimension; ++index) {
    const SideConfig& side = c.sides[index];
    if (side.type == BoundaryType::Pressure)
      deviation = std::max(deviation, std::abs(u.pressureToLatticeDensity(side.pressure) - 1.0));
  }
  // A body force the sides hold back (not periodic along it) builds a hydrostatic density
  // gradient g / c_s^2: 3 |g| across the nodes along it.
  const int n[3] = {c.domain.nx, c.domain.ny, c.domain.nz};
  for (int axis = 0; axis < c.domain.dimension; ++axis) {
    const double g = u.accelerationToLattice(c.fluid.bodyAcceleration[std::size_t(axis)]);
    if (g != 0.0 && c.sides[2 * axis].type != BoundaryType::Periodic)
      deviation = std::max(deviation, 3.0 * std::abs(g) * n[axis]);
  }
  return deviation;
}

// Single precision stores d_i = f_i - w_i as a float: its rounding is 2^-24 (eps = 6e-8) of
// |d_i| = w_i |drho + 3 c_i.u + ...|, about w_i (|drho| + 3 |u|), while the velocity is the
// first moment, sum c_i d_i, of size w_i 3 |u|. So each step the velocity is rounded by about
//   r = eps (|drho| + |u|) / |u|
// of itself (a little more than the 3 |u| would give): eps alone where the density deviations
// are of the velocity's size or below, more where they dominate. The roundings are unbiased
// (round to nearest) and differ from node to node and step to step, so over N steps they add up
// as a random walk, r sqrt(N); the flow's relaxation damps them further, which makes this
// estimate pessimistic. A linear sum, r N, would say 1e-3 after 1.7e4 steps of any flow, which
// FluidX3D's comparisons of single-precision with double runs over 1e5 and more steps refute
// (Lehmann et al. 2022, Computation 10, 92). The warnings:
//   - D = max |drho| > 1e3 |u|: r > 6e-5 every step, six times the steady check's 1e-5 (the
//     column's) and 60 times its default 1e-6, and sqrt(N) r reaches 1e-3 after 280 steps;
//   - sqrt(N) r > 1e-3 over the run's steps N (end time or max_steps): its accumulated rounding
//     reaches a tenth of a per cent of the velocity, the size of the effects a run reports (the
//     steady check's change, a flux error);
//   - |u| < 1e-5: the velocity part of the populations is then under 3e-5 w_i, so a density
//     deviation of 1e-2 the check cannot see beforehand (the start's sound waves, a controlled
//     inlet's pressure found by the run, a moving bed's) is already 1e3 |u|: the first case.
//   - a clear flow (no bed, no wall of solids) that settles: a settled float run stops at a
//     fixed point of the rounded update, where the roundings no longer differ from step to step
//     but repeat, so the state is off the exact one by up to r T, T = W^2 / (pi^2 nu) the
//     e-folding steps of the slowest viscous mode across the smallest walled extent W (lattice
//     units). Measured (tests/lbm/test_single_precision.cpp): the exact TRT channel's single
//     error is 0.22-0.33 of 2^-24 T at 16 to 64 nodes, the BGK channel's 64-node error 29 %
//     above its double discretisation error. Warned where r T > 1e-3 (a 128-node channel at
//     tau 0.8). A bed's drag relaxes its flow in far fewer steps than T: the 2D column's single
//     run is 3.5e-7 off the double one (tests/cli/precision.sh), so beds are not judged by it.
// A case without a speed estimate (0: a bed the run pours under a pressure drop, a particle
// settling in still fluid) gets none of them.
std::vector<std::string> precisionWarnings(const CaseConfig& c, double speed, double density) {
  std::vector<std::string> out;
  if (c.fluid.precision != lbm::Precision::Single) return out;
  constexpr double eps = 0x1p-24;  // 5.96e-8, float's rounding (half its spacing) relative
  const double u = std::abs(c.units.velocityToLattice(speed));
  double steps = double(c.run.maxSteps);
  if (c.run.endTime) steps = std::min(steps, std::ceil(*c.run.endTime / c.units.dt() - 1e-9));
  const std::string head = fmt::format(
      "{}: fluid.precision = \"single\" (f_i - w_i stored in float, rounded by 2^-24 "
      "= 6e-8 of its size, about w_i (|drho| + 3 |u|))",
      c.sourceFile);
  const std::string advice = "; fluid.precision = \"double\" keeps 2^-53";
  // No estimate (a bed the run makes under a pressure drop, a particle settling in still
  // fluid): nothing to judge the rounding against.
  if (!(u > 0.0)) return out;
  if (u < 1e-5) {
    out.push_back(fmt::format(
        "{} at an expected lattice speed of {:.3g}, below 1e-5: the velocity part of a "
        "population is then under 3e-5 w_i, and a density deviation of 1e-2 that the check "
        "cannot foresee (the start's sound waves, a pressure the run sets, a moving bed) is 1e3 "
        "times the speed, rounding the velocity by 6e-5 of itself every step{}",
        head, u, advice));
  }
  const double r = eps * (density + u) / u;  // the velocity's relative rounding per step
  if (density > 1e3 * u) {
    out.push_back(fmt::format(
        "{} with density deviations |drho| up to {:.3g} (the pressure sides, a body force's "
        "hydrostatic range) against an expected lattice speed of {:.3g}: |drho| / |u| = {:.3g}, "
        "above 1e3, so every step rounds the velocity by 6e-8 (|drho| + |u|) / |u| = {:.2g} of "
        "itself (above 6e-5, more than the steady check's tolerances){}",
        head, density, u, density / u, r, advice));
  } else if (r * std::sqrt(steps) > 1e-3) {
    out.push_back(fmt::format(
        "{} over up to {:.0f} steps: the velocity is rounded by 6e-8 (|drho| + |u|) / |u| = "
        "{:.2g} of itself every step (|drho| up to {:.3g}, |u| about {:.3g}), and unbiased "
        "roundings add up to about sqrt(steps) x {:.2g} = {:.2g} of it, above 1e-3{}",
        head, steps, r, density, u, r, r * std::sqrt(steps), advice));
  }
  // The slowest viscous mode of a clear flow across its smallest walled extent (where no
  // warning above has said already that the rounding is too large).
  if (out.empty() && !c.hasSolids()) {
    const int n[3] = {c.domain.nx, c.domain.ny, c.domain.nz};
    int walled = 0;
    for (int axis = 0; axis < c.domain.dimension; ++axis) {
      if (c.sides[2 * axis].type == BoundaryType::Periodic) continue;
      walled = walled == 0 ? n[axis] : std::min(walled, n[axis]);
    }
    const double nu = (c.units.tau() - 0.5) / 3.0;
    const double relaxation = double(walled) * walled / (M_PI * M_PI * nu);
    if (walled > 0 && r * std::min(relaxation, steps) > 1e-3) {
      out.push_back(fmt::format(
          "{}: a clear flow settling across {} nodes (nu = {:.3g} in lattice units) relaxes its "
          "slowest mode over W^2 / (pi^2 nu) = {:.3g} steps, and a settled float run stops where "
          "its roundings repeat, up to {:.2g} x {:.3g} = {:.2g} of the velocity off the exact "
          "state, above 1e-3{}",
          head, walled, nu, relaxation, r, std::min(relaxation, steps),
          r * std::min(relaxation, steps), advice));
    }
  }
  return out;
}

double crossSection(const CaseConfig& c, int axis) {
  const double extent[3] = {c.domain.width, c.domain.height, c.domain.depth};
  if (!c.domain.threeD()) return extent[1 - axis];
  if (c.domain.cylinderDiameter && axis == 2) {
    return M_PI * *c.domain.cylinderDiameter * *c.domain.cylinderDiameter / 4.0;
  }
  return extent[(axis + 1) % 3] * extent[(axis + 2) % 3];
}

}  // namespace lbdem::coupling
