#pragma once
// Internal to the lattice update, shared by its fluid lines (fluid_solver.cpp) and its lines
// with covered cells (immersed_boundary.cpp): the width of a line, the pull pointers of the AA
// pattern and the masked store of a line.

#include <immintrin.h>

#include <cstddef>
#include <cstring>
#include <type_traits>

#include "cache_lines.h"
#include "lattice.h"

namespace lbdem::lbm::detail {

// The 2D kernels (fluid lines, ImmersedBoundary) take a copy of the collision operator (its
// rates) before their loops: the compiler cannot tell the caller's object from the populations
// they store, so with a reference it read omega again after every store and formed omega w_i
// anew (AVX2 2D fluid line: 222 instructions per 8 nodes, 193 with the copy; the 600 x 200
// fluid 10-15 % faster on one thread). The AVX-512 fluid lines keep the reference: there the
// copy saved 13 of 120 instructions but made the 2400 x 800 fluid, at the memory limit, slower
// on one thread (best of 4 alternated runs 264 against 295-299 MLUPS, 2026-12-17). So do the 3D
// kernels, whose figures with the copy were no better on either build (2 alternated runs).
#if defined(__AVX512F__)
inline constexpr bool kCopyFluidOperator = false;
#else
inline constexpr bool kCopyFluidOperator = true;
#endif

// Nodes per line of the update: one 64-byte cache line of each direction's array.
inline constexpr int kBlock = int(kLineDoubles);
// Every lane of a line.
inline constexpr unsigned kFullLine = (1u << kBlock) - 1;

// Node k reads the population arriving along c_i at pops[i][k] and writes its post-collision
// f*_i to pops[opposite(i)][k]: in the AA pattern f*_i goes where f_-i came from, in either
// step (Lattice; tests/lbm/test_stream_collide.cpp checks it), so Q pointers serve both, where
// the update once held 2 Q (2D: 9 fit in the general registers, 18 were reloaded from the
// stack).
// Each location is read and then written by one node only, and each pointer is a slot of its
// own, so the restrict promise holds. Local restrict arrays let the compiler vectorise.
template <class L, class S>
[[gnu::always_inline]] inline void streamPointers(BasicLattice<L, S>& lattice,
                                                  S* __restrict (&pops)[L::Q]) {
  for (int i = 0; i < L::Q; ++i) pops[i] = lattice.incomingBase(i);
}

// A stored population as f_i and back (BasicLattice): in double precision the value itself, in
// single precision f_i - w_i, the shift given as w_i. The update widens what it loads, collides
// in double and rounds what it stores.
template <class S>
[[gnu::always_inline]] inline double widen(S stored, double shift) {
  if constexpr (std::is_same_v<S, double>) {
    return stored;
  } else {
    return double(stored) + shift;
  }
}
template <class S>
[[gnu::always_inline]] inline S narrow(double f, double shift) {
  if constexpr (std::is_same_v<S, double>) {
    return f;
  } else {
    return S(f - shift);
  }
}

// Software prefetch of the populations kPrefetchNodes beyond `at` on each of the Q streams, with
// the intent to write (each is read and then written in place): the hardware's stream
// prefetchers did not follow the update's streams (measured when it held a read and a write
// pointer per direction; 3D: +20-70 %; the 2D fluid at 2400 x 800 went from 297 to 427-445
// MLUPS on one thread, AVX-512).
// Of 2, 4, 6 and 8 lines ahead (3D, 128^3, 1 and 2 threads), 4 to 8 did equally well within
// the noise of this machine, 2 less. The addresses stay inside the lattice's storage (its
// trailing guard: lattice.cpp).
// Single precision prefetches as many bytes ahead, twice the nodes (each cache line then gets
// two prefetches, one per line of nodes).
inline constexpr std::ptrdiff_t kPrefetchNodes = 4 * kBlock;
template <int Q, class S>
[[gnu::always_inline]] inline void prefetchStreams(S* const __restrict* pops, std::ptrdiff_t at) {
  constexpr std::ptrdiff_t ahead = kPrefetchNodes * std::ptrdiff_t(sizeof(double) / sizeof(S));
#pragma GCC unroll 19
  for (int i = 0; i < Q; ++i) __builtin_prefetch(pops[i] + at + ahead, 1, 0);
}
// How many entries ahead the immersed boundary prefetches its list of lines with covered
// cells, and the prefetch of one entry (all of its cache lines).
inline constexpr std::size_t kPrefetchEntries = 2;
template <class T>
[[gnu::always_inline]] inline void prefetchEntry(const T& entry) {
  const char* p = reinterpret_cast<const char*>(&entry);
  for (std::size_t byte = 0; byte < sizeof(T); byte += 64) __builtin_prefetch(p + byte, 0, 3);
}

// Consecutive nodes of a line as one vector value of the machine's width (GCC's vector
// extension: 8 doubles with AVX-512, 4 otherwise, two of them per line). The 3D update relaxes
// a line this way, which keeps the 19 populations of each node in registers: the per-lane simd
// loop of the 2D update spilled them, at a third of the speed on AVX2.
#if defined(__AVX512F__)
inline constexpr int kVectorDoubles = 8;
#else
inline constexpr int kVectorDoubles = 4;
#endif
using NodeVector = double __attribute__((vector_size(kVectorDoubles * sizeof(double))));
static_assert(kBlock % kVectorDoubles == 0);

[[gnu::always_inline]] inline NodeVector loadNodes(const double* p) {
  NodeVector v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void storeNodes(double* p, const NodeVector& v) {
  std::memcpy(p, &v, sizeof v);
}

// Single-precision values of a line, as many as a NodeVector holds.
using FloatNodes = float __attribute__((vector_size(kVectorDoubles * sizeof(float))));
// Stored values of a line, widened (exactly) and rounded back to nearest: f_i in double
// precision, d_i = f_i - w_i in single, what the fluid lines collide as they are (collision.h,
// Shifted); the solute's populations and velocity (solute_kernel.h) alike.
template <class S>
[[gnu::always_inline]] inline NodeVector loadStored(const S* p) {
  if constexpr (std::is_same_v<S, double>) {
    return loadNodes(p);
  } else {
    // One widening load (vcvtps2pd from memory): GCC 12 tuned for Zen splits the vector
    // extension's conversion into halves, extracts and inserts, three times the instructions
    // on the single-precision lines (the solute's collision spent a third of its time there).
#if defined(__AVX512F__)
    // (The zero-masked form with every lane set: the same instruction, without the plain
    // intrinsic's -Wuninitialized from its undefined pass-through operand.)
    return NodeVector(_mm512_maskz_cvtps_pd(0xff, _mm256_loadu_ps(p)));
#elif defined(__AVX__)
    return NodeVector(_mm256_cvtps_pd(_mm_loadu_ps(p)));
#else
    FloatNodes v;
    std::memcpy(&v, p, sizeof v);
    return __builtin_convertvector(v, NodeVector);
#endif
  }
}
template <class S>
[[gnu::always_inline]] inline void storeStored(S* p, const NodeVector& value) {
  if constexpr (std::is_same_v<S, double>) {
    storeNodes(p, value);
  } else {
    const FloatNodes v = __builtin_convertvector(value, FloatNodes);
    std::memcpy(p, &v, sizeof v);
  }
}

// Writes the lanes of `mask` of a tile row to a cache line (the others keep their values).
inline void maskedLine(double* __restrict dst, const double* __restrict src, unsigned mask) {
#if defined(__AVX512F__)
  _mm512_mask_storeu_pd(dst, __mmask8(mask), _mm512_loadu_pd(src));
#elif defined(__AVX2__)
  static_assert(kBlock == 8);
  // Lane l of each half is written where bit l of the mask is set (its sign bit, after the
  // shift, is what vmaskmovpd reads).
  const __m256i shifts = _mm256_set_epi64x(60, 61, 62, 63);
  const __m256i lo =
      _mm256_sllv_epi64(_mm256_set1_epi64x(static_cast<long long>(mask & 15u)), shifts);
  const __m256i hi =
      _mm256_sllv_epi64(_mm256_set1_epi64x(static_cast<long long>(mask >> 4 & 15u)), shifts);
  _mm256_maskstore_pd(dst, lo, _mm256_loadu_pd(src));
  _mm256_maskstore_pd(dst + 4, hi, _mm256_loadu_pd(src + 4));
#else
  for (int l = 0; l < kBlock; ++l) {
    if (mask >> l & 1u) dst[l] = src[l];
  }
#endif
}
// The same for a line of single-precision populations (half a cache line).
inline void maskedLine(float* __restrict dst, const float* __restrict src, unsigned mask) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  _mm256_mask_storeu_ps(dst, __mmask8(mask), _mm256_loadu_ps(src));
#elif defined(__AVX2__)
  static_assert(kBlock == 8);
  const __m256i shifts = _mm256_set_epi32(24, 25, 26, 27, 28, 29, 30, 31);
  const __m256i lanes = _mm256_sllv_epi32(_mm256_set1_epi32(int(mask & 255u)), shifts);
  _mm256_maskstore_ps(dst, lanes, _mm256_loadu_ps(src));
#else
  for (int l = 0; l < kBlock; ++l) {
    if (mask >> l & 1u) dst[l] = src[l];
  }
#endif
}

}  // namespace lbdem::lbm::detail
