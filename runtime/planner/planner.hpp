// The HTN planner: SHOP2-style forward decomposition of the root tasks in execution order, with
// backtracking over methods and variable bindings, Bayesian-network guided method and variant
// choice, agent binding, and lowering of the resulting plan into a concurrent plan graph.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compiler/driver/frontend.hpp"
#include "compiler/ir/plan_graph.hpp"
#include "runtime/planner/domain.hpp"

namespace coplan::planner {

// What to do when the most probable outcome of a `choose` query is below its threshold.
enum class Ambiguity { ask, best, fail };

// How far a search has got: reported every PlanOptions::poll_steps steps and once at its end.
struct SearchProgress {
  long long steps = 0;  // budget steps spent (see PlanOptions::max_steps)
  int depth = 0;        // tree depth of the task opened last
  double seconds = 0;   // since the search started, on PlanOptions::clock
  bool done = false;    // the last report: the search has ended, with a plan or not
};

struct PlanOptions {
  Ambiguity ambiguity = Ambiguity::ask;
  // Tree levels of the decomposition; deeper is reported as E0603. 0 follows the problem's
  // size: default_max_depth(domain).
  int max_depth = 0;
  // Steps of the search: every value tried for a method variable, every method without
  // variables tried and every operator applied, backtracking included; more is E0603.
  long long max_steps = 10'000'000;
  double default_threshold = 0.5;  // for `choose` clauses without `threshold`
  // Complete plans to compare: 1 keeps the first plan found; N > 1 searches on and keeps the
  // first of the shortest makespans among the first N alternatives it finds.
  int plans = 1;
  std::string problem;  // empty: the only problem of the root files
  // Learned tables: a network N is overlaid with DIR/<n>.json (n = N in lower case) when that
  // file exists, as `coplan run --models DIR` saves them, so a new plan follows what was learned.
  std::string models_dir;
  // Seconds the search may take (0: no limit), on `clock`, checked every `poll_steps` steps;
  // more is E0603. The clock counts seconds from any origin (empty: std::chrono::steady_clock).
  double time_limit = 0;
  std::function<double()> clock;
  // Called every `poll_steps` steps and at the end (for a progress display, or to count).
  std::function<void(const SearchProgress&)> progress;
  long long poll_steps = 1024;
};

// Lowers the problem and overlays the learned models of options.models_dir; nullptr on errors
// (reported into `sink`).
std::unique_ptr<Domain> lower_for_planning(const FrontEndResult& front, int problem,
                                           const PlanOptions& options, DiagnosticSink& sink);

// Plans a lowered problem; failures are reported into `sink` (E0601..E0605).
std::optional<ir::PlanGraph> plan(const Domain& domain, const PlanOptions& options,
                                  DiagnosticSink& sink);

struct CompileResult {
  FrontEndResult front;  // diagnostics of every phase end up in front.diagnostics
  std::optional<ir::PlanGraph> graph;
};

// Front end, lowering and planning of task files (a problem file, or a domain and a problem).
CompileResult compile_files(const std::vector<std::string>& paths, const PlanOptions& options = {});
CompileResult compile_texts(const std::vector<std::pair<std::string, std::string>>& files,
                            const PlanOptions& options = {});

std::optional<Ambiguity> parse_ambiguity(const std::string& text);

// The depth limit when PlanOptions::max_depth is 0: 16 levels per object and initial fact, and
// at least 10000. The search keeps its stack on the heap, so depth costs memory only (a few
// hundred bytes a level); the limit stops a recursion that plans an action at every level.
int default_max_depth(const Domain& domain);

}  // namespace coplan::planner
