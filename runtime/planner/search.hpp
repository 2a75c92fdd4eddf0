// The search behind planner::plan(): an explicit-stack depth-first decomposition (no recursion
// over the plan, so long plans cannot overflow the stack) with choice points for methods and
// bindings, and the records that plan_graph.cpp turns into the plan graph.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "runtime/planner/domain.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/planner/state.hpp"

namespace coplan::planner {

struct FactRef {
  int pred;
  std::uint64_t key;
  int value;
};

// One node of the decomposition tree: a block of a method body or a call.
struct TreeNode {
  int parent = -1;
  Step::Kind kind = Step::Kind::Call;
  bool is_operator = false;
  int callee = -1;
  int args_at = 0, nargs = 0;
  int method = -1;  // for task calls: the method applied
  int depth = 0;
  std::size_t opened_at = 0;   // for task calls: how many actions were planned when it opened
  std::uint64_t state_at = 0;  // for task calls: the state's hash when it opened
};

struct Action {
  int op = -1;
  int args_at = 0;
  int tree = -1;
  int variant = -1;
  std::vector<double> posterior;  // over the operator's `among` values
  std::vector<int> evidence;      // the variant query's evidence, a value index per node
  std::vector<FactRef> reads, writes;
};

// An ambiguous choice: a `choose` query of the task call at `tree` (action -1), or the variant
// of action `action` (whose call is `tree`). `probabilities` are over every value of the node
// for a choose, over the `among` values (normalised among them) for a variant; `evidence` holds
// the value index of each evidence node of the query.
struct AskRecord {
  int tree = -1;
  int chosen = -1;
  std::vector<double> probabilities;
  int action = -1;
  std::vector<int> evidence;
};

// The evidence of a task call's `choose` query (a value index per evidence node).
struct ChoiceRecord {
  int tree = -1;
  std::vector<int> evidence;
};

// Everything the plan graph is built from.
struct SearchResult {
  std::vector<int> pool;  // arguments of tree nodes and actions
  std::vector<TreeNode> tree;
  std::vector<Action> actions;
  std::vector<AskRecord> asks;
  std::vector<ChoiceRecord> choices;  // of the tasks of a complete plan
};

std::optional<SearchResult> search(const Domain& d, const PlanOptions& options,
                                   DiagnosticSink& sink);

// Constraints for re-planning (replan.hpp): operator instances (by ground label, e.g.
// "get(left_arm, RL)") that must not be used at all (variant "") or not with a variant, and
// outcomes of `choose` queries fixed per ground task call (an answer given at an ask point).
struct SearchHooks {
  struct Exclusion {
    std::string op, variant;
  };
  std::vector<Exclusion> exclude;
  std::map<std::string, std::string> outcomes;  // "bring(LL)" -> "Act"
  bool excluded(const std::string& op, const std::string& variant) const;
};

std::optional<SearchResult> search(const Domain& d, const PlanOptions& options,
                                   const SearchHooks& hooks, DiagnosticSink& sink);

// Builds the plan graph (edges, reduction, derived figures) from a successful search.
ir::PlanGraph build_graph(const Domain& d, const SearchResult& r);

// "name(a, b)" for a ground atom.
std::string ground(const Domain& d, int pred, const std::vector<int>& args);
std::string call_text(const Domain& d, const TreeNode& node, const std::vector<int>& pool);

}  // namespace coplan::planner
