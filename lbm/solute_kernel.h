#pragma once
// Internal to the solute lattice (advection_diffusion.cpp): its TRT collision, written once for a
// node (double) and for the nodes of a line (NodeVector, line_kernel.h), so that the faces the
// blocks hand each other (collided node by node) and the lines of the update (collided a vector
// at a time) give the same bits; and the few vector operations of its line update beyond those of
// line_kernel.h (whose loadStored and storeStored widen the single-precision velocity and
// populations and round them back, to nearest, as float(x) rounds one node's value, so that the
// faces, collided node by node, round alike): a per-lane choice, the store of a line.

#include <immintrin.h>

#include <cstring>

#include "line_kernel.h"

namespace lbdem::lbm::detail {

using LaneBits = long long __attribute__((vector_size(kVectorDoubles * sizeof(long long))));

// Lane l of the result is a's where bit l of `bits` is set, b's elsewhere.
[[gnu::always_inline]] inline NodeVector select(unsigned bits, NodeVector a, NodeVector b) {
  LaneBits lanes;
  for (int l = 0; l < kVectorDoubles; ++l) lanes[l] = 1LL << l;
  const LaneBits chosen = (lanes & static_cast<long long>(bits)) != 0;
  return chosen ? a : b;
}

// A vector's worth of a line to 64-byte aligned memory, with a non-temporal store when
// `Streaming` (the line goes to memory without being read into the cache first).
template <bool Streaming>
[[gnu::always_inline]] inline void storeLine(double* p, const NodeVector& v) {
  if constexpr (Streaming) {
#if defined(__AVX512F__)
    _mm512_stream_pd(p, reinterpret_cast<const __m512d&>(v));
    return;
#elif defined(__AVX__)
    _mm256_stream_pd(p, reinterpret_cast<const __m256d&>(v));
    return;
#endif
  }
  storeNodes(p, v);
}

// The solute's TRT collision in place (advection_diffusion.h: Ginzburg's equilibrium, pair a along
// axis a), on one node (T = double) or on the lanes of a vector (T = NodeVector); u the
// carrier's velocity there. One expression for both, so that both round alike.
template <class L, class T>
[[gnu::always_inline]] inline void collideSolute(T (&g)[L::Q], const T (&u)[L::D], double omegaPlus,
                                                 double omegaMinus) {
  constexpr double w0 = L::w[0], w = L::w[1], twoW = 2.0 * w / L::cs2;
  T c = 0.0 + g[0];
#pragma GCC unroll 7
  for (int i = 1; i < L::Q; ++i) c += g[i];
  T uu = 0.0 + u[0] * u[0];
#pragma GCC unroll 3
  for (int a = 1; a < L::D; ++a) uu += u[a] * u[a];
  g[0] -= omegaPlus * (g[0] - c * (w0 - uu));
#pragma GCC unroll 3
  for (int a = 0; a < L::D; ++a) {
    const int i = L::pairs[std::size_t(a)], o = L::opposite[std::size_t(i)];
    const T ua = u[a];
    const T plus = 0.5 * ((g[i] + g[o]) - c * (2.0 * w + ua * ua));
    const T minus = 0.5 * ((g[i] - g[o]) - c * twoW * ua);
    g[i] -= omegaPlus * plus + omegaMinus * minus;
    g[o] -= omegaPlus * plus - omegaMinus * minus;
  }
}

}  // namespace lbdem::lbm::detail
