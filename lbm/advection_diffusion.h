#pragma once
// A passive solute (a tracer) carried by the flow: the advection-diffusion equation
//   dC/dt + div(C u) = div(D grad C)
// by a two-relaxation-time lattice Boltzmann scheme on D2Q5 or D3Q7 (transport_descriptor.h),
// with the carrier's velocity u given per node (the fluid solver's, in lattice units).
//
// The scheme (Ginzburg 2005, Adv. Water Resour. 28, 1171): populations g_i, C = sum g_i;
// equilibrium g_i^eq = w_i C (1 + c_i.u / cs2) + C (u_a^2 / 2 on the links along axis a, minus
// sum_a u_a^2 at rest), whose second moment C (cs2 I + diag(u u)) cancels the -(tau- - 1/2) u u
// numerical diffusion of the linear equilibrium along the axes (a D2Q5 / D3Q7 lattice has no
// links to cancel its off-diagonal part: a flow oblique to the axes keeps -(tau- - 1/2) u_x u_y
// there). The antisymmetric parts relax with tau- = D / cs2 + 1/2, which sets the diffusivity; the
// symmetric parts with tau+ from the "magic" product Lambda = (tau+ - 1/2)(tau- - 1/2), 1/4 by
// default (stable for any D; Lambda = 1/6 makes pure diffusion fourth-order).
//
// Solid nodes (the covered cells of a bed: a mask the caller sets, for example eps >= 1/2) hold no
// solute; a link from a fluid node into a solid node bounces back (g_-i(x, t + 1) = g_i*(x, t)),
// which makes the flux through the solid surface zero and conserves the solute exactly. Sides:
// periodic, zero flux (bounce-back), a prescribed concentration (the incoming populations at the
// equilibrium of that concentration and the node's velocity) or an outflow (the incoming
// populations copied from the node's own outgoing ones: zero gradient to first order; none
// where the carrier points back in through the side, whose fluid brings no solute, or where the
// next node inwards is solid, whose bounce-back already returns that population). The
// solute that crosses the open sides is counted per side, so that the mass held changes by what
// came in minus what went out, to round-off.
//
// One block of a lattice split over ranks (OpenMP threads share its nodes; the results do not
// depend on their number), lattice units throughout; nodes x + nx (y + ny z). A side that faces
// another block (a Neighbour side, also a periodic axis wrapped through the communicator) takes
// its incoming populations from that block's face: D2Q5 and D3Q7 link only face neighbours, so
// one value per face node crosses it per step, handed over between collide() and stream()
// (transport_exchange.h does it over MPI). A single block with no Neighbour side steps alone.
//
// Precision (TransportParameters::precision, precision.h): Double stores the populations as
// 64-bit numbers; Single stores g_i itself (no shift) as 32-bit ones, the update loading them
// into double, colliding and streaming in double and rounding each population once, when it is
// stored. Unlike the fluid's f_i, which stay near w_i and keep their information in a small
// departure from it (hence the fluid's f_i - w_i), a concentration runs from 0 to the inlet's
// over a run and its tails matter (a breakthrough curve's first and last arrivals): stored as
// it is, every g_i keeps 24 bits relative to its own value, down to C = 0, where a shift by
// w_i C_ref would leave an error of 2^-24 w_i C_ref on a tail of any smallness (and solid
// nodes, 0, would no longer be 0). The rounding changes the solute held by at most 2^-24 of it
// per step (were every population rounded the same way by its most; tests/lbm measure 0.1 to 7
// % of that, most in nearly uniform fields, whose values round alike step after step), what
// enters through an open side is counted as it is stored, and the faces between blocks cross
// in double and are rounded where they are stored, as a single block rounds what it pulls (the
// same bits). One implementation serves both, templated on the storage type; the double path's
// results are those it had before single precision existed.

#include <array>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "decomposition.h"
#include "precision.h"
#include "transport_descriptor.h"

