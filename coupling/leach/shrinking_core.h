#pragma once
// The leach of one particle: how fast a mineral held in it dissolves in a reagent whose
// concentration at its outer surface the caller gives (Levenspiel, Chemical Reaction Engineering,
// 3rd ed., ch. 25). SI throughout: m, s, mol, mol/m^3 (this model lives on the driver side, not in
// lattice units). The external film is resolved by the lattice elsewhere and is not modelled here.
//
// A particle of outer radius R holds mineral B at molar density rhoB (mol per m^3 of particle).
// The reagent A, at concentration Cs on the outer surface, reacts with B at the surface of the
// unreacted core (radius rc) with a first-order rate constant k (m/s), sigma mol of A per mol of
// B. Two models:
// - ShrinkingCore: R stays; A diffuses to the core through the reacted shell (effective
//   diffusivity De, m^2/s), shell diffusion and reaction in series. With w(rc) the shell's
//   resistance times the core's area per unit area, the reagent taken up is
//     NA = area(rc) Cs / (1/k + w(rc)/De),
//   area = 4 pi rc^2 and w = rc (R - rc) / R for a sphere (NA = 4 pi Cs / [(1/rc - 1/R)/De +
//   1/(k rc^2)]), area = 2 pi rc and w = rc ln(R / rc) for a cylinder, per metre of its length (a
//   disk of a 2D run; NA = 2 pi Cs / [ln(R/rc)/De + 1/(k rc)]). The core shrinks as
//   NA / sigma = -rhoB d(volume(rc))/dt, that is drc/dt = -Cs / (sigma rhoB (1/k + w(rc)/De)).
// - ShrinkingParticle: no product layer; the particle itself is the core (R = rc) and shrinks
//   under the surface reaction alone: drc/dt = -k Cs / (sigma rhoB), the shrinking core with
//   De -> infinity.
// The conversion is X = 1 - (rc/R0)^3 (sphere) or 1 - (rc/R0)^2 (cylinder), R0 the initial radius.
//
// At constant Cs the time to shrink the core from R to rc is (xi = rc/R)
//   sphere:   t = tau_r (1 - xi) + tau_d (1 - 3 xi^2 + 2 xi^3),
//             tau_r = sigma rhoB R / (k Cs), tau_d = sigma rhoB R^2 / (6 De Cs);
//   cylinder: t = tau_r (1 - xi) + tau_d (1 - xi^2 + xi^2 ln xi^2),
//             tau_r = sigma rhoB R / (k Cs), tau_d = sigma rhoB R^2 / (4 De Cs);
// (1 - xi = 1 - (1-X)^(1/3) or 1 - (1-X)^(1/2)). A step holds Cs constant (the caller's
// quasi-steady scheme), so advance() moves the core exactly along this closed form: it solves
// t(rc1) - t(rc0) = dt for the radius the core shrinks by, written as the integral of the
// resistance over [rc1, rc0] (no difference of two large times, whose round-off would swamp a
// short step), by safeguarded Newton to a relative 1e-15 (2 to 4 iterations); what a step can
// resolve is then the stored radius's eps R (a step that moves the core by 1e-12 R is right to
// about 1e-4 of itself; timeToConvert sizes steps that are not). The mineral it reports
// dissolved is rhoB times the volume between the radii it stores, and the reagent consumed sigma
// times that: the particle's mineral changes by what the steps report, to round-off.

namespace lbdem::leach {

enum class Geometry {
  Sphere,    // 3D runs; amounts in mol, rates in mol/s
  Cylinder,  // 2D runs: a disk is a cylinder of unit length along z; per metre of it
};

enum class ParticleModel {
  ShrinkingCore,      // fixed outer radius, reacted shell, shell diffusion and reaction in series
  ShrinkingParticle,  // no shell: the particle shrinks with its core, reaction-controlled
};

struct MineralProperties {
  double molarDensity = 0.0;      // rhoB: mol of mineral per m^3 of particle, > 0
  double stoichiometry = 1.0;     // sigma: mol of reagent consumed per mol of mineral, > 0
  double rateConstant = 0.0;      // k: first-order surface rate constant, m/s, > 0
  double shellDiffusivity = 0.0;  // De: in the reacted shell, m^2/s, > 0 (ShrinkingCore only)
};

// One particle's state. 0 <= coreRadius <= radius <= initialRadius. ShrinkingCore keeps radius
// at initialRadius; ShrinkingParticle keeps radius equal to coreRadius.
struct LeachingParticle {
  double radius = 0.0;         // outer radius R, m
  double initialRadius = 0.0;  // R0, m: what the conversion is measured against
  double coreRadius = 0.0;     // rc, m: the unreacted core, which holds all the mineral left
  // rhoB of this particle, mol/m^3 (a bed whose grade varies from particle to particle); 0: the
  // law's MineralProperties::molarDensity.
  double molarDensity = 0.0;
};

// What one advance() did: reagentConsumed = stoichiometry * mineralDissolved.
struct LeachStep {
  double mineralDissolved = 0.0;  // mol (mol/m for Cylinder), >= 0
  double reagentConsumed = 0.0;   // mol (mol/m for Cylinder), >= 0
};

// The leaching law of one geometry and particle model. Immutable; its members do not change the
// particle except advance().
class LeachingLaw {
 public:
  // Throws std::invalid_argument, its message naming the parameter and its value, for a
  // non-positive or non-finite molarDensity, stoichiometry, rateConstant or (ShrinkingCore only)
  // shellDiffusivity.
  LeachingLaw(Geometry geometry, ParticleModel model, const MineralProperties& mineral);

