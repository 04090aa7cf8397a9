#pragma once
// Internal to the lattice update, shared by its fluid lines (fluid_solver.cpp) and its lines
// with covered cells (immersed_boundary.cpp): the width of a line, the pull pointers of the AA
// pattern and the masked store of a line.

#include <immintrin.h>

#include <cstddef>

#include "cache_lines.h"
#include "lattice.h"

namespace lbdem::lbm::detail {

// Nodes per line of the update: one 64-byte cache line of each direction's array.
inline constexpr int kBlock = int(kLineDoubles);
// Every lane of a line.
inline constexpr unsigned kFullLine = (1u << kBlock) - 1;

// Node k reads the population arriving along c_i at in[i][k] and writes its post-collision
// f*_i to out[i][k] (where the AA pattern puts them in this step: see Lattice). Each location
// is read and written by one node only, so the restrict promise holds between nodes. Local
// restrict arrays let the compiler vectorise the loops.
template <class L>
[[gnu::always_inline]] inline void pullPointers(BasicLattice<L>& lattice,
                                                const double* __restrict (&in)[L::Q],
                                                double* __restrict (&out)[L::Q]) {
  for (int i = 0; i < L::Q; ++i) {
    in[i] = lattice.incomingBase(i);
    out[i] = lattice.nextOutgoingBase(i);
  }
}

// Writes the lanes of `mask` of a tile row to a cache line (the others keep their values).
inline void maskedLine(double* __restrict dst, const double* __restrict src, unsigned mask) {
#if defined(__AVX512F__)
  _mm512_mask_storeu_pd(dst, __mmask8(mask), _mm512_loadu_pd(src));
#else
  for (int l = 0; l < kBlock; ++l) {
    if (mask >> l & 1u) dst[l] = src[l];
  }
#endif
}

}  // namespace lbdem::lbm::detail
