#include "runtime/executor/event_loop.hpp"

#include <algorithm>
#include <chrono>

namespace coplan::exec {

namespace {

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The longest single wait of next(); it waits again after it.
constexpr std::int64_t kLongestWaitNs = std::int64_t{3600} * 1'000'000'000;

}  // namespace

Micros saturating_add(Micros a, Micros b) {
  a = std::clamp<Micros>(a, 0, kLatest);
  b = std::clamp<Micros>(b, -kLatest, kLatest);  // |a + b| <= 2 * kLatest: no overflow
  return std::clamp<Micros>(a + b, 0, kLatest);
}

EventLoop::EventLoop(ClockMode mode) : mode_(mode), start_ns_(steady_ns()) {}

Micros EventLoop::real_now() const {
  return (steady_ns() - start_ns_) / 1000;
}

Micros EventLoop::now() const {
  if (mode_ == ClockMode::real_time) return real_now();
  std::lock_guard lock(mutex_);
  return virtual_now_;
}

void EventLoop::post(Event event) {
  {
    std::lock_guard lock(mutex_);
    ready_.push_back(std::move(event));
  }
  wake_.notify_one();
}

TimerId EventLoop::post_at(Micros at, Event event) {
  TimerId id;
  {
    std::lock_guard lock(mutex_);
    at = std::clamp<Micros>(at, 0, kLatest);
    if (mode_ == ClockMode::virtual_time && at < virtual_now_) at = virtual_now_;
    id = {at, ++seq_};
    timers_.emplace(std::make_pair(id.at, id.seq), std::move(event));
  }
  wake_.notify_one();
  return id;
}

void EventLoop::cancel(TimerId id) {
  if (!id.valid()) return;
  std::lock_guard lock(mutex_);
  timers_.erase({id.at, id.seq});
}

bool EventLoop::has_timers() const {
  std::lock_guard lock(mutex_);
  return !timers_.empty();
}

void EventLoop::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  wake_.notify_all();
}

std::optional<Event> EventLoop::pop_ready(Micros now) {
  if (!ready_.empty()) {
    Event e = std::move(ready_.front());
    ready_.pop_front();
    return e;
  }
  if (!timers_.empty() && timers_.begin()->first.first <= now) {
    auto node = timers_.extract(timers_.begin());
    return std::move(node.mapped());
  }
  return std::nullopt;
}

std::optional<Event> EventLoop::next() {
  std::unique_lock lock(mutex_);
  if (mode_ == ClockMode::virtual_time) {
    if (ready_.empty() && !timers_.empty()) {
      virtual_now_ = std::max(virtual_now_, timers_.begin()->first.first);
    }
    return pop_ready(virtual_now_);
  }
  for (;;) {
    if (auto e = pop_ready(real_now())) return e;
    if (closed_) return std::nullopt;
    if (timers_.empty()) {
      wake_.wait(lock);
    } else {
      // Timers are at most kLatest (2^62 ns) and start_ns_ is the steady clock's own reading,
      // so the deadline fits; a far one is waited for an hour at a time.
      std::int64_t due_ns = start_ns_ + timers_.begin()->first.first * 1000;
      due_ns = std::min(due_ns, steady_ns() + kLongestWaitNs);
      wake_.wait_until(lock,
                       std::chrono::steady_clock::time_point(std::chrono::nanoseconds(due_ns)));
    }
  }
}

}  // namespace coplan::exec
