#include "quasi_steady_leach.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "conserving_carrier.h"

namespace lbdem::leach {

namespace {

// state(): the leach's point and the last step's length (kStateHead values), then per particle
// its radius, initial radius, core radius, surface concentration and molar density.
constexpr std::size_t kStateHead = 11;

// What is left of a core below this fraction of its mineral is a remnant (advance()).
constexpr double kRemnant = 1e-6;

void requirePositive(const char* name, double value) {
  if (std::isfinite(value) && value > 0.0) return;
  throw std::invalid_argument(std::string("QuasiSteadyLeach: ") + name +
                              " must be positive and finite, got " + std::to_string(value));
}

lbm::Side onlySide(const std::array<lbm::TransportSide, lbm::kSides>& sides,
                   lbm::TransportSideType type, const char* what) {
  int found = -1;
  for (int s = 0; s < lbm::kSides; ++s) {
    if (sides[std::size_t(s)].type != type) continue;
    if (found >= 0) {
      throw std::invalid_argument(std::string("QuasiSteadyLeach: more than one ") + what);
    }
    found = s;
  }
  if (found < 0) throw std::invalid_argument(std::string("QuasiSteadyLeach: no ") + what);
  return lbm::Side(found);
}

std::array<int, 3> blockSize(const lbm::Decomposition& d) {
  const lbm::Box& box = d.local();
  return {box.nx, box.ny, box.nz};
}

// A block's sides: the domain's, those facing another rank's block made Neighbour sides; a
// periodic axis this block spans alone stays Periodic (the lattice wraps it itself, to the same
// bits as an exchange with itself, without the messages: 4x faster on the tests' small beds).
template <class L>
lbm::TransportParameters soluteParameters(const lbm::Decomposition& d,
                                          const std::array<lbm::TransportSide, lbm::kSides>& sides,
                                          double diffusivity, const LeachSettings& s) {
  lbm::TransportParameters p;
  p.diffusivity = diffusivity * s.dt / (s.dx * s.dx);
  p.sides = sides;
  lbm::markNeighbourSides(d, p.sides);
  for (int side = 0; side < lbm::kSides; ++side) {
    if (d.neighbour(lbm::Side(side)) == d.rank())
      p.sides[std::size_t(side)] = sides[std::size_t(side)];
  }
  p.precision = s.precision;
  return p;
}

}  // namespace

template <class L>
QuasiSteadyLeach<L>::QuasiSteadyLeach(const lbm::Decomposition& d,
                                      const std::array<lbm::TransportSide, lbm::kSides>& sides,
                                      std::array<std::vector<double>, D> velocity,
                                      std::vector<LatticeParticle> particles,
                                      std::vector<LeachingParticle> states, const LeachingLaw& law,
                                      const LeachSettings& settings,
                                      const std::vector<std::uint8_t>& walls)
    : d_(d),
      inlet_(onlySide(sides, lbm::TransportSideType::Concentration, "inlet (Concentration side)")),
      outlet_(onlySide(sides, lbm::TransportSideType::Outflow, "outlet (Outflow side)")),
      law_(law),
      settings_(settings),
      lattice_(std::move(particles)),
      states_(std::move(states)),
      reagent_(blockSize(d), soluteParameters<L>(d, sides, settings.reagentDiffusivity, settings)),
      product_(blockSize(d), soluteParameters<L>(d, sides, settings.productDiffusivity, settings)),
      exchange_(d) {
  requirePositive("dx", settings.dx);
  requirePositive("dt", settings.dt);
  requirePositive("inletReagent", settings.inletReagent);
  requirePositive("productPerMineral", settings.productPerMineral);
  requirePositive("conversionStep", settings.conversionStep);
  requirePositive("steadyTolerance", settings.steadyTolerance);
  if (settings.window < 1) throw std::invalid_argument("QuasiSteadyLeach: window below 1");
  if (lattice_.size() != states_.size()) {
    throw std::invalid_argument("QuasiSteadyLeach: not one state per particle");
  }
  const lbm::Box& box = d.local();
  LatticeBlock block;
  for (int a = 0; a < 3; ++a) {
    block.origin[std::size_t(a)] = a < D ? box.start(a) : 0;
    block.size[std::size_t(a)] = a < D ? box.size(a) : 1;
    block.global[std::size_t(a)] = a < D ? d.globalSize(a) : 1;
    block.periodic[std::size_t(a)] = a < D && d.periodicAxis(a);
  }
  surfaces_ = particleSurfaces<L>(block, lattice_);
  if (!walls.empty()) {
    if (walls.size() != surfaces_.solid.size()) {
      throw std::invalid_argument("QuasiSteadyLeach: walls of another size than the block");
    }
    // A wall node is no particle's surface: its links leave the sinks.
    for (std::size_t p = 0; p < surfaces_.nodes.size(); ++p) {
      auto& nodes = surfaces_.nodes[p];
      for (const SurfaceNode& s : nodes) {
        if (walls[s.node]) surfaces_.links[p] -= s.links;
      }
      nodes.erase(std::remove_if(nodes.begin(), nodes.end(),
                                 [&](const SurfaceNode& s) { return walls[s.node] != 0; }),
                  nodes.end());
    }
    for (std::size_t k = 0; k < walls.size(); ++k) surfaces_.solid[k] |= walls[k];
  }
  fitCarrier(sides, velocity);
  std::vector<double> links(surfaces_.links.begin(), surfaces_.links.end());
  sumOverRanks(links.data(), int(links.size()));
  totalLinks_.assign(links.size(), 0);
  for (std::size_t p = 0; p < links.size(); ++p) totalLinks_[p] = std::lround(links[p]);
  for (auto* s : {&reagent_, &product_}) {
    s->setVelocity(velocity);
    s->setSolid(surfaces_.solid);
    exchange_.shareSolid(*s);
  }
  if (d.touches(inlet_)) {
    reagent_.setSideConcentration(inlet_, settings.inletReagent);
    product_.setSideConcentration(inlet_, 0.0);
  }
  // The flow out through the outlet's fluid nodes: the outward velocity summed over its face.
  if (d.touches(outlet_)) {
    const int axis = lbm::axisOf(outlet_), end = lbm::endOf(outlet_);
    const int at = end > 0 ? box.size(axis) - 1 : 0;
    for (int z = 0; z < box.nz; ++z) {
      for (int y = 0; y < box.ny; ++y) {
        for (int x = 0; x < box.nx; ++x) {
          const int c[3] = {x, y, z};
          if (c[axis] != at) continue;
          const std::size_t k = reagent_.node(x, y, z);
          if (!surfaces_.solid[k]) outletFlow_ += end * velocity[std::size_t(axis)][k];
        }
      }
    }
  }
  sumOverRanks(&outletFlow_, 1);
  if (!(outletFlow_ > 0.0)) {
    throw std::invalid_argument("QuasiSteadyLeach: no flow leaves through the outlet");
  }
  for (const LeachingParticle& p : states_) {
    LeachingParticle whole = p;
    whole.radius = whole.coreRadius = p.initialRadius;
    initialMineralOf_.push_back(law_.mineralHeld(whole));
    initialMineral_ += law_.mineralHeld(p);
  }
  surfaceReagent_.assign(states_.size(), 0.0);
}

template <class L>
double QuasiSteadyLeach<L>::available(std::size_t p) const {
  const LeachingParticle& q = states_[p];
  const double floor = settings_.floorRadius;
  const double below = floor > 0.0 ? law_.mineralHeld({floor, floor, floor, q.molarDensity}) : 0.0;
  return std::max(0.0, law_.mineralHeld(q) - below);
}

template <class L>
void QuasiSteadyLeach<L>::fitCarrier(const std::array<lbm::TransportSide, lbm::kSides>& sides,
                                     std::array<std::vector<double>, D>& velocity) {
  // On the whole lattice, on rank 0 (conservingCarrier is serial: every split gets the same
  // carrier to the bit), each block's part handed back.
  const lbm::Box& box = d_.local();
  CarrierLattice whole;
  whole.dimension = D;
  for (int a = 0; a < D; ++a) {
    whole.n[std::size_t(a)] = d_.globalSize(a);
    whole.periodic[std::size_t(a)] = d_.periodicAxis(a);
  }
  for (int side = 0; side < lbm::kSides; ++side) {
    const auto type = sides[std::size_t(side)].type;
    whole.open[std::size_t(side)] =
        type == lbm::TransportSideType::Concentration || type == lbm::TransportSideType::Outflow;
  }
  whole.keepFlowThrough = int(outlet_);
  const std::size_t nodes = std::size_t(d_.globalCells());
  std::vector<double> solid(surfaces_.solid.begin(), surfaces_.solid.end());
  solid = d_.gather(solid);
  std::vector<std::vector<double>> u(D);
  for (int a = 0; a < D; ++a) u[std::size_t(a)] = d_.gather(velocity[std::size_t(a)]);
  double fit[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  std::string failure;
  if (d_.rank() == 0) {
    std::vector<std::uint8_t> mask(nodes);
    for (std::size_t k = 0; k < nodes; ++k) mask[k] = solid[k] != 0.0;
    try {
      const CarrierFit f = conservingCarrier(whole, mask, u);
      fit[0] = f.before;
      fit[1] = f.after;
      fit[2] = f.iterations;
      fit[3] = f.speedBefore;
      fit[4] = f.speedAfter;
    } catch (const std::runtime_error& e) {
      failure = e.what();
      fit[2] = -1.0;
    }
  }
  if (d_.size() > 1) MPI_Bcast(fit, 5, MPI_DOUBLE, 0, d_.comm());
  if (fit[2] < 0.0) {
    throw std::runtime_error(d_.rank() == 0 ? failure : "conservingCarrier failed on rank 0");
  }
  carrierFit_.before = fit[0];
  carrierFit_.after = fit[1];
  carrierFit_.iterations = int(fit[2]);
  carrierFit_.speedBefore = fit[3];
  carrierFit_.speedAfter = fit[4];
  // Each block's part from rank 0, its D components one after another, x fastest: no rank but
  // the first holds the whole lattice.
  const int nx = d_.globalNx(), ny = d_.globalNy();
  auto pack = [&](const int* b, std::vector<double>& out) {
    out.clear();
    for (int a = 0; a < D; ++a)
      for (int z = b[2]; z < b[2] + b[5]; ++z)
        for (int y = b[1]; y < b[1] + b[4]; ++y)
          for (int x = b[0]; x < b[0] + b[3]; ++x)
            out.push_back(u[std::size_t(
                a)][std::size_t(x) + std::size_t(nx) * (std::size_t(y) + std::size_t(ny) * z)]);
  };
  const int mine[6] = {box.x0, box.y0, box.z0, box.nx, box.ny, box.nz};
  std::vector<double> part;
  if (d_.size() > 1) {
    std::vector<int> boxes(d_.rank() == 0 ? 6 * std::size_t(d_.size()) : 0);
    MPI_Gather(mine, 6, MPI_INT, boxes.data(), 6, MPI_INT, 0, d_.comm());
    if (d_.rank() == 0) {
      for (int r = 1; r < d_.size(); ++r) {
        pack(boxes.data() + 6 * r, part);
        MPI_Send(part.data(), int(part.size()), MPI_DOUBLE, r, 0, d_.comm());
      }
    } else {
      part.resize(std::size_t(D) * std::size_t(box.cells()));
      MPI_Recv(part.data(), int(part.size()), MPI_DOUBLE, 0, 0, d_.comm(), MPI_STATUS_IGNORE);
    }
  }
  if (d_.rank() == 0) pack(mine, part);
  const std::size_t cells = std::size_t(box.cells());
  for (int a = 0; a < D; ++a) {
    std::copy(part.begin() + std::ptrdiff_t(std::size_t(a) * cells),
              part.begin() + std::ptrdiff_t(std::size_t(a + 1) * cells),
              velocity[std::size_t(a)].begin());
  }
}

template <class L>
void QuasiSteadyLeach<L>::sumOverRanks(double* values, int count) const {
  if (d_.size() == 1 || count == 0) return;
  const MPI_Comm comm = d_.comm();
  std::vector<double> total(std::size_t(count), 0.0);
  MPI_Reduce(values, total.data(), count, MPI_DOUBLE, MPI_SUM, 0, comm);
  if (d_.rank() == 0) std::copy(total.begin(), total.end(), values);
  MPI_Bcast(values, count, MPI_DOUBLE, 0, comm);
}

template <class L>
double QuasiSteadyLeach<L>::perStep(double perSecond) const {
  return perSecond * settings_.dt / std::pow(settings_.dx, D);
}

template <class L>
long QuasiSteadyLeach<L>::settle(lbm::AdvectionDiffusion<L>& lattice, Rates& rates) {
  Rates last;
  long steps = 0;
  for (;;) {
    // The counts are running sums over the whole leach, compensated (total and lost bits, the
    // sum being total - lost): a window's part is the difference of the totals (exact, the two
    // being close) less that of the lost bits, to eps of the window's own, not of the running
    // sum's, so that no decision rests on the round-off of sums that grow over the leach.
    const auto sides0 = lattice.sideCounts();
    const auto reactions0 = lattice.reactionCounts();
    for (int t = 0; t < settings_.window; ++t) exchange_.step(lattice);
    if (afterWindow_) afterWindow_();
    steps += settings_.window;
    const auto sides1 = lattice.sideCounts();
    const auto reactions1 = lattice.reactionCounts();
    const std::size_t k = lbm::kSides;
    auto part = [](double total0, double lost0, double total1, double lost1) {
      return (total1 - total0) - (lost1 - lost0);
    };
    auto sideIn = [&](lbm::Side s) {  // in and out through side s over the window
      const std::size_t i = std::size_t(s);
      return std::array<double, 2>{
          part(sides0[i], sides0[2 * k + i], sides1[i], sides1[2 * k + i]),
          part(sides0[k + i], sides0[3 * k + i], sides1[k + i], sides1[3 * k + i])};
    };
    const auto atInlet = sideIn(inlet_), atOutlet = sideIn(outlet_);
    const double w = settings_.window;
    // Net through the inlet and through the outlet (the solver counts each side both ways).
    double window[4] = {(atInlet[0] - atInlet[1]) / w, (atOutlet[1] - atOutlet[0]) / w,
                        part(reactions0[0], reactions0[2], reactions1[0], reactions1[2]) / w,
                        part(reactions0[1], reactions0[3], reactions1[1], reactions1[3]) / w};
    sumOverRanks(window, 4);
    rates = {window[0], window[1], window[2], window[3]};
    const double scale = std::max({std::abs(rates.in), std::abs(rates.out), std::abs(rates.reacted),
                                   std::abs(rates.released), std::numeric_limits<double>::min()});
    const double change = std::max({std::abs(rates.in - last.in), std::abs(rates.out - last.out),
                                    std::abs(rates.reacted - last.reacted),
                                    std::abs(rates.released - last.released)});
    // Steady: the rates hold from one window to the next, and what the lattice holds no longer
    // changes, relative to what reacts (the leach's balance is what reacts: a bed that takes up
    // 1 % of the reagent fed needs its field 100 times closer to steady than the flux through).
    const double reacting = std::max(std::abs(rates.reacted), std::abs(rates.released));
    const double imbalance = std::abs(rates.in - rates.out - rates.reacted + rates.released);
    const double tolerance = settings_.steadyTolerance;
    // The floors: the round-off of a window's parts (a few eps of the largest), and a thousandth
    // of the feed's throughput (the reagent fed per step) for what reacts: a field with almost
    // nothing reacting (the last remnants of cores, or a product lattice washing out once every
    // core is spent) is steady when it changes by less than the tolerance of that (relative to
    // its own vanishing rates it never would be).
    const double floor = 64.0 * std::numeric_limits<double>::epsilon() * scale;
    const double throughput = settings_.inletReagent * outletFlow_;
    if (steps > settings_.window && change <= tolerance * (scale + throughput) + floor &&
        imbalance <= tolerance * std::max(reacting, 1e-3 * throughput) + floor) {
      return steps;
    }
    if (steps >= settings_.maxSolveSteps) {
      throw std::runtime_error("QuasiSteadyLeach: the solute did not settle within " +
                               std::to_string(settings_.maxSolveSteps) + " steps");
    }
    last = rates;
  }
}

template <class L>
LeachPoint QuasiSteadyLeach<L>::advance(double until) {
  const std::size_t count = states_.size();
  const double sigma = law_.mineral().stoichiometry;
  // The reagent's sinks on the cores of now, and its steady field. A core within conversionStep
  // of its end is finishing: no step ends where it runs out (which would give every particle's
  // end a step of its own); where it would run out within a step as long as the last at its
  // last surface concentration, its sink takes what it holds left over that step (the law's
  // uptake averaged over the step: until the core is gone, and none after).
  std::vector<double> uptake(count);
  std::vector<std::uint8_t> finishing(count, 0), remnant(count, 0);
  for (std::size_t p = 0; p < count; ++p) {
    // A remnant (under 1e-6 of what the core held: what a finishing core's last step leaves
    // within its tolerance) takes no reagent from the lattice and dissolves with this step,
    // whatever its length: as a sink it would cap the step at the moment it runs out (a whole
    // steady solve for a millionth of a core). The reagent it would have taken, at most 1e-6 of
    // one core's, is left out of the lattice's balance.
    const double held = available(p);
    remnant[p] = held > 0.0 && held <= kRemnant * initialMineralOf_[p];
    if (remnant[p] || !(held > 0.0)) {
      uptake[p] = 0.0;
      continue;
    }
    uptake[p] = perStep(law_.uptakeRate(states_[p], 1.0));
    finishing[p] = held <= settings_.conversionStep * initialMineralOf_[p];
    if (!finishing[p] || !(lastSpan_ > 0.0) || !(surfaceReagent_[p] > 0.0)) continue;
    const double wanted = law_.uptakeRate(states_[p], surfaceReagent_[p]) * lastSpan_;
    const double left = sigma * held;
    if (wanted > left) uptake[p] *= left / wanted;
  }
  Rates reagent, product;
  long steps = 0;
  double span = 0.0;
  std::vector<double> rate(count, 0.0);  // reagent taken up, mol/s (mol/(s m) in 2D)
  for (int attempt = 0;; ++attempt) {
    const SurfaceSinks sinks = surfaceSinks(surfaces_, uptake, totalLinks_);
    reagent_.setSinks(sinks.sinks);
    steps += settle(reagent_, reagent);
    std::vector<double> taken = particleConsumption(sinks, reagent_.consumed(), count);
    sumOverRanks(taken.data(), int(count));
    // Each particle's surface concentration, and the step: no conversion grows by more than
    // conversionStep, no core (but a finishing one) dissolves more than it holds at the steady
    // uptake.
    span = std::max(until - point_.time, 0.0);
    // The finishing cores' own end: the longest any would take, at the law's uptake, to use up
    // what it holds (the step goes no further, so that their ends are not spread past it).
    double finished = 0.0;
    for (std::size_t p = 0; p < count; ++p) {
      rate[p] = taken[p] / perStep(1.0);
      surfaceReagent_[p] = 0.0;
      if (uptake[p] <= 0.0 || rate[p] <= 0.0) continue;
      const double cs = taken[p] / uptake[p];
      surfaceReagent_[p] = cs;
      // The step dissolves at the steady uptake of its start, which falls as the shell grows:
      // conversionStep bounds what it dissolves too (a fresh core takes up reagent as fast as
      // the reaction lets it, far faster than once a shell has formed).
      span = std::min(span, sigma * settings_.conversionStep * initialMineralOf_[p] / rate[p]);
      if (finishing[p]) {
        finished = std::max(finished, sigma * available(p) / law_.uptakeRate(states_[p], cs));
        continue;
      }
      span = std::min(span, law_.timeToConvert(states_[p], cs, settings_.conversionStep));
      span = std::min(span, sigma * available(p) / rate[p]);
    }
    if (finished > 0.0) span = std::min(span, finished);
    // A finishing core takes over the step what the law takes up at the step's surface
    // concentration, or what it holds where that is less (it runs out within the step): where
    // its sink takes another amount (to 1e-6), the sink is set to take it and the field solved
    // again (from where it is: a few windows); after three tries, the step ends where the
    // first core runs out at the sinks it has.
    bool again = false;
    double runsOut = span;
    for (std::size_t p = 0; p < count; ++p) {
      if (!finishing[p] || !(rate[p] > 0.0)) continue;
      const double need = rate[p] * span, left = sigma * available(p);
      runsOut = std::min(runsOut, left / rate[p]);
      const double target = std::min(left, law_.uptakeRate(states_[p], surfaceReagent_[p]) * span);
      if (std::abs(need - target) <= 1e-6 * target) continue;
      uptake[p] *= target / need;
      again = true;
    }
    if (!again) break;
    if (attempt == 3) {
      span = runsOut;
      break;
    }
  }
  // The cores dissolve what the steady field takes up over the step; the product they release
  // is the product lattice's sources.
  double dissolved = 0.0;
  std::unordered_map<std::size_t, std::size_t> sourceOf;
  std::vector<lbm::NodeRate> sources;
  for (std::size_t p = 0; p < count; ++p) {
    const double amount =
        remnant[p] ? available(p) : std::min(rate[p] * span / sigma, available(p));
    const LeachStep step = law_.dissolve(states_[p], amount);
    dissolved += step.mineralDissolved;
    if (span <= 0.0 || surfaces_.links[p] == 0) continue;
    // Released per solute step, in lattice amounts, shared over the surface by links.
    const double release = perStep(settings_.productPerMineral * step.mineralDissolved / span);
    for (const SurfaceNode& s : surfaces_.nodes[p]) {
      auto [it, added] = sourceOf.try_emplace(s.node, sources.size());
      if (added) sources.push_back({s.node, 0.0});
      sources[it->second].rate += release * double(s.links) / double(totalLinks_[p]);
    }
  }
  product_.setSources(sources);
  steps += settle(product_, product);
  point_.time += span;
  lastSpan_ = span;
  point_.mineralDissolved += dissolved;
  point_.extraction = initialMineral_ > 0.0 ? point_.mineralDissolved / initialMineral_ : 0.0;
  point_.effluentReagent = reagent.out / outletFlow_;
  point_.effluentProduct = product.out / outletFlow_;
  point_.reagentIn += reagent.in / perStep(1.0) * span;
  point_.reagentOut += reagent.out / perStep(1.0) * span;
  point_.productOut += product.out / perStep(1.0) * span;
  point_.productIn += product.in / perStep(1.0) * span;
  point_.solveSteps = steps;
  return point_;
}

template <class L>
std::vector<double> QuasiSteadyLeach<L>::state() const {
  const LeachPoint& p = point_;
  std::vector<double> s = {
      p.time,       p.extraction, p.effluentReagent, p.effluentProduct,  p.reagentIn,
      p.reagentOut, p.productOut, p.productIn,       p.mineralDissolved, double(p.solveSteps),
      lastSpan_};
  for (std::size_t k = 0; k < states_.size(); ++k) {
    const LeachingParticle& q = states_[k];
    s.insert(s.end(),
             {q.radius, q.initialRadius, q.coreRadius, surfaceReagent_[k], q.molarDensity});
  }
  return s;
}

template <class L>
void QuasiSteadyLeach<L>::restore(const std::vector<double>& state,
                                  const std::vector<double>& reagentPopulations,
                                  const std::vector<double>& productPopulations,
                                  const std::vector<double>& counts) {
  // Five values per particle; a checkpoint written before the particles had their own molar
  // density holds four (the law's for every particle).
  const std::size_t n = states_.size();
  const std::size_t per = state.size() == kStateHead + 4 * n && n > 0 ? 4 : 5;
  if (state.size() != kStateHead + per * n || counts.size() != 2 * kCountsPerLattice) {
    throw std::invalid_argument("QuasiSteadyLeach::restore: a state of another leach");
  }
  LeachPoint& p = point_;
  p.time = state[0];
  p.extraction = state[1];
  p.effluentReagent = state[2];
  p.effluentProduct = state[3];
  p.reagentIn = state[4];
  p.reagentOut = state[5];
  p.productOut = state[6];
  p.productIn = state[7];
  p.mineralDissolved = state[8];
  p.solveSteps = long(state[9]);
  lastSpan_ = state[10];
  unpackParticles(state, per, states_, surfaceReagent_);
  auto put = [&](lbm::AdvectionDiffusion<L>& lattice, const std::vector<double>& populations,
                 const double* c) {
    std::array<double, 4 * lbm::kSides> sides{};
    std::copy(c, c + sides.size(), sides.begin());
    lattice.restore(populations, sides, long(c[4 * lbm::kSides + 4]));
    lattice.restoreReactionCounts({c[4 * lbm::kSides], c[4 * lbm::kSides + 1],
                                   c[4 * lbm::kSides + 2], c[4 * lbm::kSides + 3]});
  };
  put(reagent_, reagentPopulations, counts.data());
  put(product_, productPopulations, counts.data() + kCountsPerLattice);
}

template <class L>
void QuasiSteadyLeach<L>::unpackParticles(const std::vector<double>& state, std::size_t per,
                                          std::vector<LeachingParticle>& states,
                                          std::vector<double>& surface) {
  const std::size_t n = (state.size() - kStateHead) / per;
  states.resize(n);
  surface.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double* q = state.data() + kStateHead + per * k;
    states[k] = {q[0], q[1], q[2], per == 5 ? q[4] : 0.0};
    surface[k] = q[3];
  }
}

template <class L>
std::vector<LeachingParticle> QuasiSteadyLeach<L>::statesIn(const std::vector<double>& state) {
  if (state.size() < kStateHead || (state.size() - kStateHead) % 5 != 0) {
    throw std::invalid_argument("QuasiSteadyLeach::statesIn: a state of another leach");
  }
  std::vector<LeachingParticle> out;
  std::vector<double> surface;
  unpackParticles(state, 5, out, surface);
  return out;
}

template <class L>
void QuasiSteadyLeach<L>::continueFrom(const LeachPoint& point, double initialMineral,
                                       double lastSpan, const std::vector<double>& surfaceReagent) {
  if (surfaceReagent.size() != states_.size()) {
    throw std::invalid_argument("QuasiSteadyLeach::continueFrom: another count of particles");
  }
  point_ = point;
  point_.solveSteps = 0;
  initialMineral_ = initialMineral;
  lastSpan_ = lastSpan;
  surfaceReagent_ = surfaceReagent;
}

template class QuasiSteadyLeach<lbm::D2Q5>;
template class QuasiSteadyLeach<lbm::D3Q7>;

}  // namespace lbdem::leach