namespace lbdem::lbm {

enum class TransportSideType { Periodic, ZeroFlux, Concentration, Outflow, Neighbour };

struct TransportSide {
  TransportSideType type = TransportSideType::ZeroFlux;
  double concentration = 0.0;  // Concentration sides
};

struct TransportParameters {
  double diffusivity = 0.0;                   // D in lattice units (dx^2 / dt), > 0
  double magic = 0.25;                        // Lambda = (tau+ - 1/2)(tau- - 1/2), > 0
  std::array<TransportSide, kSides> sides{};  // indexed by Side; periodic in pairs
  Precision precision = Precision::Double;    // how the populations are stored
};

// A reaction at one node (AdvectionDiffusion::setSinks, setSources).
struct NodeRate {
  std::size_t node;  // x + nx (y + ny z)
  double rate;       // sinks: fraction of C per step; sources: solute per step (lattice units)
};

template <class L>
class AdvectionDiffusion {
 public:
  static constexpr int D = L::D;
  static constexpr int Q = L::Q;

  // n: nodes per axis (n[2] = 1 in 2D). Throws std::invalid_argument for a non-positive size,
  // diffusivity or Lambda, or a periodic side whose opposite is not.
  AdvectionDiffusion(std::array<int, 3> n, const TransportParameters& parameters);

  int nx() const { return n_[0]; }
  int ny() const { return n_[1]; }
  int nz() const { return n_[2]; }
  std::size_t nodes() const { return nodes_; }
  std::size_t node(int x, int y, int z = 0) const {
    return std::size_t(x) + std::size_t(n_[0]) * (std::size_t(y) + std::size_t(n_[1]) * z);
  }
  double tauAntisymmetric() const { return tauMinus_; }
  double tauSymmetric() const { return tauPlus_; }
  Precision precision() const { return precision_; }

  // The carrier's velocity, lattice units, one array per component (D of them), per node.
  void setVelocity(std::array<std::vector<double>, D> u);
  // Solid nodes (nonzero): no solute there, bounce-back on the links into them. Sets the
  // concentration at the solid nodes to 0 and clears the reactions (setSinks, setSources: set
  // them after the solid nodes).
  void setSolid(const std::vector<std::uint8_t>& solid);
  // Populations at the equilibrium of c (per node) and the current velocity; 0 on solid nodes.
  void setConcentration(const std::vector<double>& c);
  void setSideConcentration(Side side, double c) { sides_[int(side)].concentration = c; }

  // One collision and streaming step: collide(), then (with Neighbour sides) the faces'
  // exchange, then stream(). collide() collides the nodes of the Neighbour sides' faces only
  // (what leaving() hands over); stream() makes the whole step in one pass over the block, in
  // place: row by row, each row's lines collided into a small ring of rows that stays in cache
  // and the row behind streamed out of it (a pull: each node takes what its neighbours'
  // collisions sent it) over the populations it replaces. OpenMP threads take the rows in
  // contiguous shares.
  void step() {
    react();
    collide();
    stream();
  }
  // The step's reactions alone (step() calls it first; with Neighbour sides call it before
  // collide()).
  void react();
  void collide();
  void stream();

  // Neighbour sides. Face nodes are numbered along the side's two tangential axes (the first
  // fastest, decomposition.h), the same on both blocks of a face. After collide(): the
  // populations that leave through side s, one per face node (0 at solid nodes); before
  // stream(): the buffer for those that enter through s from the neighbour.
  bool facesNeighbour(Side s) const { return sides_[int(s)].type == TransportSideType::Neighbour; }
  std::size_t faceNodes(Side s) const;
  void leaving(Side s, std::vector<double>& out) const;
  std::vector<double>& entering(Side s) { return entering_[int(s)]; }
  // The solid flags of this block's face nodes on side s, and (set once, before stepping) those
  // of the neighbours' faces across every Neighbour side (one per face node; the other sides'
  // entries are not read): a link into a solid node bounces back.
  std::vector<std::uint8_t> faceSolid(Side s) const;
  void setNeighbourSolid(const std::array<std::vector<std::uint8_t>, kSides>& solid);

  // g_i^eq of concentration c at velocity u (D components).
  static double equilibrium(int i, double c, const double* u);

