#pragma once
// The case file as a typed struct: read from TOML in case_reader.cpp (each key's type and range),
// checked as a whole in case_validate.cpp (every check that involves several keys, and the
// derived values: node counts, units, the irrigation's inflow, DEM sub-steps), written back as
// TOML in case_toml.cpp. The rest of lbdem never sees text: every choice is an enum
// (choices.h). Every value is SI; 2D quantities are per unit depth.

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "choices.h"
#include "units.h"

namespace lbdem::coupling {

// A refusal of an input: names the file, the key and what is allowed. lbdem exits with 2.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& key, const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_, key_;
};

// A vector of the case as typed: "[x, y]" in 2D, "[x, y, z]" in 3D (messages).
std::string vectorText(int dimension, const std::array<double, 3>& v);

struct SideConfig {
  lbm::BoundaryType type = lbm::BoundaryType::Wall;
  // wall: tangential wall speed; velocity: inlet [m/s] (z = 0 in 2D)
  std::array<double, 3> velocity{0.0, 0.0, 0.0};
  double pressure = 0.0;                         // pressure: gauge pressure [Pa]
  lbm::Profile profile = lbm::Profile::Uniform;  // velocity: uniform, or parabolic (peak value)
};

struct CaseConfig {
  std::string sourceFile;  // where it was read from (for messages)

  struct Domain {
    int dimension = 2;    // 2: the D2Q9 section; 3: the D3Q19 box
    double dx = 0.0;      // lattice spacing [m]
    double width = 0.0;   // along x [m]
    double height = 0.0;  // along y [m]
    // 2D: the out-of-plane depth the 2D results are quoted for; 3D: the extent along z [m]
    double depth = 1.0;
    // 3D: the inner diameter of a cylindrical wall along z about the box's axis (x = width / 2,
    // y = height / 2), the column's wall: the solid outside it is partially saturated cells
    // (lbm::Container::Cylinder) [m]
    std::optional<double> cylinderDiameter;
    int nx = 0, ny = 0, nz = 1;  // derived: width / dx, height / dx, depth / dx (3D; 1 in 2D)
    bool threeD() const { return dimension == 3; }
    long cells() const { return long(nx) * long(ny) * long(nz); }
    std::string sizeText() const;  // "nx x ny", or "nx x ny x nz" in 3D
  } domain;

  struct Fluid {
    double rho = 1000.0;        // [kg/m^3]
    std::optional<double> nu;   // [m^2/s]
    std::optional<double> dt;   // [s]
    std::optional<double> tau;  // [-]
    lbm::CollisionModel collision = lbm::CollisionModel::Bgk;
    // Paper eq. 8, or He & Luo's incompressible equilibrium (lbm/descriptor.h).
    lbm::EquilibriumModel equilibrium = lbm::EquilibriumModel::Compressible;
    // How the populations are stored: f_i in double, or f_i - w_i in float (lbm/precision.h);
    // the arithmetic is double either way.
    lbm::Precision precision = lbm::Precision::Double;
    double magic = 3.0 / 16.0;                              // TRT magic parameter
    std::array<double, 3> bodyAcceleration{0.0, 0.0, 0.0};  // body force per unit mass [m/s^2]
    std::array<double, 3> initialVelocity{0.0, 0.0, 0.0};   // [m/s]
  } fluid;

  // left, right, bottom, top, and in 3D back (z = 0) and front (z = depth)
  std::array<SideConfig, lbm::kSides> sides;

  struct Particles {
    std::string file;  // particle file (CSV); relative to the case file's folder
    ParticleMotion motion = ParticleMotion::Fixed;  // or moving with their velocities
    double hydraulicRadiusRatio =
        0.8;  // R_h: the fluid sees a disk of R_h times the contact radius
    // Noble-Torczynski, or the superposition operator of Holdych et al. (2004)
    lbm::SolidOperator solidOperator = lbm::SolidOperator::NobleTorczynski;
    // B of paper eq. 11 ("tau"), or B = eps ("fraction")
    lbm::SolidWeighting weighting = lbm::SolidWeighting::TauDependent;
    // [m] a moving disk's covered cells are computed again once it has moved this far since
    // they last were (its velocity is taken every step); none: 1e-3 dx.
    std::optional<double> remapDistance;
  } particles;

