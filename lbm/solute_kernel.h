#pragma once
// Internal to the solute lattice (advection_diffusion.cpp): its TRT collision, written once for a
// node (double) and for the nodes of a line (NodeVector, line_kernel.h), so that the faces the
// blocks hand each other (collided node by node) and the lines of the update (collided a vector
// at a time) give the same bits; and the few vector operations of its line update: the velocity
// read in single precision and widened, the populations loaded from and stored to either
// precision, a per-lane choice, the store of a line.

#include <immintrin.h>

#include <cstring>

#include "line_kernel.h"

namespace lbdem::lbm::detail {

// Consecutive single-precision values of a line, as many as a NodeVector holds.
using FloatVector = float __attribute__((vector_size(kVectorDoubles * sizeof(float))));
using LaneBits = long long __attribute__((vector_size(kVectorDoubles * sizeof(long long))));

[[gnu::always_inline]] inline NodeVector loadWidened(const float* p) {
  FloatVector v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, NodeVector);
}

// A vector's worth of a line of stored populations (advection_diffusion.h: double, or float
// widened exactly), and its store, rounded to the storage type (to nearest, as float(x) rounds
// one node's value: the faces, collided node by node, round alike).
[[gnu::always_inline]] inline NodeVector loadStored(const double* p) { return loadNodes(p); }
[[gnu::always_inline]] inline NodeVector loadStored(const float* p) { return loadWidened(p); }
[[gnu::always_inline]] inline void storeRounded(double* p, const NodeVector& v) {
  storeNodes(p, v);
}
[[gnu::always_inline]] inline void storeRounded(float* p, const NodeVector& v) {
  const FloatVector f = __builtin_convertvector(v, FloatVector);
  std::memcpy(p, &f, sizeof f);
}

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
