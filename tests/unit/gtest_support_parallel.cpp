// The front end's thread helpers: every piece of work runs exactly once, the first exception in
// index order reaches the caller after all pieces are done, and thread counts stay in bounds.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "compiler/support/parallel.hpp"

namespace coplan {
namespace {

TEST(SupportParallel, EveryPieceRunsOnceAndTheFirstOnThisThread) {
  std::vector<int> runs(5, 0);
  std::thread::id first;
  run_parallel(runs.size(), [&](std::size_t i) {
    ++runs[i];
    if (i == 0) first = std::this_thread::get_id();
  });
  EXPECT_EQ(runs, std::vector<int>(5, 1));
  EXPECT_EQ(first, std::this_thread::get_id());
  run_parallel(0, [](std::size_t) { FAIL() << "nothing to run"; });
}

TEST(SupportParallel, TheFirstExceptionInIndexOrderIsRethrownAfterAllPieces) {
  std::atomic<int> done{0};
  try {
    run_parallel(4, [&](std::size_t i) {
      ++done;
      if (i >= 2) throw std::runtime_error("piece " + std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "piece 2");
  }
  EXPECT_EQ(done.load(), 4);
}

TEST(SupportParallel, ThreadCountsStayWithinBounds) {
  EXPECT_EQ(thread_count(4, 100, 10), 4u);
  EXPECT_EQ(thread_count(4, 25, 10), 2u);    // at least 10 items each
  EXPECT_EQ(thread_count(4, 5, 10), 1u);     // too few to split
  EXPECT_EQ(thread_count(64, 1000, 1), 8u);  // at most eight
  EXPECT_EQ(thread_count(3, 1000, 0), 3u);
  EXPECT_GE(thread_count(0, 1000, 1), 1u);  // one per core
}

}  // namespace
}  // namespace coplan