  // Where the bed comes from, before the flow run: poured and settled by LIGGGHTS, a particle
  // file, or an image of the section; optionally brought to a target porosity. The result is
  // written to the run folder as packing.csv and used as the run's particle file.
  struct Packing {
    PackingSource source = PackingSource::None;
    std::string deck;  // liggghts: the pour deck (relative to the case file)
    std::vector<std::pair<std::string, double>> variables;  // liggghts: its deck variables
    std::vector<std::string> integerVariables;  // those given as integers (printed as such)
    std::string file;                           // file: a particle file
    std::string image;                          // image: PNG, TIFF or PGM of the section
                                                // (2D), an image stack (3D; voxels too)
    double pixelSize = 0.0;                     // image, voxels: [m] per pixel (or voxel)
    std::optional<double> threshold;            // image, voxels: grey level in [0, 1];
                                                // none: Otsu
    bool solidIsDark = false;                   // image, voxels: the solid is the dark phase
    // voxels: the grey levels binarised at the threshold, or each voxel's solid fraction
    VoxelLevels levels = VoxelLevels::Threshold;
    ImageMethod method = ImageMethod::Distance;   // image: how the disks are found
    std::optional<double> targetPorosity;         // bring the bed to this porosity (0-1)
    PorosityOf porosityOf = PorosityOf::Contact;  // of the contact radii, or of R_h r
    double relaxTime = 0.2;                       // [s] of DEM after radii grew, to remove overlaps
  } packing;

  // The DEM side: LIGGGHTS runs this deck (liggghts_inputs/), driven by lbdem. Absent deck:
  // no DEM (the particles of [particles] stay fixed or move as prescribed).
  struct Dem {
    std::string deck;          // relative to the case file's folder
    double dt = 2.5e-5;        // DEM time step [s] (Table 1); dt_LBM / dt whole
    double density = 2500.0;   // particle density [kg/m^3] (Table 1)
    double young = 5e6;        // Young's modulus [Pa]
    double poisson = 0.45;     // Poisson's ratio
    double restitution = 0.3;  // coefficient of restitution
    double friction = 0.3;     // friction coefficient (Table 1)
    // Acting on the particles [m/s^2]: along -y in 2D, along -z in 3D unless given.
    std::array<double, 3> gravity{0.0, -9.81, 0.0};
    std::vector<std::pair<std::string, double>> variables;  // further deck variables
    std::vector<std::string> integerVariables;  // those given as integers (printed as such)
    int subSteps = 1;  // derived: dt_LBM / dt, DEM steps per lattice step (1 without a deck)
  } dem;

  struct Run {
    std::optional<double> endTime;             // [s]
    long maxSteps = 1000000;                   // hard cap on time steps
    bool maxStepsGiven = false;                // max_steps was in the case (not the default)
    double steadyTolerance = 1e-6;             // relative change of u over a window; 0 disables
    std::optional<double> steadyWindow;        // [s]; default 200 time steps
    double progressInterval = 2.0;             // wall-clock seconds between progress lines
    std::optional<double> checkpointInterval;  // [s] simulated; none: a checkpoint at the end only
    // Grid sequencing (coarse_start.h): the run starts from the steady flow of the same case on
    // lattices 2, 4, ... 2^levels times as coarse, the coarsest first. Absent from the file it is
    // chosen by validate(): for an irrigated run to steady state whose bed does not move, as many
    // levels up to kAutomaticCoarseLevels as the lattice halves into (coarseStartObstacle), else
    // 0.
    std::optional<int> coarseLevels;
  } run;

  // The irrigation rate of a leaching column (paper section 4): a volumetric rate Q through a
  // column of circular cross-section, mapped to the 2D section's inflow. Absent rate: the
  // boundary sides are as given.
  struct Irrigation {
    std::optional<double> rate;        // Q [mL/s]
    double columnDiameter = 0.06;      // [m] (the paper's column: 60 mm)
    bool columnDiameterGiven = false;  // column_diameter was in the case (not the default)
    // superficial: U = Q / (pi D^2 / 4); slab: U = Q / (width * domain.depth)
    IrrigationMapping mapping = IrrigationMapping::Superficial;
    // pressure: a pressure inlet adjusted until the outlet flux is U * width; velocity: a
    // uniform velocity inlet
    IrrigationInlet inlet = IrrigationInlet::Pressure;
    lbm::Side side = lbm::Side::Top;  // the inlet side; the opposite side is the outlet (p = 0)
    double tolerance = 1e-3;          // relative flux error the pressure inlet settles to
    std::optional<double> controlInterval;  // [s] between pressure updates (default: 4 sound
                                            // crossings of the domain along the flow)
    double velocity = 0.0;  // derived: the superficial velocity U [m/s] (0 without a rate)
  } irrigation;

