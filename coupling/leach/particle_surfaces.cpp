#include "particle_surfaces.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lbdem::leach {

namespace {

// The particles whose radius reaches a node: per particle the box of nodes it may cover.
struct Box {
  std::array<long, 3> low, high;  // global node coordinates, inclusive, before wrapping
};

Box boxOf(const LatticeParticle& p, int dimensions) {
  Box b{};
  const double c[3] = {p.x, p.y, p.z};
  for (int a = 0; a < 3; ++a) {
    if (a >= dimensions) {
      b.low[std::size_t(a)] = b.high[std::size_t(a)] = 0;
      continue;
    }
    b.low[std::size_t(a)] = long(std::ceil(c[a] - p.r));
    b.high[std::size_t(a)] = long(std::floor(c[a] + p.r));
  }
  return b;
}

}  // namespace

template <class L>
ParticleSurfaces particleSurfaces(const LatticeBlock& block,
                                  const std::vector<LatticeParticle>& particles) {
  constexpr int D = L::D;
  for (int a = 0; a < 3; ++a) {
    const int n = a < D ? block.size[std::size_t(a)] : 1;
    const int g = a < D ? block.global[std::size_t(a)] : 1;
    const int o = a < D ? block.origin[std::size_t(a)] : 0;
    if (n < 1 || o < 0 || o + n > g) {
      throw std::invalid_argument("particleSurfaces: the block does not fit in the lattice");
    }
  }
  for (std::size_t p = 0; p < particles.size(); ++p) {
    if (!(particles[p].r > 0.0) || !std::isfinite(particles[p].r)) {
      throw std::invalid_argument("particleSurfaces: particle " + std::to_string(p) +
                                  " has radius " + std::to_string(particles[p].r));
    }
  }
  // The block with a layer of one node around it (what the links from its nodes reach): the
  // particle covering each, -1 for none (the first one listed, where particles overlap).
  std::array<long, 3> n{}, padded{};
  for (int a = 0; a < 3; ++a) {
    n[std::size_t(a)] = a < D ? block.size[std::size_t(a)] : 1;
    padded[std::size_t(a)] = a < D ? n[std::size_t(a)] + 2 : 1;
  }
  const long pad = D == 3 ? 1 : 0;
  std::vector<int> owner(std::size_t(padded[0] * padded[1] * padded[2]), -1);
  auto paddedIndex = [&](long x, long y, long z) {
    return std::size_t((x + 1) + padded[0] * ((y + 1) + padded[1] * (z + pad)));
  };
  for (std::size_t p = 0; p < particles.size(); ++p) {
    const LatticeParticle& particle = particles[p];
    const Box box = boxOf(particle, D);
    const double centre[3] = {particle.x, particle.y, particle.z};
    // Every image of the particle's box (across periodic axes) that meets the padded block.
    std::array<std::vector<long>, 3> shifts;
    for (int a = 0; a < 3; ++a) {
      shifts[std::size_t(a)] = {0};
      if (a < D && block.periodic[std::size_t(a)]) {
        const long g = block.global[std::size_t(a)];
        shifts[std::size_t(a)] = {-g, 0, g};
      }
    }
    for (long sz : shifts[2]) {
      for (long sy : shifts[1]) {
        for (long sx : shifts[0]) {
          const long shift[3] = {sx, sy, sz};
          std::array<long, 3> lo{}, hi{};
          bool meets = true;
          for (int a = 0; a < 3; ++a) {
            const long o = a < D ? block.origin[std::size_t(a)] : 0;
            const long reach = a < D && (a < 2 || D == 3) ? 1 : 0;
            lo[std::size_t(a)] = std::max(box.low[std::size_t(a)] + shift[a] - o, -reach);
            hi[std::size_t(a)] =
                std::min(box.high[std::size_t(a)] + shift[a] - o, n[std::size_t(a)] - 1 + reach);
            meets = meets && lo[std::size_t(a)] <= hi[std::size_t(a)];
          }
          if (!meets) continue;
          for (long z = lo[2]; z <= hi[2]; ++z) {
            for (long y = lo[1]; y <= hi[1]; ++y) {
              for (long x = lo[0]; x <= hi[0]; ++x) {
                const long at[3] = {x, y, z};
                double d2 = 0.0;
                for (int a = 0; a < D; ++a) {
                  const double d =
                      double(at[a] + (a < D ? block.origin[std::size_t(a)] : 0) - shift[a]) -
                      centre[a];
                  d2 += d * d;
                }
                if (d2 >= particle.r * particle.r) continue;
                int& who = owner[paddedIndex(x, y, D == 3 ? z : 0)];
                if (who < 0) who = int(p);
              }
            }
          }
        }
      }
    }
  }
  ParticleSurfaces result;
  const std::size_t nodes = std::size_t(n[0] * n[1] * n[2]);
  result.solid.assign(nodes, 0);
  result.nodes.resize(particles.size());
  result.links.assign(particles.size(), 0);
  for (long z = 0; z < n[2]; ++z) {
    for (long y = 0; y < n[1]; ++y) {
      for (long x = 0; x < n[0]; ++x) {
        const std::size_t node = std::size_t(x + n[0] * (y + n[1] * z));
        if (owner[paddedIndex(x, y, z)] >= 0) {
          result.solid[node] = 1;
          continue;
        }
        // Links into covered nodes, per particle (a node may touch several).
        int touched[L::Q - 1], counts[L::Q - 1], distinct = 0;
        for (int i = 1; i < L::Q; ++i) {
          long at[3] = {x + L::c[std::size_t(i)][0], y + L::c[std::size_t(i)][1],
                        z + L::c[std::size_t(i)][2]};
          bool outside = false;
          for (int a = 0; a < D; ++a) {
            if (at[a] >= 0 && at[a] < n[std::size_t(a)]) continue;
            const long g = at[a] + block.origin[std::size_t(a)];
            // Beyond the lattice and not wrapped: a side, not a particle.
            if (!block.periodic[std::size_t(a)] && (g < 0 || g >= block.global[std::size_t(a)])) {
              outside = true;
            }
          }
          if (outside) continue;
          const int who = owner[paddedIndex(at[0], at[1], D == 3 ? at[2] : 0)];
          if (who < 0) continue;
          int k = 0;
          while (k < distinct && touched[k] != who) ++k;
          if (k == distinct) {
            touched[distinct] = who;
            counts[distinct++] = 0;
          }
          ++counts[k];
        }
        for (int k = 0; k < distinct; ++k) {
          result.nodes[std::size_t(touched[k])].push_back({node, counts[k]});
          result.links[std::size_t(touched[k])] += counts[k];
        }
      }
    }
  }
  return result;
}

