// OrderedParallel, the runner's execution scheme: results reach the commit step in item order
// whatever the thread count and however long each item takes; no more than `window` items are
// ever ahead of the commit point; a commit that says stop stops the fetching; the first
// exception (a worker's set-up, an item, a commit) is rethrown after the workers end.
#include "curation/ordered_parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

namespace ikeer::curation {
namespace {

// Item i takes a pseudo-random few hundred microseconds, so workers finish out of order.
void Work(size_t i) {
  std::this_thread::sleep_for(std::chrono::microseconds(50 + (i * 7919) % 400));
}

TEST(OrderedParallel, CommitsInItemOrderForAnyThreadCount) {
  for (int threads : {1, 2, 4}) {
    std::vector<size_t> committed;
    const size_t n = OrderedParallel<size_t>(
        40, threads, 6,
        [] {
          return [](size_t i) {
            Work(i);
            return i * i;
          };
        },
        [&](size_t& r) {
          committed.push_back(r);
          return true;
        });
    EXPECT_EQ(n, 40u);
    ASSERT_EQ(committed.size(), 40u) << threads;
    for (size_t i = 0; i < 40; ++i) EXPECT_EQ(committed[i], i * i) << threads;
  }
}

TEST(OrderedParallel, NeverRunsMoreThanTheWindowAheadOfTheCommits) {
  std::atomic<int> committed{0};
  std::atomic<int> worst_ahead{0};
  OrderedParallel<int>(
      60, 4, 5,
      [&] {
        return [&](size_t i) {
          const int ahead = static_cast<int>(i) - committed.load();
          int w = worst_ahead.load();
          while (ahead > w && !worst_ahead.compare_exchange_weak(w, ahead)) {
          }
          Work(i);
          return 0;
        };
      },
      [&](int&) {
        ++committed;
        return true;
      });
  EXPECT_EQ(committed.load(), 60);
  // Item i is fetched only while i < committed + window.
  EXPECT_LT(worst_ahead.load(), 5);
}

TEST(OrderedParallel, ACommitThatSaysStopStopsTheFetching) {
  std::atomic<int> processed{0};
  std::vector<int> committed;
  const size_t n = OrderedParallel<int>(
      100, 2, 4,
      [&] {
        return [&](size_t i) {
          ++processed;
          Work(i);
          return static_cast<int>(i);
        };
      },
      [&](int& r) {
        committed.push_back(r);
        return committed.size() < 10;
      });
  EXPECT_EQ(n, 10u);
  ASSERT_EQ(committed.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(committed[static_cast<size_t>(i)], i);
  EXPECT_LT(processed.load(), 10 + 4 + 2);  // at most a window (and the in-flight ones) more
}

TEST(OrderedParallel, TheFirstExceptionIsRethrown) {
  const auto ok_commit = [](int&) { return true; };
  EXPECT_THROW(OrderedParallel<int>(
                   20, 2, 4,
                   [] {
                     return [](size_t i) -> int {
                       if (i == 7) throw std::runtime_error("item 7");
                       return 0;
                     };
                   },
                   ok_commit),
               std::runtime_error);
  EXPECT_THROW(
      OrderedParallel<int>(
          20, 2, 4, []() -> std::function<int(size_t)> { throw std::logic_error("set-up"); },
          ok_commit),
      std::logic_error);
  EXPECT_THROW(OrderedParallel<int>(
                   20, 2, 4, [] { return [](size_t) { return 0; }; },
                   [](int&) -> bool { throw std::out_of_range("commit"); }),
               std::out_of_range);
}

}  // namespace
}  // namespace ikeer::curation