  Geometry geometry() const { return geometry_; }
  ParticleModel model() const { return model_; }
  const MineralProperties& mineral() const { return mineral_; }

  // An unleached particle of this radius (m): X = 0, with its own molar density (mol/m^3; 0: the
  // law's). Throws std::invalid_argument for a non-positive or non-finite radius, or a negative
  // or non-finite molar density.
  static LeachingParticle fresh(double radius, double molarDensity = 0.0);

  // X = 1 - (rc/R0)^3 (sphere) or 1 - (rc/R0)^2 (cylinder), in [0, 1].
  double conversion(const LeachingParticle& p) const;
  // The mineral the core holds: rhoB times its volume, mol (mol/m for Cylinder).
  double mineralHeld(const LeachingParticle& p) const;
  // The reagent the particle takes up at this instant with cs (mol/m^3) on its surface: NA above,
  // mol/s (mol/(s m) for Cylinder), the sink the lattice applies; 0 for cs <= 0 or no core left.
  double uptakeRate(const LeachingParticle& p, double cs) const;
  // Leaches p for dt seconds at constant cs, exactly (the closed form), and returns what it
  // dissolved and consumed. A core used up within dt stops at rc = 0 and the step reports only
  // what was left. cs <= 0 (or dt = 0) changes nothing. Throws std::invalid_argument for a
  // negative or non-finite dt.
  LeachStep advance(LeachingParticle& p, double cs, double dt) const;
  // Dissolves `mineral` mol (mol/m for Cylinder) of p's core, or what is left of it, and returns
  // what it dissolved and consumed: the step of a scheme that takes the consumption from
  // elsewhere (the lattice's uptake over a quasi-steady step). Throws std::invalid_argument for a
  // negative or non-finite amount.
  LeachStep dissolve(LeachingParticle& p, double mineral) const;
  // The time (s) after which p's conversion has grown by dX at constant cs: the quasi-steady
  // scheme's step control. The time to full conversion when X + dX >= 1 (0 with no core left),
  // infinity for cs <= 0, 0 for dX = 0. Throws std::invalid_argument for a negative or NaN dX.
  double timeToConvert(const LeachingParticle& p, double cs, double dX) const;

 private:
  // The shell's resistance factor w(r) at core radius r under outer radius R (m): 0 for
  // ShrinkingParticle.
  double shellFactor(double r, double R) const;
  // The integral of w over [rc0 - u, rc0] (m^2), without cancellation for small u.
  double shellIntegral(double rc0, double u, double R) const;
  // Cs t / (sigma rhoB) for the core to shrink from rc0 to rc0 - u under outer radius R (m).
  double reducedTime(double rc0, double u, double R) const;
  // Moves p's core to rc1 <= its radius (the outer radius with it for ShrinkingParticle) and
  // returns what that dissolved and consumed: the volume between the radii, stored as they are.
  LeachStep shrinkCore(LeachingParticle& p, double rc1) const;
  // rhoB times the volume between core radii rc1 <= rc0 (mol, mol/m for Cylinder).
  double mineralBetween(double rhoB, double rc0, double rc1) const;
  // p's molar density: its own, or the mineral's.
  double molarDensityOf(const LeachingParticle& p) const {
    return p.molarDensity > 0.0 ? p.molarDensity : mineral_.molarDensity;
  }

  Geometry geometry_;
  ParticleModel model_;
  MineralProperties mineral_;
};

}  // namespace lbdem::leach
