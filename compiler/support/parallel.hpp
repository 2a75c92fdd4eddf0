// Work split over threads by the front end's phases (parsing stretches of a large file,
// checking ranges of declarations).
#pragma once

#include <cstddef>
#include <functional>

namespace coplan {

// How many threads to use for `items` pieces of work with at least `min_items` each: `wanted`
// (0: one per core), at most 8, at least 1.
std::size_t thread_count(int wanted, std::size_t items, std::size_t min_items);

// Runs work(0) … work(n - 1) at once: work(0) on this thread, the others on threads of their own
// (or on this one, after it, when no more threads can be had). Returns when all are done and
// rethrows the first exception any of them threw, in index order.
void run_parallel(std::size_t n, const std::function<void(std::size_t)>& work);

}  // namespace coplan