  std::vector<double> concentration() const;
  // Solute held: sum of C over the fluid nodes (lattice units: per node volume 1).
  double mass() const;
  // Solute that came in and went out through each open side (Concentration, Outflow) since the
  // start (lattice units), this block's share.
  const std::array<double, kSides>& inflow() const { return in_; }
  const std::array<double, kSides>& outflow() const { return out_; }
  long stepCount() const { return steps_; }

  // Reactions at fluid nodes (lbm/solute_reactions.cpp), applied at the start of each step, before
  // its collision (operator splitting, first order in time): a first-order sink takes the
  // fraction `rate` of the node's concentration each step (a reagent consumed at a particle's
  // surface: rate = the uptake coefficient's share of the node times dt), a source adds `rate`
  // of solute each step (a product released there). Both act on the populations in proportion to
  // the weights, -w_i rate C and +w_i rate, which change C alone, not its flux. A node may appear
  // once in each list. Throws std::invalid_argument for a node outside the block or solid, a
  // repeated node, or a rate that is negative, not finite or (a sink) above 1/2: an explicit
  // sink above 1/2 per step overshoots (C (1 - rate) with rate near 1 drives the populations
  // negative); a faster reaction needs a shorter step.
  using NodeRate = lbm::NodeRate;
  void setSinks(std::vector<NodeRate> sinks);
  void setSources(std::vector<NodeRate> sources);
  const std::vector<NodeRate>& sinks() const { return sinks_; }
  const std::vector<NodeRate>& sources() const { return sources_; }
  // What the last step's sinks took at each node (in the order of sinks()), as the populations
  // stored it (rounded to the storage type): what a product lattice releases in the same step.
  const std::vector<double>& consumed() const { return consumed_; }
  // Solute the sinks took and the sources added since the start (lattice units; compensated
  // sums), so that mass() = initial + inflow - outflow - reacted + released to round-off.
  double reacted() const { return reacted_; }
  double released() const { return released_; }
  // For a checkpoint: reacted, released and the compensations of their sums; restored after
  // restore().
  std::array<double, 4> reactionCounts() const {
    return {reacted_, released_, reactedLost_, releasedLost_};
  }
  void restoreReactionCounts(const std::array<double, 4>& counts);

  // The state a checkpoint holds beside the velocity and the solid nodes: the populations node
  // by node (Q per node; in single precision the stored floats, exact as doubles), and the
  // solute counted through each side (in, out and the compensations of their sums, kSides each,
  // in that order).
  std::vector<double> populationsByNode() const;
  // The same one direction at a time: values[n] = population i of node n (a checkpoint written
  // without a copy of the lattice).
  void population(int i, double* values) const;
  std::array<double, 4 * kSides> sideCounts() const;
  // Restores what those two returned and the step count, after setVelocity() and setSolid();
  // a state of the same precision to the bit (a double one into a single lattice is rounded).
  // Throws std::invalid_argument for a population array of another size.
  void restore(const std::vector<double>& byNode, const std::array<double, 4 * kSides>& counts,
               long steps);

  // The memory one step moves, per node of the block (bytes): each line of 8 nodes that holds
  // fluid reads its Q populations (8 or 4 bytes each) and D velocity components (single
  // precision) and writes Q populations, and the update reads its description of the line; the
  // lines of solid nodes only are left alone.
  double bytesPerUpdate() const;

 private:
  // The update's description of the block (after setSolid or setNeighbourSolid).
  void describeLines();
  bool walledOnward(int i, int x, int y, int z) const;
  // The node of face index f on side s, and the face index of node (x, y, z).
  std::size_t faceNode(Side s, std::size_t f) const;
  std::size_t faceIndex(Side s, int x, int y, int z) const;
  // Where node (x, y, z) is stored: rows of stride_ values (nx rounded up to 8).
  std::size_t at(std::size_t n) const;
  // The populations as their storage type S (double or float: precision_), and f(populations)
  // called with the one this lattice stores: the branch on the precision is taken once per call,
  // never per node.
  template <class S>
  S* stored() {
    return static_cast<S*>(g_.get());
  }
  template <class S>
  const S* stored() const {
    return static_cast<const S*>(g_.get());
  }
  template <class F>
  decltype(auto) withStored(F&& f) {
    return precision_ == Precision::Single ? f(stored<float>()) : f(stored<double>());
  }
  template <class F>
  decltype(auto) withStored(F&& f) const {
    return precision_ == Precision::Single ? f(stored<float>()) : f(stored<double>());
  }
  // Collides virtual row v (rows below 0 or from rows() up: across a periodic slowest axis, or
  // none) into a row of the ring (double, in either precision); streams row r from the ring back
  // into the populations, rounded to S; stream() for storage type S.
  template <class S>
  void collideRow(double* ring, long v) const;
  template <class S>
  void streamRow(const double* ring, int r, double* in, double* out);
  template <class S>
  void streamStored();
  int rows() const { return n_[1] * n_[2]; }

