// lbdem bench's memory bandwidth (measureBandwidth): a copy and a STREAM triad with
// non-temporal stores and an in-place update with ordinary ones, over arrays far larger than the
// caches, every rank at once; the limit the fluid and solute rows are set against.
#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>

#include "bench_internal.h"
#include "cache_lines.h"

namespace lbdem::coupling::detail {

Bandwidth measureBandwidth(MPI_Comm comm, int threads, std::size_t n) {
  omp_set_num_threads(threads);
  lbm::AlignedDoubles a(n), b(n), c(n);
  const std::ptrdiff_t lines = std::ptrdiff_t(n / 8);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t l = 0; l < lines; ++l) {
    for (int j = 0; j < 8; ++j) {
      b.data()[8 * l + j] = 1.0 + j;
      c.data()[8 * l + j] = 2.0 - j;
    }
  }
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  double copyTime = 1e30, triadTime = 1e30, updateTime = 1e30;
  for (int repeat = 0; repeat < 5; ++repeat) {
    copyTime = std::min(copyTime, timed(comm, [&] {
#pragma omp parallel
                          {
#pragma omp for schedule(static) nowait
                            for (std::ptrdiff_t l = 0; l < lines; ++l)
                              lbm::streamLine(a.data() + 8 * l, b.data() + 8 * l);
                            _mm_sfence();
                          }
                        }));
    triadTime = std::min(triadTime, timed(comm, [&] {
#pragma omp parallel
                           {
                             const double s = 0.5;
#pragma omp for schedule(static) nowait
                             for (std::ptrdiff_t l = 0; l < lines; ++l) {
                               alignas(64) double t[8];
#pragma omp simd
                               for (int j = 0; j < 8; ++j)
                                 t[j] = b.data()[8 * l + j] + s * c.data()[8 * l + j];
                               lbm::streamLine(a.data() + 8 * l, t);
                             }
                             _mm_sfence();
                           }
                         }));
    updateTime = std::min(updateTime, timed(comm, [&] {
                            double* __restrict x = c.data();
#pragma omp parallel for simd schedule(static)
                            for (std::ptrdiff_t k = 0; k < lines * 8; ++k) x[k] = 0.5 * x[k] + 1.0;
                          }));
  }
  if (a.data()[n / 2] == 12345.678 || c.data()[n / 3] == 12345.678)
    std::fputs("", stdout);  // keep the stores
  Bandwidth bw;
  bw.threads = threads;
  bw.copy = double(ranks) * 16.0 * double(lines * 8) / copyTime;
  bw.triad = double(ranks) * 24.0 * double(lines * 8) / triadTime;
  bw.update = double(ranks) * 16.0 * double(lines * 8) / updateTime;
  return bw;
}

}  // namespace lbdem::coupling::detail
