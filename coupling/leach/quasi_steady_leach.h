#pragma once
// The leach of a fixed bed, quasi-steady: a leach lasts days and the reagent and
// product fields settle in minutes, so the leach advances in steps over which the fields are
// held at their steady state on the cores of the step's start.
//
// Each step: the reagent lattice (a solute lattice with the particles' surface sinks,
// particle_surfaces.h, their coefficients from each core's uptake at unit concentration) is
// brought to steady state from its last state; each particle's surface concentration is then
// what its sinks take over its coefficient. The step is as long as lets no particle's conversion
// grow by more than `conversionStep` at that concentration (LeachingLaw::timeToConvert) nor, at
// the step's start's uptake, dissolve more than `conversionStep` of its mineral, and each
// particle dissolves what the steady lattice takes up over it (LeachingLaw::dissolve): the
// reagent that came in minus what went out over the step is, by the lattice's steady balance,
// sigma times the mineral dissolved, to the steady tolerance. The product lattice, with the
// particles' release rates as sources on their surface nodes, is brought to steady state the
// same way and gives the effluent's product. The error of holding the fields over a step is first
// order in it: halving `conversionStep` is the check. A core within conversionStep of its end
// ends no step: where it would run out within a step as long as the last, its sink takes, over
// the step, what it holds left (the law's uptake averaged over the step), so that a bed's
// particles running out one after another do not each take a step (and a steady solve); what
// such a core leaves within the tolerance of that sink (under 1e-6 of its mineral) dissolves
// with the next step, without a sink of its own.
//
// The solute lattices are split over the ranks of the flow's Decomposition (each rank its own
// block, the faces exchanged each step: lbm/transport_exchange.h); every rank holds every
// particle, and what the blocks' sinks took, their flows through the sides and their surfaces'
// links are summed over the ranks (reduced on rank 0 and broadcast, so that every rank takes the
// same decisions). Any split gives the one block's populations; the sums differ from one block's
// in round-off.
//
// SI outside, lattice units inside: the lattice's concentrations are mol/m^3 as they are, its
// amounts per node volume dx^D (per metre of depth in 2D), its step dt seconds. The velocity is
// the flow's, frozen, in lattice units of this step (nodes per step).

#include <array>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "advection_diffusion.h"
#include "conserving_carrier.h"
#include "decomposition.h"
#include "particle_surfaces.h"
#include "shrinking_core.h"
#include "transport_exchange.h"

namespace lbdem::leach {

struct LeachSettings {
  double dx = 0.0;                  // m
  double dt = 0.0;                  // s per solute step
  double reagentDiffusivity = 0.0;  // m^2/s
  double productDiffusivity = 0.0;  // m^2/s
  double inletReagent = 0.0;        // mol/m^3 at the inlet
  double productPerMineral = 1.0;   // mol of product released per mol of mineral dissolved
  double conversionStep = 0.01;     // the most a particle's conversion grows in one step
  // m: a core leaches down to this radius and no further (a shrinking particle leaves the bed
  // there, as fines: leach_run.h); no step takes a core past it. 0: to the end.
  double floorRadius = 0.0;
  // Steady: the rates change by less than this over a window (relative to the largest), and the
  // lattice's holding changes by less than this of what reacts.
  double steadyTolerance = 1e-9;
  int window = 250;                // steps between the checks of steadiness
  long maxSolveSteps = 2'000'000;  // a solve that has not settled by then fails
  lbm::Precision precision = lbm::Precision::Double;
};

// Where the leach stands after a step.
struct LeachPoint {
  double time = 0.0;             // s since the start
  double extraction = 0.0;       // mineral dissolved over the mineral at the start
  double effluentReagent = 0.0;  // mol/m^3, flow-weighted over the outlet, this step's field
  double effluentProduct = 0.0;  // mol/m^3, the same
  double reagentIn = 0.0;        // mol (mol/m in 2D) since the start, at the steady rates
  double reagentOut = 0.0;
  double productOut = 0.0;
  double productIn = 0.0;         // net through the inlet: negative, what diffuses into the feed
  double mineralDissolved = 0.0;  // mol (mol/m in 2D) since the start
  long solveSteps = 0;            // solute steps this leach step took, both lattices
};

template <class L>
class QuasiSteadyLeach {
 public:
  static constexpr int D = L::D;
  // Collective over d's ranks. d: the lattice and its split (it must outlive the leach); sides:
  // the whole domain's (the inlet a Concentration side, set to settings.inletReagent for the
  // reagent and 0 for the product; the outlet an Outflow side; Periodic where d wraps);
  // velocity: per node of this rank's block, lattice units; particles (every one, global node
  // coordinates, lattice units) and their states in SI, in the same order on every rank. Throws
  // std::invalid_argument for non-positive settings, a particle count that does not match, no
  // flow out through the outlet, or sinks the lattice cannot take (surfaceSinks). walls: per
  // node of the block, solid that is not a particle's (the column's wall; empty for none): no
  // particle takes up reagent through a link from a wall node.
  QuasiSteadyLeach(const lbm::Decomposition& d,
                   const std::array<lbm::TransportSide, lbm::kSides>& sides,
                   std::array<std::vector<double>, D> velocity,
                   std::vector<LatticeParticle> particles, std::vector<LeachingParticle> states,
                   const LeachingLaw& law, const LeachSettings& settings,
                   const std::vector<std::uint8_t>& walls = {});

