// The HTN planner: SHOP2-style forward decomposition of the root tasks in execution order, with
// backtracking over methods and variable bindings, Bayesian-network guided method and variant
// choice, agent binding, and lowering of the resulting plan into a concurrent plan graph.
#pragma once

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

struct PlanOptions {
  Ambiguity ambiguity = Ambiguity::ask;
  int max_depth = 10'000;            // task nesting; deeper is reported as E0603
  long long max_steps = 10'000'000;  // method and operator expansions, backtracking included
  double default_threshold = 0.5;    // for `choose` clauses without `threshold`
  // Complete plans to compare: 1 keeps the first plan found; N > 1 searches on and keeps the
  // first of the shortest makespans among the first N alternatives it finds.
  int plans = 1;
  std::string problem;  // empty: the only problem of the root files
  // Learned tables: a network N is overlaid with DIR/<n>.json (n = N in lower case) when that
  // file exists, as `coplan run --models DIR` saves them, so a new plan follows what was learned.
  std::string models_dir;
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

}  // namespace coplan::planner
