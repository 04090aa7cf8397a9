// The hand-out of an update's bands to the threads (band_queue.h): every band goes to exactly
// one thread, on any team and any number of shares, and a thread takes its own share from the
// front before it takes others' from their back.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <vector>

#include "band_queue.h"

using lbdem::lbm::BandQueue;

namespace {

// The bands each thread of a team of `team` took, all of them in one list.
std::vector<int> takeAll(BandQueue& queue, int team) {
  std::vector<std::vector<int>> taken{std::size_t(team)};
#pragma omp parallel num_threads(team)
  {
    const int t = omp_get_thread_num();
    for (int band; (band = queue.next(t)) >= 0;) taken[std::size_t(t)].push_back(band);
  }
  std::vector<int> all;
  for (const auto& list : taken) all.insert(all.end(), list.begin(), list.end());
  return all;
}

}  // namespace

TEST(BandQueue, EveryBandGoesToExactlyOneThread) {
  BandQueue queue;
  for (int bands : {0, 1, 5, 50, 4096}) {
    for (int shares : {1, 2, 3, 7}) {
      for (int team : {1, 2, 3, 4}) {
        for (int repeat = 0; repeat < 20; ++repeat) {
          queue.reset(bands, shares);
          std::vector<int> all = takeAll(queue, team);
          std::sort(all.begin(), all.end());
          std::vector<int> expected(static_cast<std::size_t>(bands));
          for (int b = 0; b < bands; ++b) expected[std::size_t(b)] = b;
          ASSERT_EQ(all, expected) << bands << " bands, " << shares << " shares, team " << team;
        }
      }
    }
  }
}

TEST(BandQueue, AThreadTakesItsShareFromTheFrontThenTheOthersFromTheBack) {
  BandQueue queue;
  queue.reset(10, 2);  // shares [0, 5) and [5, 10)
  std::vector<int> order;
  for (int band; (band = queue.next(0)) >= 0;) order.push_back(band);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4, 9, 8, 7, 6, 5}));
  // Reused for another update: the shares start again.
  queue.reset(4, 2);
  EXPECT_EQ(queue.next(1), 2);
  EXPECT_EQ(queue.next(0), 0);
  EXPECT_EQ(queue.next(1), 3);
  EXPECT_EQ(queue.next(1), 1);  // share 1 done: the back of share 0
  EXPECT_EQ(queue.next(0), -1);
}