  // A tracer test on the flow the run ends with (issue 19): a passive solute injected at the
  // inlet as a pulse or a step, carried by the frozen velocity field through the pore space
  // (coupling/run/tracer_test.h). Present when the case has a [tracer] section.
  struct Tracer {
    bool enabled = false;
    double diffusivity = 1.5e-9;  // [m^2/s] molecular diffusivity (a salt in water)
    TracerInjection injection = TracerInjection::Pulse;
    double pulseDuration = 1.0;      // [s]
    double concentration = 1.0;      // at the inlet (any unit: the outputs are relative to it)
    std::optional<double> duration;  // [s] of tracer time; default 3 hydraulic residence times
    std::optional<double> timeStep;  // [s]; default: the fastest pore speed crosses 0.05 node
    std::optional<lbm::Side> side;   // the inlet (the opposite side is the outlet); default
                                     // irrigation.side
    double maxGridPeclet = 10.0;     // largest pore speed x dx / D allowed
    int snapshots = 12;  // concentration fields written over the duration (tracer.pvd, .h5)
  } tracer;

  // The leach of the bed on the flow the run ends with (issue 38): a reagent fed at the inlet
  // dissolves the mineral held in the particles (coupling/leach/, coupling/run/leach_run.h).
  // Present when the case has a [leach] section. SI: mol, m, s, kg.
  struct Leach {
    bool enabled = false;
    LeachModel model = LeachModel::ShrinkingCore;
    std::optional<double> duration;  // [s] of leach time (required)
    // The reagent at the inlet [mol/m^3] (required) and the species' diffusivities [m^2/s] on
    // the solute lattices (required; the product's defaults to the reagent's).
    std::optional<double> reagentConcentration, reagentDiffusivity, productDiffusivity;
    double productPerMineral = 1.0;  // mol of product released per mol of mineral dissolved
    // The mineral: molar_density [mol/m^3 of particle], or grade (mass fraction) with the
    // mineral's molar mass [kg/mol] and the particle's density [kg/m^3] (default dem.density).
    std::optional<double> molarDensity, grade, mineralMolarMass, particleDensity;
    double stoichiometry = 1.0;              // mol of reagent per mol of mineral
    std::optional<double> rateConstant;      // k [m/s], first order at the core (required)
    std::optional<double> shellDiffusivity;  // De [m^2/s] in the reacted shell (shrinking core)
    double conversionStep = 0.02;  // the most a particle's conversion grows in one leach step
    double settleTime = 0.5;  // [s] of DEM alone settling a shrinking-particle bed after each step
    // The particles' grades about the case's (leach/grade_spread.h): the coefficient of variation
    // of a lognormal spread (0: every particle the case's) and the seed of its draw.
    double gradeSpread = 0.0;
    long gradeSeed = 1;
    double steadyTolerance = 1e-7;   // relative change of the solute rates over a window: steady
    std::optional<double> timeStep;  // [s] of the solute lattices; default as the tracer's
    std::optional<lbm::Side> side;   // the inlet; default irrigation.side
    double maxGridPeclet = 10.0;     // largest pore speed x dx / D allowed
    int snapshots = 4;               // species fields written over the leach (leach.pvd, .h5)
    // A leach of shrinking particles, whose bed the pour's LIGGGHTS settles after every step.
    bool settles() const { return enabled && model == LeachModel::ShrinkingParticle; }
    double molarDensityValue() const {  // derived: rhoB [mol/m^3] from what was given
      return molarDensity ? *molarDensity
                          : grade.value_or(0.0) * particleDensity.value_or(0.0) /
                                mineralMolarMass.value_or(1.0);
    }
  } leach;

  struct Output {
    std::optional<double> interval;  // simulated seconds between field outputs; none: final only
    bool vtk = true;
    bool hdf5 = true;
  } output;

  struct Parallel {
    std::array<int, 3> grid{0, 0, 0};  // ranks along x, y (z); all 0 = automatic
    // OpenMP threads per rank; 0 = automatic: OMP_NUM_THREADS if set, else the cores of the
    // node shared among the ranks on it.
    int threads = 0;
  } parallel;

  // Derived by validate(): the units of the lattice (built once, here), and what the case asks
  // for that works but deserves a word (a lattice speed above 0.1, ...), one line each.
  lbm::Units units;
  std::vector<std::string> warnings;

