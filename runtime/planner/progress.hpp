// The progress line of a long search on a terminal: `searching: 1.2M steps, depth 431, 12.3 s`,
// shown once the search has run for a second, rewritten in place at most four times a second
// and erased when the search ends. Nothing when the output is not a terminal or is quiet.
#pragma once

#include <ostream>
#include <string>

#include "runtime/planner/planner.hpp"

namespace coplan::planner {

// "searching: 1.2M steps, depth 431, 12.3 s".
std::string progress_text(const SearchProgress& p);

// Whether a progress line goes to a stream: only to a terminal, and not under --quiet.
bool show_progress(bool is_terminal, bool quiet);

class ProgressLine {
 public:
  static constexpr double kDelay = 1.0;     // seconds of search before the line appears
  static constexpr double kRefresh = 0.25;  // seconds between two rewrites of the line

  ProgressLine(std::ostream& out, bool enabled) : out_(out), enabled_(enabled) {}
  // The PlanOptions::progress callback.
  void operator()(const SearchProgress& p);
  bool shown() const { return shown_; }

 private:
  std::ostream& out_;
  bool enabled_;
  bool shown_ = false;
  double last_ = 0;
};

}  // namespace coplan::planner
