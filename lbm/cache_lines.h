#pragma once
// Memory in whole cache lines: 64-byte aligned arrays of doubles (the lattice, `lbdem bench`),
// and the non-temporal store of one line (`lbdem bench`'s copy and triad; the in-place lattice
// update writes back the lines it has just read, with ordinary stores).

#include <immintrin.h>

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

namespace lbdem::lbm {

inline constexpr std::size_t kLineDoubles = 8;  // doubles per 64-byte cache line

// n values of T (double, or float for single-precision populations), 64-byte aligned,
// zero-filled.
template <class T>
class AlignedArray {
 public:
  explicit AlignedArray(std::size_t n) : size_(n) {
    const std::size_t bytes = (n * sizeof(T) + 63) / 64 * 64;
    data_.reset(static_cast<T*>(std::aligned_alloc(64, bytes > 0 ? bytes : 64)));
    if (!data_) throw std::bad_alloc();
    for (std::size_t k = 0; k < n; ++k) data_[k] = T(0);
  }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }

 private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T[], Free> data_;
  std::size_t size_;
};
using AlignedDoubles = AlignedArray<double>;

// Writes one cache line (kLineDoubles doubles) to 64-byte aligned memory with non-temporal
// stores: the line goes straight to memory instead of being read into the cache first (which
// adds half again to the traffic of a write). Fence with _mm_sfence() before others read it.
inline void streamLine(double* __restrict dst, const double* __restrict src) {
#if defined(__AVX512F__)
  _mm512_stream_pd(dst, _mm512_loadu_pd(src));
#elif defined(__AVX__)
  _mm256_stream_pd(dst, _mm256_loadu_pd(src));
  _mm256_stream_pd(dst + 4, _mm256_loadu_pd(src + 4));
#else
  for (std::size_t l = 0; l < kLineDoubles; l += 2) _mm_stream_pd(dst + l, _mm_loadu_pd(src + l));
#endif
}

}  // namespace lbdem::lbm