  // Whether a packing makes particles (a bed of voxels has none).
  bool packsParticles() const {
    return packing.source != PackingSource::None && packing.source != PackingSource::Voxels;
  }
  bool hasParticles() const {
    return !particles.file.empty() || !dem.deck.empty() || packsParticles();
  }
  // The solid of a scan's voxels (packing.source = "voxels"), at rest: no particles.
  bool hasVoxelBed() const { return packing.source == PackingSource::Voxels; }
  // Whether the lattice holds a solid field: particles, a bed of voxels, or the column's wall.
  bool hasSolids() const {
    return hasParticles() || hasVoxelBed() || domain.cylinderDiameter.has_value();
  }
};

// The section across a flow along `axis` (0 x, 1 y, 2 z): in 3D its area [m^2], the inside of
// the cylindrical wall (domain.cylinder_diameter) for a flow along z, else the box's face normal
// to the axis; in 2D the width across it [m, per unit depth].
double crossSection(const CaseConfig& config, int axis);
// The section a 3D case's irrigation flows through: crossSection along the inflow's axis.
inline double irrigatedSection(const CaseConfig& config) {
  return crossSection(config, int(config.irrigation.side) / 2);
}

// The most levels of grid sequencing a case gets without asking (run.coarse_levels): beyond
// two the coarse runs cost next to nothing and their flows say little about the fine one's.
inline constexpr int kAutomaticCoarseLevels = 2;

// Why the case cannot start from its steady flow on a lattice 2^levels times as coarse (grid
// sequencing, run.coarse_levels): no steady state to reach, particles that move, a node count
// that does not halve `levels` times, a coarsest lattice under 8 nodes along an axis; empty
// when it can.
std::string coarseStartObstacle(const CaseConfig& config, int levels);

// Checks the case as a whole and derives its node counts, units, irrigation inflow and DEM
// sub-steps; throws InputError naming the key a user can change. loadCase and parseCase call it.
void validate(CaseConfig& config);

// A bed as the fluid sees it (disks or spheres of R_h times the radii), for the speed estimate
// and the irrigation's first pressure: its solid area per unit depth (2D) or volume (3D)
// [m^2 or m^3], its particles' mean radius [m], and the box they span [m].
struct BedShape {
  double solid = 0.0;
  double meanRadius = 0.0;
  std::array<double, 3> low{0.0, 0.0, 0.0}, high{0.0, 0.0, 0.0};
};

// The peak pore speed of a bed as a multiple of its mean pore speed U / n (docs/case_keys.md).
inline constexpr double kPorePeakFactor = 3.0;

// The flow speed the case is expected to reach [m/s], for the Mach and Reynolds estimates: the
// largest prescribed speed; without a bed, a plane Poiseuille peak of the driving force between
// the walls; with a known bed, kPorePeakFactor times the pore speed U / n, U the superficial
// velocity (the irrigation's, or Kozeny-Carman's U = G n^3 d^2 / (180 mu (1 - n)^2) for a
// pressure difference across the bed, G = dp / bed length, n the porosity of the band the bed
// spans, d the mean diameter the fluid sees). A bed not known yet (a pour, an image): the
// prescribed speeds only.
double speedEstimate(const CaseConfig& config, const BedShape* bed = nullptr);

// The warning for an estimated speed above 0.1 in lattice units (empty below it).
std::string speedWarning(const CaseConfig& config, double speed);

// The largest lattice density deviation |rho - 1| the case's sides and body force impose: over
// its pressure sides, and the hydrostatic range 3 |g| L along a body force the sides bound.
double densityDeviation(const CaseConfig& config);

// Where single-precision populations (fluid.precision = "single") are not good enough for the
// case, one line each (none in double precision): an expected lattice speed below 1e-5, density
// deviations `density` (lattice units: densityDeviation, or a larger one the run knows) above
// 1e3 times the speed, or a run long enough for the rounding to reach 1e-3 of the velocity
// (the arithmetic in case_validate.cpp and docs/case_keys.md#precision). `speed` [m/s]: the
// expected flow speed (speedEstimate); none where it is 0 (no estimate).
std::vector<std::string> precisionWarnings(const CaseConfig& config, double speed, double density);

// Reads and validates a case file; overrides are "section.key=value" (value in TOML syntax,
// bare words taken as strings), applied before validation. Throws InputError.
CaseConfig loadCase(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from TOML text (tests, fuzzing); `name` stands for the file in messages.
CaseConfig parseCase(const std::string& text, const std::string& name,
                     const std::vector<std::string>& overrides = {});

// The whole resolved case, defaults and derived values included, as TOML.
std::string toToml(const CaseConfig& config);
// One section of it ("tracer": [tracer] and its [tracer.*] tables), as TOML lines: what a phase's
// checkpoint records of the keys it ran with.
std::string tomlSection(const CaseConfig& config, const std::string& section);

}  // namespace lbdem::coupling
