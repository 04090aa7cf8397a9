// The solute lattice's description of its block for the one-pass update (lbm/solute_kernel.h
// collides, advection_diffusion.cpp streams): the lines of 8 nodes that hold fluid, the lanes
// that bounce back per direction and the links through the sides (describeLines), and the
// memory a step moves over them (bytesPerUpdate).
#include <cstdint>

#include "advection_diffusion.h"
#include "line_kernel.h"

namespace lbdem::lbm {

// For every fluid node and direction, where the population that arrives along c_i comes from:
// a fluid node of the block (pulled from the ring; across a periodic side the ring holds the
// wrapped rows, and a row's guards its other end), its own opposite population (a solid node, a
// zero-flux side, a solid node across a Neighbour side), or a side (a fix: open or Neighbour).
// Whether the node that a population entering (x, y, z) along c_i streams on to is solid, or lies
// behind a zero-flux side or a Neighbour side's solid node: that population then also bounces
// back into the node.
template <class L>
bool AdvectionDiffusion<L>::walledOnward(int i, int x, int y, int z) const {
  int to[3] = {x, y, z};
  int across = -1;
  for (int a = 0; a < D; ++a) {
    to[a] += L::c[std::size_t(i)][std::size_t(a)];
    if (to[a] >= 0 && to[a] < n_[a]) continue;
    across = 2 * a + (to[a] >= n_[a] ? 1 : 0);
    if (sides_[std::size_t(across)].type == TransportSideType::Periodic) {
      to[a] = (to[a] + n_[a]) % n_[a];
      across = -1;
    }
  }
  if (across < 0) return solid_[node(to[0], to[1], to[2])] != 0;
  const TransportSideType t = sides_[std::size_t(across)].type;
  return t == TransportSideType::ZeroFlux ||
         (t == TransportSideType::Neighbour &&
          neighbourSolid_[std::size_t(across)][faceIndex(Side(across), x, y, z)] != 0);
}

template <class L>
void AdvectionDiffusion<L>::describeLines() {
  lines_.clear();
  fixes_.clear();
  rowLines_.assign(std::size_t(rows()) + 1, 0);
  const int lineCount = int(stride_) / detail::kBlock;
  for (int r = 0; r < rows(); ++r) {
    rowLines_[std::size_t(r)] = std::uint32_t(lines_.size());
    const int y = r % n_[1], z = r / n_[1];
    for (int l = 0; l < lineCount; ++l) {
      Line line;
      line.line = std::uint16_t(l);
      line.fixBegin = std::uint32_t(fixes_.size());
      bool plain = true;
      for (int lane = 0; lane < detail::kBlock; ++lane) {
        const int x = l * detail::kBlock + lane;
        if (x >= n_[0] || solid_[node(x, y, z)]) {
          plain = false;
          continue;
        }
        line.fluid |= std::uint8_t(1u << lane);
        for (int i = 1; i < Q; ++i) {
          int from[3] = {x, y, z};
          int side = -1;
          for (int a = 0; a < D; ++a) {
            from[a] -= L::c[std::size_t(i)][std::size_t(a)];
            if (from[a] >= 0 && from[a] < n_[a]) continue;
            side = 2 * a + (from[a] >= n_[a] ? 1 : 0);
            if (sides_[std::size_t(side)].type == TransportSideType::Periodic) {
              from[a] = (from[a] + n_[a]) % n_[a];
              side = -1;
            }
          }
          bool bounce = false;
          if (side >= 0) {
            const TransportSideType t = sides_[std::size_t(side)].type;
            bounce = t == TransportSideType::ZeroFlux ||
                     (t == TransportSideType::Neighbour &&
                      neighbourSolid_[std::size_t(side)][faceIndex(Side(side), x, y, z)] != 0);
            if (!bounce) {
              fixes_.push_back({std::uint32_t(x), std::uint8_t(i), std::uint8_t(side),
                                std::uint32_t(faceIndex(Side(side), x, y, z)),
                                walledOnward(i, x, y, z)});
              plain = false;
            }
          } else {
            bounce = solid_[node(from[0], from[1], from[2])] != 0;
          }
          if (bounce) {
            line.bounce[i - 1] |= std::uint8_t(1u << lane);
            plain = false;
          }
        }
      }
      if (!line.fluid) continue;  // solid nodes (and padding) only: left alone
      line.fixEnd = std::uint32_t(fixes_.size());
      line.plain = plain;
      lines_.push_back(line);
    }
  }
  rowLines_[std::size_t(rows())] = std::uint32_t(lines_.size());
}

template <class L>
double AdvectionDiffusion<L>::bytesPerUpdate() const {
  const double population = precision_ == Precision::Single ? sizeof(float) : sizeof(double);
  const double line = detail::kBlock * (2.0 * Q * population + D * sizeof(float));
  double faces = 0.0;  // collide(): the Neighbour faces' nodes, a line of each population
  for (int s = 0; s < kSides; ++s) {
    if (facesNeighbour(Side(s))) faces += double(faceNodes(Side(s))) * Q * 64.0;
  }
  return (double(lines_.size()) * (line + sizeof(Line)) + double(fixes_.size()) * sizeof(Fix) +
          faces) /
         double(nodes_);
}

template bool AdvectionDiffusion<D2Q5>::walledOnward(int, int, int, int) const;
template bool AdvectionDiffusion<D3Q7>::walledOnward(int, int, int, int) const;
template void AdvectionDiffusion<D2Q5>::describeLines();
template void AdvectionDiffusion<D3Q7>::describeLines();
template double AdvectionDiffusion<D2Q5>::bytesPerUpdate() const;
template double AdvectionDiffusion<D3Q7>::bytesPerUpdate() const;

}  // namespace lbdem::lbm
