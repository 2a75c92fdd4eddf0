#include "compiler/support/parallel.hpp"

#include <algorithm>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace coplan {

std::size_t thread_count(int wanted, std::size_t items, std::size_t min_items) {
  std::size_t threads = wanted > 0 ? static_cast<std::size_t>(wanted)
                                   : std::max(1u, std::thread::hardware_concurrency());
  threads = std::min({threads, std::size_t{8}, items / std::max<std::size_t>(min_items, 1)});
  return std::max<std::size_t>(threads, 1);
}

void run_parallel(std::size_t n, const std::function<void(std::size_t)>& work) {
  std::vector<std::exception_ptr> failed(n);
  auto run = [&](std::size_t i) {
    try {
      work(i);
    } catch (...) {
      failed[i] = std::current_exception();
    }
  };
  {
    std::vector<std::jthread> workers;
    std::size_t started = 1;
    try {
      for (; started < n; ++started) workers.emplace_back(run, started);
    } catch (const std::system_error&) {
      // No more threads to be had: this one does the rest.
    }
    if (n > 0) run(0);
    for (std::size_t i = started; i < n; ++i) run(i);
  }
  for (const auto& e : failed) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace coplan
