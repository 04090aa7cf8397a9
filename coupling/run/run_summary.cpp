#include "run_summary.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "output_folder.h"
#include "radial_porosity.h"
#include "simulation.h"

namespace lbdem::coupling {

namespace {

// The bed's radial porosity profile inside the column's wall (coupling/bed/radial_porosity.h):
// shells of an eighth of the mean diameter from the axis to the wall, over the bed's height less
// a diameter at each end (the floor and the free surface order the beads too), of the contact
// radii.
nlohmann::json radialPorosityJson(const CaseConfig& c, const std::vector<Particle>& bed) {
  double low = bed.front().z - bed.front().radius, high = bed.front().z + bed.front().radius;
  double diameter = 0.0;
  for (const Particle& q : bed) {
    low = std::min(low, q.z - q.radius);
    high = std::max(high, q.z + q.radius);
    diameter += 2.0 * q.radius / double(bed.size());
  }
  if (high - low > 3.0 * diameter) {
    low += diameter;
    high -= diameter;
  }
  const double R = 0.5 * *c.domain.cylinderDiameter;
  const double x0 = 0.5 * c.domain.width, y0 = 0.5 * c.domain.height;
  const int count = std::max(1, int(std::lround(R / (diameter / 8.0))));
  const std::vector<RadialShell> shells = radialPorosity(bed, 1.0, x0, y0, R, low, high, count);
  nlohmann::json rows = nlohmann::json::array();
  double solid = 0.0;
  for (const RadialShell& s : shells) {
    solid += s.solid;
    rows.push_back({{"r_inner_m", s.inner},
                    {"r_outer_m", s.outer},
                    {"wall_distance_diameters", (R - 0.5 * (s.inner + s.outer)) / diameter},
                    {"porosity", s.porosity}});
  }
  return {{"definition",
           "1 - the contact spheres' volume in coaxial shells / the shells' volume, over the "
           "band (the bed's height less a mean diameter at each end)"},
          {"axis_m", {x0, y0}},
          {"radius_m", R},
          {"band_m", {low, high}},
          {"mean_diameter_m", diameter},
          {"column_to_bead_diameter", 2.0 * R / diameter},
          {"porosity_of_the_band", 1.0 - solid / (M_PI * R * R * (high - low))},
          {"correlation",
           {{"mean_porosity", correlatedMeanPorosity(2.0 * R / diameter)},
            {"source",
             "Benyahia and O'Neill (2005): measured beds of uniform spheres in tubes, 1.5 < D/d "
             "< 50, mean error 5.2 %; d here the beads' mean diameter"}}},
          {"shells", rows}};
}

using nlohmann::json;

// 2D fluxes are per unit depth (m^2/s, kg/(m s)); 3D ones absolute (m^3/s, kg/s).
std::string fluxUnit(const CaseConfig& c) {
  return c.domain.threeD() ? "flux_m3_per_s" : "flux_m2_per_s";
}
std::string massFluxUnit(const CaseConfig& c) {
  return c.domain.threeD() ? "mass_flux_kg_per_s" : "mass_flux_kg_per_m_s";
}

// Each side's type, outward fluxes and mean pressure, and the totals of the open (pressure and
// velocity) sides: "boundaries", the inlet and outlet volume fluxes and "mass_balance".
void addBoundaries(json& summary, const CaseConfig& c, const RunResult& r) {
  const lbm::Units& u = c.units;
  const std::string flux = fluxUnit(c), massFlux = massFluxUnit(c);
  json boundaries = json::object();
  double inlet = 0.0, outlet = 0.0, inletMass = 0.0, outletMass = 0.0;
  for (int s = 0; s < 2 * c.domain.dimension; ++s) {
    const lbm::BoundaryType type = c.sides[s].type;
    json b = {{"type", choiceName(type)}};
    if (type != lbm::BoundaryType::Periodic) {
      b["outward_" + flux] = r.outwardFlux[s];
      b["outward_" + massFlux] = r.outwardMassFlux[s] * u.rho();
      b["mean_pressure_pa"] = r.sidePressure[s];
      if (type == lbm::BoundaryType::Pressure || type == lbm::BoundaryType::Velocity) {
        if (r.outwardFlux[s] < 0) {
          inlet -= r.outwardFlux[s];
          inletMass -= r.outwardMassFlux[s] * u.rho();
        } else {
          outlet += r.outwardFlux[s];
          outletMass += r.outwardMassFlux[s] * u.rho();
        }
      }
    }
    boundaries[lbm::sideName(lbm::Side(s))] = b;
  }
  summary["boundaries"] = boundaries;
  summary["inlet_" + flux] = inlet;
  summary["outlet_" + flux] = outlet;
  summary["mass_balance"] = {
      {"inlet_" + massFlux, inletMass},
      {"outlet_" + massFlux, outletMass},
      {"relative_difference",
       inletMass > 0 ? json((outletMass - inletMass) / inletMass) : json(nullptr)},
      {"definition",
       "(outlet - inlet) / inlet mass flux through the pressure and velocity sides; inlet_" + flux +
           " and outlet_" + flux + " are the volume fluxes"}};
}

// What every run has: the case, the steps and times, the lattice, the parallel layout, the
// units, the collision and the speeds.
json runJson(const SummaryInputs& in, const RunResult& r) {
  const CaseConfig& c = in.config;
  const lbm::Units& u = c.units;
  const bool threeD = c.domain.threeD();
  const auto grid = in.decomposition.grid3();
  return {
      {"case", c.sourceFile},
      {"note",
       std::string(threeD ? "SI units; a 3D case: fluxes m^3/s, forces N. "
                          : "SI units; 2D quantities are per unit depth (fluxes m^2/s, forces "
                            "N/m). ") +
           "Fluxes: summed "
           "over the first layer of nodes of each open side; a wall's is 0 by construction "
           "(bounce-back has no link flux). The balance is mass_balance: at steady state the inlet "
           "and outlet volume fluxes differ by their density ratio (the inlet's pressure is "
           "higher), "
           "which is not a leak"},
      {"steps", r.steps},
      {"physical_time_s", r.time},
      {"wall_time_s", r.wallTime},
      {"mlups", r.mlups},
      {"converged", r.converged},
      {"residual", std::isfinite(r.residual) ? json(r.residual) : json(nullptr)},
      {"lattice", threeD ? json{{"nx", c.domain.nx},
                                {"ny", c.domain.ny},
                                {"nz", c.domain.nz},
                                {"descriptor", "D3Q19"}}
                         : json{{"nx", c.domain.nx}, {"ny", c.domain.ny}}},
      {"parallel",
       {{"ranks", in.decomposition.size()},
        {"grid", threeD ? json{grid[0], grid[1], grid[2]} : json{grid[0], grid[1]}},
        {"threads", in.threads},
        {"fewest_threads", r.fewestThreads}}},
      {"units",
       {{"dx_m", u.dx()},
        {"dt_s", u.dt()},
        {"tau", u.tau()},
        {"nu_m2_per_s", u.nu()},
        {"rho_kg_per_m3", u.rho()},
        {"derived", u.derived()},
        {"lattice_speed_m_per_s", u.latticeSpeed()},
        {"depth_m", c.domain.depth}}},
      {"collision", choiceName(c.fluid.collision)},
      {"equilibrium", choiceName(c.fluid.equilibrium)},
      {"max_speed_m_per_s", r.maxSpeed},
      {"mean_speed_m_per_s", r.meanSpeed},
      {"speed_statistics",
       "over the fluid: nodes weighted by their fluid fraction; the distribution and its mode "
       "are postprocess/report's"},
      {"relative_mass_change", r.massChange},
  };
}

// The bed as the packing made it (cases with [packing]).
json packingJson(const std::filesystem::path& outDir, const SummaryInputs& in) {
  const CaseConfig& c = in.config;
  json packing = {
      {"source", choiceName(c.packing.source)},
      {"particles", in.packing.count},
      {"porosity_contact", in.packing.porosityContact},
      {"porosity_hydraulic", in.packing.porosityHydraulic},
      {"porosity_definition",
       c.domain.threeD()
           ? "1 - sphere volume / volume of the band from the bottom to the top "
             "of the highest sphere, inside the column's wall (the box's section without one)"
           : "1 - disk area / area of the band from the bottom to the top of "
             "the highest disk"},
      {"radius_scale", in.packing.scale},
      {"wall_time_s", in.packing.seconds},
      {"file", (outDir / "packing.csv").string()}};
  if (c.packing.targetPorosity) {
    packing["target_porosity"] = *c.packing.targetPorosity;
    packing["porosity_of"] = choiceName(c.packing.porosityOf);
  }
  return packing;
}

// A bed of voxels (packing.source = "voxels"): the stack, and the solid the lattice holds of it.
json voxelBedJson(const SummaryInputs& in) {
  const CaseConfig& c = in.config;
  const VoxelBedFigures* v = in.coupler.voxelBed();
  if (!v) return json::object();
  json bed = {{"source", "voxels"},
              {"image", c.packing.image},
              {"format", v->format},
              {"voxels", {v->size[0], v->size[1], v->size[2]}},
              {"voxel_size_m", {v->spacing[0], v->spacing[1], v->spacing[2]}},
              {"levels", choiceName(c.packing.levels)},
              {"porosity_scan", v->scanPorosity},
              {"porosity_lattice", 1.0 - v->latticeSolid / v->stackVolume},
              {"porosity_definition",
               "1 - solid volume / the stack's volume: of the voxels (scan), of the partially "
               "saturated cells' fractions over the stack's box within the lattice (lattice)"},
              {"solid_volume_lattice_m3", v->latticeSolid}};
  if (v->level >= 0) bed["threshold"] = v->level;
  bed["solid_is_dark"] = c.packing.solidIsDark;
  return bed;
}

// The irrigation's target and what the outlet carried (cases with [irrigation]).
json irrigationJson(const SummaryInputs& in, const RunResult& r) {
  const CaseConfig& c = in.config;
  const int outletSide = int(in.irrigation.outlet());
  const double target = in.irrigation.targetFluxSI();
  // Per unit depth in 2D, absolute in 3D (as the summary's side fluxes).
  const std::string flux = c.domain.threeD() ? "_m3_per_s" : "_m2_per_s";
  return {{"rate_ml_per_s", *c.irrigation.rate},
          {"mapping", choiceName(c.irrigation.mapping)},
          {"column_diameter_m", c.irrigation.columnDiameter},
          {"superficial_velocity_m_per_s", c.irrigation.velocity},
          {"inlet", choiceName(c.irrigation.inlet)},
          {"inlet_side", lbm::sideName(in.irrigation.inlet())},
          {"target_flux" + flux, target},
          {"outlet_flux" + flux, r.outwardFlux[outletSide]},
          {"relative_flux_error", r.outwardFlux[outletSide] / target - 1.0},
          {"inlet_pressure_pa", r.inletPressure},
          {"pressure_updates", r.pressureUpdates}};
}

// The coarse lattices the run started from (run.coarse_levels > 0).
json coarseStartJson(const SummaryInputs& in, const CoarseStart& g) {
  json lattice = {g.nx, g.ny};
  if (in.config.domain.threeD()) lattice.push_back(g.nz);
  json start = {{"levels", g.levels},
                {"lattice", lattice},
                {"dx_m", g.dx},
                {"steps", g.steps},
                {"steps_of_coarser_levels", g.coarserSteps},
                {"converged", g.converged},
                {"residual", g.residual},
                {"wall_time_s", g.wallSeconds}};
  if (in.irrigation.controlled()) start["inlet_pressure_pa"] = g.inletPressure;
  return start;
}

// Every particle's state and load at the end (runs with particles).
json particlesJson(const CaseConfig& c, const RunResult& r) {
  const double rh = c.particles.hydraulicRadiusRatio;
  json particles = json::array();
  for (std::size_t k = 0; k < r.particles.size(); ++k) {
    const Particle& q = r.particles[k];
    const HydrodynamicLoad& l = r.loads[k];
    if (c.domain.threeD()) {
      particles.push_back({{"id", q.id},
                           {"position_m", {q.x, q.y, q.z}},
                           {"radius_m", q.radius},
                           {"hydraulic_radius_m", q.radius * rh},
                           {"velocity_m_per_s", {q.vx, q.vy, q.vz}},
                           {"omega_rad_per_s", {q.omegaX, q.omegaY, q.omega}},
                           {"force_N", {l.fx, l.fy, l.fz}},
                           {"torque_N_m", {l.torqueX, l.torqueY, l.torque}}});
      continue;
    }
    particles.push_back({{"id", q.id},
                         {"position_m", {q.x, q.y}},
                         {"radius_m", q.radius},
                         {"hydraulic_radius_m", q.radius * rh},
                         {"velocity_m_per_s", {q.vx, q.vy}},
                         {"omega_rad_per_s", q.omega},
                         {"force_N_per_m", {l.fx, l.fy}},
                         {"torque_N", l.torque}});
  }
  return particles;
}

// Each clump's state and load at the end: its centre (clumpCentres), the rigid body's velocity
// there, the force summed over its spheres and the torque about the centre (each sphere's own
// torque plus its force's moment from where the fluid saw it, R_h of the way out). Empty
// without clumps.
json clumpsJson(const CaseConfig& c, const RunResult& r) {
  const bool threeD = c.domain.threeD();
  const double rh = c.particles.hydraulicRadiusRatio;
  json clumps = json::array();
  for (const auto& [id, centre] : clumpCentres(r.particles, c.domain.dimension)) {
    double f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
    json members = json::array();
    for (std::size_t k = 0; k < r.particles.size(); ++k) {
      const Particle& q = r.particles[k];
      if (q.clump != id) continue;
      const HydrodynamicLoad& l = r.loads[k];
      const double arm[3] = {rh * (q.x - centre.x[0]), rh * (q.y - centre.x[1]),
                             rh * (q.z - centre.x[2])};
      const double load[3] = {l.fx, l.fy, l.fz};
      for (int a = 0; a < 3; ++a) f[a] += load[a];
      t[0] += l.torqueX + arm[1] * load[2] - arm[2] * load[1];
      t[1] += l.torqueY + arm[2] * load[0] - arm[0] * load[2];
      t[2] += l.torque + arm[0] * load[1] - arm[1] * load[0];
      members.push_back(q.id);
    }
    if (threeD) {
      clumps.push_back({{"clump", id},
                        {"particles", members},
                        {"centre_m", {centre.x[0], centre.x[1], centre.x[2]}},
                        {"velocity_m_per_s", {centre.v[0], centre.v[1], centre.v[2]}},
                        {"force_N", {f[0], f[1], f[2]}},
                        {"torque_N_m", {t[0], t[1], t[2]}}});
    } else {
      clumps.push_back({{"clump", id},
                        {"particles", members},
                        {"centre_m", {centre.x[0], centre.x[1]}},
                        {"velocity_m_per_s", {centre.v[0], centre.v[1]}},
                        {"force_N_per_m", {f[0], f[1]}},
                        {"torque_N", t[2]}});
    }
  }
  return clumps;
}

// The leach's figures (cases with [leach]): where it ended, its balances, the bed it leached.
json leachJson(const CaseConfig& c, const LeachResult& l) {
  const bool threeD = c.domain.threeD();
  const std::string amount = threeD ? "_mol" : "_mol_per_m";
  const leach::LeachPoint& e = l.last;
  json out = {{"note",
               "quasi-steady: the reagent's and the product's fields steady on the cores of each "
               "step's start (docs/outputs.md#leach); amounts since the start, per metre of depth "
               "in 2D; the balances relative to the reagent fed and the product released"},
              {"model", choiceName(c.leach.model)},
              {"file", "recovery.csv"},
              {"duration_s", l.duration},
              {"time_s", e.time},
              {"time_days", e.time / 86400.0},
              {"extraction", e.extraction},
              {"effluent_product_mol_per_m3", e.effluentProduct},
              {"effluent_reagent_mol_per_m3", e.effluentReagent},
              {"initial_mineral" + amount, l.initialMineral},
              {"mineral_dissolved" + amount, e.mineralDissolved},
              {"reagent_in" + amount, e.reagentIn},
              {"reagent_out" + amount, e.reagentOut},
              {"reagent_consumed" + amount, e.reagentIn - e.reagentOut},
              {"product_out" + amount, e.productOut},
              {"product_into_feed" + amount, -e.productIn},
              {"reagent_balance", l.reagentBalance},
              {"product_balance", l.productBalance},
              {"molar_density_mol_per_m3", l.molarDensity},
              {"grade_spread", c.leach.gradeSpread},
              {"leach_steps", l.leachSteps},
              {"solute_steps", l.solveSteps},
              {"solute_time_step_s", l.timeStep},
              {"grid_peclet", l.gridPeclet},
              {"carrier_imbalance", {{"flow", l.carrier.before}, {"fitted", l.carrier.after}}},
              {"flow_rate" + std::string(threeD ? "_m3_per_s" : "_m2_per_s"), l.flowRate},
              {"darcy_flux_m_per_s", l.darcyFlux},
              {"pressure_drop_pa", l.pressureDrop},
              {"permeability_m2", l.permeability},
              {"porosity", l.porosity},
              {"bed_height_m", l.bedHeight},
              {"wall_time_s", l.wallTime}};
  if (c.leach.model == LeachModel::ShrinkingParticle) {
    // The bed before the leach; porosity, permeability and bed height above are the last
    // settled bed's.
    out["settling_bed"] = {
        {"porosity_start", l.startPorosity},      {"permeability_start_m2", l.startPermeability},
        {"bed_height_start_m", l.startBedHeight}, {"settlings", l.resettles},
        {"particles_left_as_fines", l.fines},     {"mineral_in_fines" + amount, l.finesMineral}};
  }
  return out;
}

// The tracer test's curve figures and fitted models (cases with [tracer]).
json tracerJson(const CaseConfig& c, const TracerResult& t) {
  const bool threeD = c.domain.threeD();
  auto fitted = [](const ModelFit& f) {
    return json{{"mean_time_s", f.tau},
                {"peclet", f.peclet},
                {"residual", f.residual},
                {"converged", f.converged}};
  };
  json mim = fitted(t.mobileImmobile);
  mim["mobile_fraction"] = t.mobileImmobile.mobileFraction;
  // With beta at 1 there is no immobile liquid to exchange with: omega is undetermined.
  mim["omega"] = t.mobileImmobile.mobileFraction < 0.999 ? json(t.mobileImmobile.omega) : json();
  mim["exchange_rate_per_s"] = t.exchangeRate > 0.0 ? json(t.exchangeRate) : json();
  if (!std::isfinite(t.mobileImmobile.residual)) {  // no fit: the model overflowed at its start
    for (const char* key :
         {"mean_time_s", "peclet", "residual", "mobile_fraction", "omega", "exchange_rate_per_s"}) {
      mim[key] = json();
    }
  }
  json ade = fitted(t.advectionDispersion);
  ade["dispersion_m2_per_s"] = t.dispersion;
  return {{"note",
           "E(t) of the flux-weighted outlet concentration (breakthrough.csv); the hydraulic "
           "residence time is pore volume / flow rate; the solute pore volume counts the nodes "
           "below solid fraction 1/2, where the solute moves; residuals are RMS / peak of E; "
           "omega = alpha L / q with q the Darcy flux (flow rate / section) and alpha the "
           "exchange rate; "
           "injected_solute is tracer.concentration's unit x m^3 (x m^2 per "
           "unit depth in 2D)"},
          {"injection", choiceName(c.tracer.injection)},
          {"diffusivity_m2_per_s", t.diffusivity},
          {"grid_peclet", t.gridPeclet},
          {"time_step_s", t.timeStep},
          {"duration_s", t.duration},
          {"length_m", t.length},
          {"darcy_flux_m_per_s", t.darcyFlux},
          {threeD ? "flow_rate_m3_per_s" : "flow_rate_m2_per_s", t.flowRate},
          {threeD ? "pore_volume_m3" : "pore_volume_m2", t.poreVolume},
          {threeD ? "solute_pore_volume_m3" : "solute_pore_volume_m2", t.solutePoreVolume},
          {"hydraulic_residence_time_s", t.hydraulicTime},
          {"mean_residence_time_s", t.moments.mean},
          {"residence_time_variance_s2", t.moments.variance},
          {"mean_over_hydraulic", t.moments.mean / t.hydraulicTime},
          {"injected_solute", t.injected},
          {"recovered_fraction", t.recovered},
          {"advection_dispersion_fit", ade},
          {"mobile_immobile_fit", mim}};
}

}  // namespace

void writeSummary(const std::filesystem::path& outDir, const SummaryInputs& in,
                  const RunResult& r) {
  const CaseConfig& c = in.config;
  json summary = runJson(in, r);
  addBoundaries(summary, c, r);
  if (c.packsParticles()) summary["packing"] = packingJson(outDir, in);
  if (c.hasVoxelBed()) summary["packing"] = voxelBedJson(in);
  if (in.irrigation.active()) summary["irrigation"] = irrigationJson(in, r);
  if (r.coarseStart) summary["coarse_start"] = coarseStartJson(in, *r.coarseStart);
  if (r.restartedFrom >= 0) summary["restarted_from_step"] = r.restartedFrom;
  if (r.signal) summary["stopped_by_signal"] = r.signal;
  const Coupler& coupler = in.coupler;
  const double steps = double(std::max(1L, r.steps));
  summary["timing_ms_per_step"] = {{"lbm", 1e3 * coupler.lbmSeconds() / steps},
                                   {"mapping", 1e3 * coupler.mapSeconds() / steps},
                                   {"dem", 1e3 * coupler.demSeconds() / steps}};
  if (!c.dem.deck.empty()) {
    summary["dem"] = {{"deck", c.dem.deck},
                      {"dt_s", c.dem.dt},
                      {"substeps_per_lattice_step", c.dem.subSteps},
                      {"log", (outDir / "liggghts.log").string()}};
  }
  if (coupler.engine()) {
    summary["particles"] = particlesJson(c, r);
    if (json clumps = clumpsJson(c, r); !clumps.empty()) summary["clumps"] = clumps;
    if (!c.particles.file.empty()) summary["particle_file"] = c.particles.file;
    summary["immersed_boundary"] = {
        {"solid_operator", choiceName(c.particles.solidOperator)},
        {"weighting", choiceName(c.particles.weighting)},
        {"hydraulic_radius_ratio", c.particles.hydraulicRadiusRatio},
        {"force_sign", "force and torque the fluid exerts on the particle"}};
  }
  if (coupler.voxelBed()) {
    summary["immersed_boundary"] = {
        {"solid_operator", choiceName(c.particles.solidOperator)},
        {"weighting", choiceName(c.particles.weighting)},
        {"solid", "the stack's voxels, each cell's fraction their solid volume in it"}};
  }
  if (c.domain.threeD() && c.domain.cylinderDiameter && !r.particles.empty()) {
    summary["radial_porosity"] = radialPorosityJson(c, r.particles);
  }
  if (r.tracer) summary["tracer"] = tracerJson(c, *r.tracer);
  if (r.leach) summary["leach"] = leachJson(c, *r.leach);
  writeAtomically(outDir / "summary.json", summary.dump(2) + "\n");
}

}  // namespace lbdem::coupling
