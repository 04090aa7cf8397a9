#pragma once
// The hydrodynamic loads the immersed boundary puts on the particles in one update. The rows
// are summed in bands of kBandRows rows: one thread sums a band's rows in row order, from zero,
// and the bands' sums are then added in band order. So the loads do not depend on how many
// threads ran or which band each took (a run repeats bitwise on any team, and may change its
// team as it goes: thread_governor.h), only on the rank's rows.

#include <cstddef>
#include <utility>
#include <vector>

namespace lbdem::lbm {

// Hydrodynamic load on one disk or sphere in lattice units, summed over this rank's cells.
// torque is the component about z (the only one in 2D); a sphere's torque is (torqueX,
// torqueY, torque).
struct DiskLoad {
  double fx = 0, fy = 0, torque = 0;
  double fz = 0, torqueX = 0, torqueY = 0;

  DiskLoad& operator+=(const DiskLoad& o) {
    fx += o.fx;
    fy += o.fy;
    torque += o.torque;
    fz += o.fz;
    torqueX += o.torqueX;
    torqueY += o.torqueY;
    return *this;
  }
};

// One thread's sums over the band it is in: loads[p] is particle p's, zero until touched. A
// cache line of its own: the threads' accumulators lie side by side, and each push_back of
// one would otherwise take the line from the other thread (the 600 x 200 bed on 2 threads ran
// at 288-353 MLUPS without it, against 377-458 before the bands, and with it within the
// noise of those).
class alignas(64) LoadAccumulator {
 public:
  DiskLoad& operator[](std::size_t p) {
    if (!touched_[p]) {
      touched_[p] = 1;
      order_.push_back(p);
    }
    return sums_[p];
  }

 private:
  friend class LoadSums;
  std::vector<DiskLoad> sums_;
  std::vector<char> touched_;
  std::vector<std::size_t> order_;  // the particles touched, in the order they were first
};

class LoadSums {
 public:
  static constexpr int kBandRows = 4;
  static int bandCount(int rows) { return (rows + kBandRows - 1) / kBandRows; }

  // Before an update of `rows` rows by at most maxThreads threads, on `count` particles.
  void prepare(int maxThreads, int rows, std::size_t count) {
    if (perThread_.size() < std::size_t(maxThreads)) perThread_.resize(std::size_t(maxThreads));
    for (LoadAccumulator& a : perThread_) {
      if (a.sums_.size() != count) {  // otherwise all zero, as endBand() leaves them
        a.sums_.assign(count, DiskLoad{});
        a.touched_.assign(count, 0);
        a.order_.clear();
      }
    }
    bands_.resize(std::size_t(bandCount(rows)));
    count_ = count;
  }
  LoadAccumulator& thread(int t) { return perThread_[std::size_t(t)]; }
  // Thread t has summed band b: its sums go to the band's list, in the order they were first
  // touched (the band's own order), and the thread's accumulator is zero again.
  void endBand(int t, int band) {
    LoadAccumulator& a = perThread_[std::size_t(t)];
    std::vector<std::pair<std::size_t, DiskLoad>>& list = bands_[std::size_t(band)];
    list.clear();
    for (const std::size_t p : a.order_) {
      list.emplace_back(p, a.sums_[p]);
      a.sums_[p] = DiskLoad{};
      a.touched_[p] = 0;
    }
    a.order_.clear();
  }
  // Every band ended: their sums added in band order.
  void sum() {
    loads_.assign(count_, DiskLoad{});
    for (const auto& list : bands_)
      for (const auto& [p, load] : list) loads_[p] += load;
  }
  const std::vector<DiskLoad>& loads() const { return loads_; }
  void clear() { loads_.clear(); }

 private:
  std::vector<DiskLoad> loads_;
  std::vector<LoadAccumulator> perThread_;                            // reused every step
  std::vector<std::vector<std::pair<std::size_t, DiskLoad>>> bands_;  // reused every step
  std::size_t count_ = 0;
};

}  // namespace lbdem::lbm
