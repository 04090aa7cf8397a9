#pragma once
// The bands of rows of one update, handed to the threads of a team. Thread t owns a contiguous
// share of the bands and takes them from its front, one at a time; a thread whose share is done
// takes bands from the back of the share with the most left. So each thread updates long runs of
// neighbouring rows, and a thread on a slower or shared core leaves the end of its share to the
// others instead of holding them at the barrier. (On the 600 x 200 bed on 2 threads, AVX2, bands
// handed out one by one from a common count, the two threads' rows interleaved, took 296-311 us
// of kernel per thread and step; contiguous shares took 262-272 us.)
//
// Which thread updates a band changes nothing in the results: the loads are summed band by band
// in band order (particle_loads.h).

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>

namespace lbdem::lbm {

class BandQueue {
 public:
  // Before the parallel region: `bands` bands in `shares` shares (the team's size, or more: a
  // share no thread owns is taken from its back by the others).
  void reset(int bands, int shares) {
    shares = std::max(1, shares);
    if (shares > capacity_) {  // only when the team grows: no allocation in a step otherwise
      shares_ = std::make_unique<Share[]>(std::size_t(shares));
      capacity_ = shares;
    }
    count_ = shares;
    for (int s = 0; s < shares; ++s) {
      const auto first = std::uint64_t(std::int64_t(bands) * s / shares);
      const auto end = std::uint64_t(std::int64_t(bands) * (s + 1) / shares);
      shares_[std::size_t(s)].range.store(first | end << 32, std::memory_order_relaxed);
    }
  }

  // The next band for thread t, or -1 when every band is taken. Any thread may call it.
  int next(int thread) {
    if (thread < count_) {
      const int band = takeFront(shares_[std::size_t(thread)]);
      if (band >= 0) return band;
    }
    for (;;) {
      Share* most = nullptr;
      std::uint64_t left = 0;
      for (int s = 0; s < count_; ++s) {
        const std::uint64_t r = shares_[std::size_t(s)].range.load(std::memory_order_relaxed);
        const std::uint64_t n = end(r) > front(r) ? end(r) - front(r) : 0;
        if (n > left) {
          left = n;
          most = &shares_[std::size_t(s)];
        }
      }
      if (!most) return -1;
      const int band = takeBack(*most);
      if (band >= 0) return band;
    }
  }

 private:
  // [front, end) of a share's bands not yet taken, in one word: front in the low half.
  struct alignas(64) Share {
    std::atomic<std::uint64_t> range{0};
  };
  static std::uint64_t front(std::uint64_t r) { return r & 0xffffffffu; }
  static std::uint64_t end(std::uint64_t r) { return r >> 32; }

  static int takeFront(Share& s) {
    std::uint64_t r = s.range.load(std::memory_order_relaxed);
    while (front(r) < end(r)) {
      if (s.range.compare_exchange_weak(r, r + 1, std::memory_order_relaxed)) return int(front(r));
    }
    return -1;
  }
  static int takeBack(Share& s) {
    std::uint64_t r = s.range.load(std::memory_order_relaxed);
    while (front(r) < end(r)) {
      const std::uint64_t taken = r - (std::uint64_t(1) << 32);
      if (s.range.compare_exchange_weak(r, taken, std::memory_order_relaxed))
        return int(end(taken));
    }
    return -1;
  }

  std::unique_ptr<Share[]> shares_;
  int capacity_ = 0, count_ = 0;
};

}  // namespace lbdem::lbm
