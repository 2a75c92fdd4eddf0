// The HTML report of one run, or of two side by side (docs/report.md): one self-contained file
// (inline SVG, CSS and a small script; nothing loaded from the network) with the run's Gantt
// timeline, its summary figures, the plan graph, the Bayesian-network posteriors behind every
// choice and what the run learned.
#pragma once

#include <string>
#include <vector>

#include "runtime/report/run_record.hpp"

namespace coplan::report {

struct ReportOptions {
  bool plan_graph = true;  // draw each run's plan graph (Graphviz)
  // A plan of more actions is not drawn (its layout would take minutes); `coplan graph` still
  // draws it.
  std::size_t max_drawn_actions = 600;
  // Above this many attempts in a run, the full-zoom timeline draws each lane's busy stretches
  // (one rect per pixel column at most) and the script draws the attempts once zoomed in.
  std::size_t detail_limit = 3000;
};

// One run (a report) or two (a comparison on one time axis, with the makespan difference).
std::string html_report(const std::vector<Run>& runs, const ReportOptions& options = {});

// The report of a trace (its text, named `trace_name` in messages and on the page) written to
// `path` atomically. "" or why not ("run.jsonl:7: ..." for a bad trace).
std::string write_report(const std::string& trace_text, const std::string& trace_name,
                         const std::string& path, const ReportOptions& options = {});

}  // namespace coplan::report
