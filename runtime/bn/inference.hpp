// Exact inference by variable elimination.
//
// For each query shape (query node and set of evidence nodes) the engine builds a Plan once:
// barren nodes (not ancestors of query or evidence) are pruned, each remaining CPT becomes a factor
// restricted to the evidence and read in place, variables are eliminated in min-fill order, and
// every product / sum-out step is stored as its loop variables with one stride per input (no
// per-entry index maps), so that building a plan costs graph work only. A run walks each step's
// product as an odometer and skips every entry below a zero of a completed input. Plans read the
// CPT values at call time, so they stay valid when tables change (learning); they do not survive
// structural edits (build a new Engine).
//
// An Engine is not thread-safe (it owns the planner's buffers, a workspace and the plan cache):
// use one per thread.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

struct Argmax {
  int value = -1;          // index of the most probable value (-1 when the evidence is impossible)
  double probability = 0;  // its posterior probability
  bool ambiguous = true;   // probability < threshold
};

// The most probable entry of a distribution; ties go to the lowest index.
Argmax argmax_of(std::span<const double> distribution, double threshold);

struct Plan;
class Planner;

// What one plan does: the variables taking part (its planning is graph work over them), its
// steps, and Σ over the steps of product entries × (inputs + 1) (one run, before zeros are
// skipped).
struct PlanWork {
  std::uint64_t variables = 0;
  std::uint64_t steps = 0;
  std::uint64_t products = 0;
};

class Engine {
 public:
  // The network must be validated and must outlive the engine.
  explicit Engine(const Network& net);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // P(query | evidence); error if the evidence is invalid or has probability zero.
  Result<std::vector<double>> posterior(NodeId query, const Evidence& evidence);
  // Same, writing into `out` (size cardinality(query)); returns P(evidence).
  Result<double> posterior(NodeId query, const Evidence& evidence, std::span<double> out);
  // P(evidence) (1 for empty evidence).
  Result<double> evidence_probability(const Evidence& evidence);
  // Most probable value of `query` given the evidence; ambiguous when its probability < threshold.
  Result<Argmax> argmax(NodeId query, const Evidence& evidence, double threshold = 0.0);
  // Unnormalised joint P(kept, evidence) over `kept` (distinct, not observed), laid out row-major
  // over `kept` sorted by NodeId, last fastest. Used to precompile queries.
  Result<std::vector<double>> joint(std::vector<NodeId> kept, const Evidence& evidence);

  // The work of one posterior(query, evidence) from cold: the square of the variables taking
  // part (planning) plus Σ over the plan's steps of product entries × (inputs + 1) (one run,
  // before zeros are skipped). Plans and caches the query.
  Result<std::uint64_t> plan_cost(NodeId query, const Evidence& evidence);
  // The same work, by kind. Plans and caches the query.
  Result<PlanWork> plan_work(NodeId query, const Evidence& evidence);

  std::size_t cached_plans() const { return plans_.size(); }
  void clear_cache();

 private:
  Result<const Plan*> plan_for(const std::vector<NodeId>& kept, const Evidence& evidence);
  Result<double> run(const std::vector<NodeId>& kept, const Evidence& evidence,
                     std::span<double> out);

  const Network& net_;
  std::unique_ptr<Planner> planner_;
  std::map<std::vector<int>, std::unique_ptr<Plan>> plans_;
  std::vector<NodeId> kept_;
  std::vector<int> key_;
  std::vector<int> values_;
  std::vector<double> work_;
  std::vector<const double*> inputs_;
  std::vector<int> offsets_;
};

// Brute-force enumeration of the full joint; exponential, for tests on small networks.
Result<std::vector<double>> enumerate_posterior(const Network& net, NodeId query,
                                                const Evidence& evidence,
                                                double* p_evidence = nullptr);

}  // namespace coplan::bn
