#pragma once
// Where the leach's particles meet the solute lattice: which nodes of a block they cover (the
// solute's solid nodes) and, per particle, the fluid nodes on its surface, with the sinks that
// take up its reagent there. Lattice units (node spacing 1) throughout.
//
// A node is covered by a particle when its centre lies within the particle's radius; the
// solute bounces back on the links into covered nodes (AdvectionDiffusion::setSolid), half-way
// between the nodes: the lattice's own surface. A fluid node is on particle p's surface when it
// has a link (of D2Q5 or D3Q7, the solute's) into a node p covers; the surface's links are the
// discrete measure of its area. Particle p takes up K_p C_s of reagent per step (K_p its uptake
// coefficient: the shrinking core's uptake rate at unit concentration, leach/shrinking_core.h,
// in node volumes per step), C_s the concentration at its surface: the link-weighted mean of
// its surface nodes'. So each surface node n is a first-order sink of rate K_p l_n / l_p (l_n its
// links into p, l_p all of p's links, over every block), and what the sinks take is K_p C_s to
// round-off: nothing appears or vanishes between the particle and the fluid. A node on two
// particles' surfaces is one sink, of the sum of their rates; what it takes is shared back in
// proportion to them (particleConsumption).

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "advection_diffusion.h"

namespace lbdem::leach {

// A particle in lattice units: centre (global node coordinates; z = 0 in 2D) and radius.
struct LatticeParticle {
  double x = 0, y = 0, z = 0, r = 0;
};

// A block of the lattice: the global index of its first node, its nodes per axis, the whole
// lattice's, and which axes wrap (periodic: a link across that side reaches the other end).
struct LatticeBlock {
  std::array<int, 3> origin{}, size{}, global{};
  std::array<bool, 3> periodic{};
};

// A fluid node of the block on a particle's surface and its links into the particle.
struct SurfaceNode {
  std::size_t node;  // x + nx (y + ny z), block-local
  int links;
};

struct ParticleSurfaces {
  std::vector<std::uint8_t> solid;              // per node of the block: covered by a particle
  std::vector<std::vector<SurfaceNode>> nodes;  // per particle: its surface in this block
  std::vector<long> links;                      // per particle: this block's share of l_p
};

// The covered nodes and the surfaces of `particles` on block `block`, for lattice L (D2Q5 or
// D3Q7). Covered nodes outside the block count too: a link from the block's edge into a particle
// whose covered node lies in the next block is on the surface. Throws std::invalid_argument for
// a block that does not fit in the lattice or a particle of non-positive or non-finite radius.
template <class L>
ParticleSurfaces particleSurfaces(const LatticeBlock& block,
                                  const std::vector<LatticeParticle>& particles);

// Sinks and how they share back: sinks[k] takes what particles owners[begin[k] .. begin[k+1])
// ask of it, each the fraction share[j] of its rate.
struct SurfaceSinks {
  std::vector<lbm::NodeRate> sinks;
  std::vector<std::uint32_t> begin;  // sinks.size() + 1 entries
  std::vector<std::uint32_t> owners;
  std::vector<double> share;
};

// The sinks of one step: uptake[p] = K_p (node volumes per step), totalLinks[p] = l_p over every
// block (the sum of the blocks' links). A particle with no links in the block or an uptake of 0
// adds nothing. Throws std::invalid_argument for an uptake or total of another size than the
// particles', a negative or non-finite uptake, a total below the block's links, or a node whose
// summed rate exceeds the lattice's 1/2 per step (the message names the particle and the rate:
// a shorter step or a finer lattice lowers it).
SurfaceSinks surfaceSinks(const ParticleSurfaces& surfaces, const std::vector<double>& uptake,
                          const std::vector<long>& totalLinks);

// What each particle took in the step, from what each sink consumed (AdvectionDiffusion::
// consumed(), in the order of sinks.sinks): this block's share, per particle.
std::vector<double> particleConsumption(const SurfaceSinks& sinks,
                                        const std::vector<double>& consumed,
                                        std::size_t particleCount);

}  // namespace lbdem::leach