SurfaceSinks surfaceSinks(const ParticleSurfaces& surfaces, const std::vector<double>& uptake,
                          const std::vector<long>& totalLinks) {
  const std::size_t count = surfaces.nodes.size();
  if (uptake.size() != count || totalLinks.size() != count) {
    throw std::invalid_argument("surfaceSinks: not one uptake and one link total per particle");
  }
  // Per node of the block, the sink it is (its index in the list), -1 before it is one.
  std::vector<long> sinkOf(surfaces.solid.size(), -1);
  struct Part {
    std::uint32_t owner;
    double rate;
  };
  std::vector<std::vector<Part>> parts;
  SurfaceSinks result;
  for (std::size_t p = 0; p < count; ++p) {
    if (!std::isfinite(uptake[p]) || uptake[p] < 0.0) {
      throw std::invalid_argument("surfaceSinks: particle " + std::to_string(p) + " has uptake " +
                                  std::to_string(uptake[p]));
    }
    if (totalLinks[p] < surfaces.links[p]) {
      throw std::invalid_argument("surfaceSinks: particle " + std::to_string(p) +
                                  " has fewer links in all than in this block");
    }
    if (uptake[p] == 0.0 || surfaces.links[p] == 0) continue;
    for (const SurfaceNode& s : surfaces.nodes[p]) {
      long& k = sinkOf[s.node];
      if (k < 0) {
        k = long(result.sinks.size());
        result.sinks.push_back({s.node, 0.0});
        parts.emplace_back();
      }
      const double rate = uptake[p] * double(s.links) / double(totalLinks[p]);
      parts[std::size_t(k)].push_back({std::uint32_t(p), rate});
    }
  }
  result.begin.push_back(0);
  for (std::size_t k = 0; k < result.sinks.size(); ++k) {
    double rate = 0.0;
    for (const Part& part : parts[k]) rate += part.rate;
    if (rate > 0.5) {
      throw std::invalid_argument(
          "surfaceSinks: particle " + std::to_string(parts[k].front().owner) + " takes up " +
          std::to_string(rate) +
          " of a surface node's concentration per step, above the lattice's 1/2 (a shorter "
          "step or a finer lattice lowers it)");
    }
    result.sinks[k].rate = rate;
    for (const Part& part : parts[k]) {
      result.owners.push_back(part.owner);
      result.share.push_back(part.rate / rate);
    }
    result.begin.push_back(std::uint32_t(result.owners.size()));
  }
  return result;
}

std::vector<double> particleConsumption(const SurfaceSinks& sinks,
                                        const std::vector<double>& consumed,
                                        std::size_t particleCount) {
  if (consumed.size() != sinks.sinks.size()) {
    throw std::invalid_argument("particleConsumption: not one amount per sink");
  }
  std::vector<double> taken(particleCount, 0.0);
  for (std::size_t k = 0; k < consumed.size(); ++k) {
    for (std::uint32_t j = sinks.begin[k]; j < sinks.begin[k + 1]; ++j) {
      taken[sinks.owners[j]] += consumed[k] * sinks.share[j];
    }
  }
  return taken;
}

template ParticleSurfaces particleSurfaces<lbm::D2Q5>(const LatticeBlock&,
                                                      const std::vector<LatticeParticle>&);
template ParticleSurfaces particleSurfaces<lbm::D3Q7>(const LatticeBlock&,
                                                      const std::vector<LatticeParticle>&);

}  // namespace lbdem::leach
