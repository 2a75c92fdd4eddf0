// The executor's event queue and clock. Events are either posted for now or scheduled at a time.
// Real clock: next() sleeps on a condition variable until an event is posted or the earliest
// timer is due. Virtual clock: nothing sleeps; when no event is ready, time jumps to the earliest
// timer. Events at equal times come out in the order they were posted, so virtual runs are
// deterministic. post/post_at/cancel/now are thread-safe; next() is called by one thread.
// Times are saturated, never overflowed: a timer later than kLatest (about 146 years) is kept
// at kLatest, a negative or past one is due at once, and a delay adds to now() without wrapping.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "runtime/executor/event.hpp"

namespace coplan::exec {

enum class ClockMode { virtual_time, real_time };

// The latest time a timer can have: 2^62 ns, so that nanosecond deadlines on the real clock
// cannot overflow.
inline constexpr Micros kLatest = (Micros{1} << 62) / 1000;

// a + b, held within [0, kLatest].
Micros saturating_add(Micros a, Micros b);

struct TimerId {
  Micros at = -1;
  std::uint64_t seq = 0;
  bool valid() const { return at >= 0; }
};

class EventLoop {
 public:
  explicit EventLoop(ClockMode mode);

  ClockMode mode() const { return mode_; }
  Micros now() const;
  void post(Event event);
  TimerId post_at(Micros at, Event event);
  TimerId post_after(Micros delay, Event event) {
    return post_at(saturating_add(now(), delay), std::move(event));
  }
  void cancel(TimerId id);
  bool has_timers() const;
  // The next event, waiting for it under the real clock. Virtual clock: nullopt when nothing is
  // queued. Real clock: nullopt only after close().
  std::optional<Event> next();
  // Wakes a waiting next() and makes it return nullopt once the queue is empty.
  void close();

 private:
  Micros real_now() const;
  std::optional<Event> pop_ready(Micros now);

  ClockMode mode_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Event> ready_;
  std::map<std::pair<Micros, std::uint64_t>, Event> timers_;
  std::uint64_t seq_ = 0;
  Micros virtual_now_ = 0;
  std::int64_t start_ns_ = 0;
  bool closed_ = false;
};

}  // namespace coplan::exec