  std::array<int, 3> n_;
  std::size_t nodes_;
  double tauMinus_, tauPlus_;
  std::array<TransportSide, kSides> sides_;
  Precision precision_;
  std::size_t stride_ = 0;  // values per row (nx rounded up to a multiple of 8)
  std::size_t plane_ = 0;   // values per direction: stride_ x rows (direction-major)
  // The populations before the collision, direction-major (stored<S>()[i * plane_ + at(n)]), as
  // double or float (precision_); 64-byte aligned, 0 at solid nodes and in the rows' padding.
  std::unique_ptr<void, void (*)(void*)> g_{nullptr, std::free};
  std::vector<float> u_;             // the carrier's velocity, u_[a * plane_ + at(n)]
  std::vector<std::uint8_t> solid_;  // per node
  std::array<std::vector<double>, kSides> entering_, leaving_;    // Neighbour sides, per face node
  std::array<std::vector<std::uint8_t>, kSides> neighbourSolid_;  // the same
  // A line of 8 nodes of a row that holds fluid. A plain one (all its nodes fluid, every link
  // pulled from a fluid node of the block) is copied out of the ring; the others choose per lane
  // (bounce-back, 0 at solid nodes and in the padding) and then take their links through the
  // block's sides from fixes_[fixBegin, fixEnd).
  struct Line {
    std::uint16_t line = 0;  // its index in the row
    std::uint8_t fluid = 0;  // lanes of fluid nodes
    std::uint8_t plain = 0;  // nothing but pulls
    std::uint32_t fixBegin = 0, fixEnd = 0;
    std::uint8_t bounce[Q - 1] = {};  // per moving direction i (at i - 1): lanes that bounce back
  };
  // A link that enters through an open or Neighbour side: lane x of its row, direction i, side.
  struct Fix {
    std::uint32_t x;
    std::uint8_t i, side;
    std::uint32_t face;  // the face index of the node on that side
    // The node the entering population streams on to, x + c_i, is solid (or behind a zero-flux
    // side): what an outflow would copy there also bounces back into the node.
    bool walled;
  };
  std::vector<Line> lines_;
  std::vector<std::uint32_t> rowLines_;  // row r's lines: [rowLines_[r], rowLines_[r + 1])
  std::vector<Fix> fixes_;
  // Per thread: the collided populations of the rows the streaming pulls from (2 S + 1 rows, S =
  // 1 in 2D, ny in 3D), Q directions each with a guard of 8 on either side.
  std::vector<std::unique_ptr<double[], void (*)(void*)>> rings_;
  // Per thread: the collided rows about the start of its share (stream()).
  std::vector<std::unique_ptr<double[], void (*)(void*)>> edges_;
  std::array<double, kSides> in_{}, out_{}, inLost_{}, outLost_{};
  std::vector<double> rowFlow_;  // per row: this step's inflow, then outflow, per side
  // The reactions (setSinks, setSources) and their totals; reactStored<S>() applies them.
  template <class S>
  void reactStored();
  std::vector<NodeRate> sinks_, sources_;
  std::vector<double> consumed_;
  double reacted_ = 0.0, released_ = 0.0, reactedLost_ = 0.0, releasedLost_ = 0.0;
  long steps_ = 0;
};

extern template class AdvectionDiffusion<D2Q5>;
extern template class AdvectionDiffusion<D3Q7>;

}  // namespace lbdem::lbm
