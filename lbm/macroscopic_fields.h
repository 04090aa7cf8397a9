#pragma once
// Density and velocity of one rank's block (no halo), lattice units: node (x, y, z) at
// x + nx (y + ny z). In 2D nz = 1 and uz is empty.

#include <cstddef>
#include <vector>

namespace lbdem::lbm {

struct MacroscopicFields {
  int nx = 0, ny = 0, nz = 1;
  std::vector<double> rho, ux, uy, uz;
  // nz > 1 makes the fields 3D (uz allocated); a 3D block is at least 2 nodes thick.
  void resize(int nxLocal, int nyLocal, int nzLocal = 1) {
    resize(nxLocal, nyLocal, nzLocal, nzLocal > 1);
  }
  // A part of a block (a slab, a face): 3D or not whatever its thickness.
  void resize(int nxLocal, int nyLocal, int nzLocal, bool threeDimensional) {
    nx = nxLocal;
    ny = nyLocal;
    nz = nzLocal;
    const std::size_t n = size();
    rho.assign(n, 0.0);
    ux.assign(n, 0.0);
    uy.assign(n, 0.0);
    uz.assign(threeDimensional ? n : 0, 0.0);
  }
  std::size_t size() const { return std::size_t(nx) * std::size_t(ny) * std::size_t(nz); }
  bool threeD() const { return !uz.empty(); }
  std::size_t at(int x, int y, int z = 0) const {
    return std::size_t(x) + std::size_t(nx) * (std::size_t(y) + std::size_t(ny) * std::size_t(z));
  }
};

}  // namespace lbdem::lbm