  // One leach step, no longer than up to `until` seconds (the end of the run). Collective.
  // Throws std::runtime_error when a lattice does not settle within maxSolveSteps.
  LeachPoint advance(double until);
  // Called after every window of solute steps (the run's thread governor).
  void setAfterWindow(std::function<void()> afterWindow) { afterWindow_ = std::move(afterWindow); }
  const LeachPoint& point() const { return point_; }
  const std::vector<LeachingParticle>& particles() const { return states_; }
  const LeachingLaw& law() const { return law_; }
  double initialMineral() const { return initialMineral_; }
  // The steady fields of the last step, this rank's block (mol/m^3 per node, 0 at the solid).
  std::vector<double> reagentField() const { return reagent_.concentration(); }
  std::vector<double> productField() const { return product_.concentration(); }
  // Each particle's surface concentration in the last step (mol/m^3; 0 before the first and
  // for a particle with no core left or no surface on the lattice).
  const std::vector<double>& surfaceReagent() const { return surfaceReagent_; }
  // The flow out through the outlet, node volumes per solute step, summed over the ranks.
  double outletFlow() const { return outletFlow_; }
  // How far the flow's velocity was from conserving volume on the solute's nodes, and after the
  // fit that makes it (conserving_carrier.h): the carrier both lattices use.
  const CarrierFit& carrierFit() const { return carrierFit_; }
  double lastSpan() const { return lastSpan_; }  // s, the last step's length (0 before one)

  // A checkpoint's parts: this block's lattices (their populations and counts), and the leach's
  // own state beside them (where it stands, the last step's length, every particle's radii and
  // surface concentration), which restore() puts back with the lattices' so that the leach goes
  // on to the same bits.
  const lbm::AdvectionDiffusion<L>& reagentLattice() const { return reagent_; }
  const lbm::AdvectionDiffusion<L>& productLattice() const { return product_; }
  std::vector<double> state() const;
  // counts: per lattice its sideCounts(), reactionCounts() and step count (4 kSides + 5 values,
  // the reagent's first). Throws std::invalid_argument for parts of another size.
  void restore(const std::vector<double>& state, const std::vector<double>& reagentPopulations,
               const std::vector<double>& productPopulations, const std::vector<double>& counts);
  static constexpr std::size_t kCountsPerLattice = 4 * lbm::kSides + 5;

  // Goes on where an earlier leach of the same particles on another bed stopped (a shrinking
  // particle's bed settled and its flow solved again): its point (time and amounts since the
  // leach began), the mineral the particles held when it began (what the extraction is measured
  // against, the particles gone since included), its last step's length and each particle's
  // surface concentration (this leach's particles, in its order). The lattices start empty.
  // Throws std::invalid_argument for surface concentrations of another count.
  void continueFrom(const LeachPoint& point, double initialMineral, double lastSpan,
                    const std::vector<double>& surfaceReagent);
  // The particles' states a state() holds (a settling bed's leach is rebuilt on them before it
  // restores, so that its particles are the ones it had); the mineral at the start of a leach
  // that has gone on over beds since (continueFrom's), which restore() does not know.
  static std::vector<LeachingParticle> statesIn(const std::vector<double>& state);
  void setInitialMineral(double initialMineral) { initialMineral_ = initialMineral; }

 private:
  // What crossed a lattice per step, averaged over the last window of settle(): in through the
  // inlet and out through the outlet (each net of what crossed it the other way), what reacted
  // and what was released.
  struct Rates {
    double in = 0, out = 0, reacted = 0, released = 0;
  };
  // Steps `lattice` in windows until its rates change by less than the tolerance from one window
  // to the next (relative to the largest of them); returns the steps taken.
  long settle(lbm::AdvectionDiffusion<L>& lattice, Rates& rates);
  // The velocity made to conserve volume on the solute's nodes (conservingCarrier), fitted on
  // rank 0 over the whole lattice. Collective.
  void fitCarrier(const std::array<lbm::TransportSide, lbm::kSides>& sides,
                  std::array<std::vector<double>, D>& velocity);
  // Sums over the ranks, the same on every rank (rank 0's reduction, broadcast).
  void sumOverRanks(double* values, int count) const;
  // The particles of a state() with `per` values each (5; 4 in a checkpoint written before the
  // particles had their own molar density): their states and surface concentrations.
  static void unpackParticles(const std::vector<double>& state, std::size_t per,
                              std::vector<LeachingParticle>& states, std::vector<double>& surface);
  // The mineral particle p can still dissolve: what its core holds above the floor radius's.
  double available(std::size_t p) const;
  // An SI rate (mol/s; mol/(s m) in 2D, or m^3/s and m^2/s for a coefficient) as lattice
  // amounts (node volumes x mol/m^3) per solute step: x dt / dx^D; its inverse divides by
  // perStep(1).
  double perStep(double perSecond) const;

  const lbm::Decomposition& d_;
  lbm::Side inlet_, outlet_;
  LeachingLaw law_;
  LeachSettings settings_;
  std::vector<LatticeParticle> lattice_;
  std::vector<LeachingParticle> states_;
  ParticleSurfaces surfaces_;
  std::vector<long> totalLinks_;  // each particle's links over every block
  lbm::AdvectionDiffusion<L> reagent_, product_;
  lbm::TransportExchange<L> exchange_;
  std::vector<double> surfaceReagent_;
  double lastSpan_ = 0.0;  // s, the last step's
  std::function<void()> afterWindow_;
  double outletFlow_ = 0.0;  // node volumes per step through the outlet
  CarrierFit carrierFit_;
  double initialMineral_ = 0.0;
  std::vector<double> initialMineralOf_;  // each particle's mineral at X = 0
  LeachPoint point_;
};

extern template class QuasiSteadyLeach<lbm::D2Q5>;
extern template class QuasiSteadyLeach<lbm::D3Q7>;

}  // namespace lbdem::leach
