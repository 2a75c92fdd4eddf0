#include "runtime/planner/progress.hpp"

#include <cstdio>

namespace coplan::planner {

namespace {

std::string count_text(long long n) {
  char buf[32];
  const double v = static_cast<double>(n);
  if (n < 1000) {
    std::snprintf(buf, sizeof buf, "%lld", n);
  } else if (n < 999'950) {
    std::snprintf(buf, sizeof buf, "%.1fk", v / 1e3);
  } else if (n < 999'950'000) {
    std::snprintf(buf, sizeof buf, "%.1fM", v / 1e6);
  } else {
    std::snprintf(buf, sizeof buf, "%.1fG", v / 1e9);
  }
  return buf;
}

}  // namespace

std::string progress_text(const SearchProgress& p) {
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f s", p.seconds);
  return "searching: " + count_text(p.steps) + " steps, depth " + std::to_string(p.depth) + ", " +
         seconds;
}

bool show_progress(bool is_terminal, bool quiet) {
  return is_terminal && !quiet;
}

void ProgressLine::operator()(const SearchProgress& p) {
  if (!enabled_) return;
  if (p.done) {
    if (shown_) out_ << "\r\x1b[K" << std::flush;  // erase the line
    shown_ = false;
    return;
  }
  if (p.seconds < kDelay || (shown_ && p.seconds - last_ < kRefresh)) return;
  out_ << '\r' << progress_text(p) << "\x1b[K" << std::flush;
  shown_ = true;
  last_ = p.seconds;
}

}  // namespace coplan::planner
