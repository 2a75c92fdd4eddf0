#include "runtime/bn/inference.hpp"

#include <algorithm>
#include <array>
#include <limits>

#include "runtime/bn/elimination.hpp"

namespace coplan::bn {

// One product of factors followed by an optional sum over one variable, executed without index
// maps: the loop runs over the product's variables (outer to inner) as an odometer that keeps one
// offset per input and one for the output up to date, and skips every entry below a digit at
// which a completed input, and so the product, is zero.
struct Step {
  // Ranges of Plan::ints.
  int inputs_at = 0, input_count = 0;  // factor ids, ordered by the depth they complete at
  int levels_at = 0;   // vars + 1 entries: inputs complete at depth d are [level[d], level[d + 1])
  int constants = 0;   // inputs[0, constants) have no variable in the loop
  int vars = 0;        // loop variables, outer to inner (cardinality 1 left out)
  int cards_at = 0;    // their cardinalities
  int strides_at = 0;  // per variable: input_count input strides, then the output's
  int out_offset = 0;  // in the workspace
  int out_size = 1;
  std::uint64_t product = 1;  // entries of the product
};

// A CPT restricted to the evidence, read in place: base offset from the evidence values.
struct CptSource {
  NodeId node = 0;
  int terms_at = 0, term_count = 0;  // (evidence slot, CPT stride) pairs in Plan::terms
};

struct Plan {
  std::vector<CptSource> cpts;  // factors 0 .. cpts.size() - 1
  std::vector<Step> steps;      // step j writes factor cpts.size() + j
  std::vector<int> ints;        // the steps' arrays
  std::vector<std::pair<int, int>> terms;
  int result_offset = 0;
  int result_size = 1;
  int workspace_size = 0;
  int max_inputs = 0;
  // The work of the plan: its variables squared (planning) plus Σ product entries × (inputs + 1)
  // (one run, before zeros are skipped).
  std::uint64_t cost = 0;
  PlanWork work;
};

Argmax argmax_of(std::span<const double> distribution, double threshold) {
  Argmax best;
  for (std::size_t i = 0; i < distribution.size(); ++i) {
    if (best.value < 0 || distribution[i] > best.probability) {
      best.value = static_cast<int>(i);
      best.probability = distribution[i];
    }
  }
  best.ambiguous = best.probability < threshold;
  return best;
}

// A factor being planned: its variables (sorted NodeIds) with their strides in its table.
struct PlanFactor {
  int at = 0, count = 0;  // its (variable, stride) pairs in Planner::pairs_, variables sorted
  std::uint64_t entries = 1;
  std::uint64_t mask = 0;  // its variables' local indices, when there are at most 64
};

// Builds plans; one per Engine, so that its buffers are reused from plan to plan.
class Planner {
 public:
  explicit Planner(const Network& net)
      : net_(net),
        slot_(static_cast<std::size_t>(net.size()), -1),
        mark_(static_cast<std::size_t>(net.size()), 0),
        local_(static_cast<std::size_t>(net.size()), -1) {}

  Result<std::unique_ptr<Plan>> build(const std::vector<NodeId>& kept,
                                      std::span<const NodeId> evidence) {
    for (NodeId v : evidence_) slot_[static_cast<std::size_t>(v)] = -1;
    evidence_.assign(evidence.begin(), evidence.end());
    for (std::size_t i = 0; i < evidence.size(); ++i)
      slot_[static_cast<std::size_t>(evidence[i])] = static_cast<int>(i);
    kept_ = kept;
    factors_.clear();
    live_.clear();
    pairs_.clear();
    offset_ = 0;
    plan_entries_ = 0;
    plan_ = std::make_unique<Plan>();
    cpts_.clear();
    steps_.clear();
    ints_.clear();
    terms_.clear();
    relevant_nodes();
    masks_ = relevant_.size() <= 64;
    // Planning itself: the graph work grows with the square of the variables taking part.
    plan_->cost = saturating_multiply(relevant_.size(), relevant_.size());
    plan_->work.variables = relevant_.size();
    for (NodeId n : relevant_) add_cpt_factor(n);
    if (auto s = elimination_order(); !s) return s.error();
    for (NodeId v : order_) {
      if (auto s = eliminate(v); !s) return s.error();
    }
    all_.clear();
    for (std::size_t i = 0; i < live_.size(); ++i) all_.push_back(static_cast<int>(i));
    if (auto s = combine(all_, kept_, -1); !s) return s.error();
    plan_->result_offset = steps_.back().out_offset;
    plan_->result_size = steps_.back().out_size;
    plan_->workspace_size = offset_;
    // The plan's arrays are built in the planner's buffers and copied once at their final size.
    plan_->cpts.assign(cpts_.begin(), cpts_.end());
    plan_->steps.assign(steps_.begin(), steps_.end());
    plan_->ints.assign(ints_.begin(), ints_.end());
    plan_->terms.assign(terms_.begin(), terms_.end());
    return std::move(plan_);
  }

 private:
  bool observed(NodeId n) const { return slot_[static_cast<std::size_t>(n)] >= 0; }

  // Entries of a factor over `scope`, saturating (never overflowing).
  std::uint64_t entries_of(const std::vector<NodeId>& scope) const {
    std::uint64_t size = 1;
    for (NodeId v : scope)
      size = saturating_multiply(size, static_cast<std::uint64_t>(net_.cardinality(v)));
    return size;
  }

  std::string scope_text(const std::vector<NodeId>& scope) const {
    std::string out;
    for (std::size_t i = 0; i < scope.size() && i < 8; ++i)
      out += (i ? ", " : "") + net_.node(scope[i]).name;
    if (scope.size() > 8) out += ", ... (" + std::to_string(scope.size()) + " variables)";
    return out;
  }

  Error factor_too_large(std::uint64_t entries, const std::vector<NodeId>& scope) const {
    return make_error("exact inference needs an intermediate factor of " + describe_size(entries) +
                      " entries over " + scope_text(scope) + ", over the limit of " +
                      describe_size(kMaxFactorEntries) +
                      "; give evidence on some of these variables or query fewer nodes at once");
  }

  // Counts `entries` against the plan's budget of kMaxPlanEntries.
  Status charge(std::uint64_t entries) {
    plan_entries_ = std::min<std::uint64_t>(UINT64_MAX - entries, plan_entries_) + entries;
    if (plan_entries_ <= kMaxPlanEntries) return ok_status();
    return make_error("exact inference needs a plan of more than " +
                      describe_size(kMaxPlanEntries) +
                      " entries; give evidence on more variables or query fewer nodes at once");
  }

  // Ancestors of the kept and observed nodes (others are barren and sum to one), sorted, into
  // relevant_.
  void relevant_nodes() {
    stack_.assign(kept_.begin(), kept_.end());
    stack_.insert(stack_.end(), evidence_.begin(), evidence_.end());
    relevant_.clear();
    while (!stack_.empty()) {
      NodeId n = stack_.back();
      stack_.pop_back();
      if (mark_[static_cast<std::size_t>(n)]) continue;
      mark_[static_cast<std::size_t>(n)] = 1;
      relevant_.push_back(n);
      for (NodeId p : net_.node(n).parents) {
        if (!mark_[static_cast<std::size_t>(p)]) stack_.push_back(p);
      }
    }
    std::sort(relevant_.begin(), relevant_.end());
    for (std::size_t i = 0; i < relevant_.size(); ++i) {
      mark_[static_cast<std::size_t>(relevant_[i])] = 0;
      local_[static_cast<std::size_t>(relevant_[i])] = static_cast<int>(i);
    }
  }

  // The CPT of `n` restricted to the evidence: a factor over the unobserved family members, read
  // in place from the CPT.
  void add_cpt_factor(NodeId n) {
    const Node& node = net_.node(n);
    family_.clear();  // (variable, CPT stride)
    int stride = net_.cardinality(n);
    family_.emplace_back(n, 1);
    for (auto p = node.parents.rbegin(); p != node.parents.rend(); ++p) {
      family_.emplace_back(*p, stride);
      stride *= net_.cardinality(*p);
    }
    std::sort(family_.begin(), family_.end());
    CptSource source;
    source.node = n;
    source.terms_at = static_cast<int>(terms_.size());
    PlanFactor f;
    f.at = static_cast<int>(pairs_.size());
    for (auto [v, s] : family_) {
      if (observed(v)) {
        terms_.emplace_back(slot_[static_cast<std::size_t>(v)], s);
        ++source.term_count;
      } else {
        pairs_.emplace_back(v, s);
        if (masks_) f.mask |= std::uint64_t{1} << local_[static_cast<std::size_t>(v)];
        ++f.count;
        f.entries *= static_cast<std::uint64_t>(net_.cardinality(v));
      }
    }
    cpts_.push_back(source);
    live_.push_back(static_cast<int>(factors_.size()));
    factors_.push_back(f);
  }

  std::span<const std::pair<NodeId, int>> pairs_of(int factor) const {
    const PlanFactor& f = factors_[static_cast<std::size_t>(factor)];
    return {pairs_.data() + f.at, static_cast<std::size_t>(f.count)};
  }
  bool holds(int factor, NodeId v) const {
    if (masks_) {
      const std::uint64_t mask = factors_[static_cast<std::size_t>(factor)].mask;
      return (mask >> local_[static_cast<std::size_t>(v)]) & 1;
    }
    for (auto [u, s] : pairs_of(factor)) {
      if (u == v) return true;
    }
    return false;
  }

  // Min-fill order (see elimination.hpp) over the unobserved, not kept relevant variables, on
  // the interaction graph of the restricted factors, into order_. When a variable whose clique
  // exceeds kMaxFactorEntries has to be chosen, planning stops before building anything that
  // large.
  Status elimination_order() {
    const std::size_t n = relevant_.size();
    minfill_.reset(n);
    for (std::size_t i = 0; i < n; ++i) {
      const NodeId v = relevant_[i];
      minfill_.set_variable(
          static_cast<int>(i), static_cast<std::uint64_t>(net_.cardinality(v)),
          !observed(v) && std::find(kept_.begin(), kept_.end(), v) == kept_.end());
    }
    for (std::size_t f = 0; f < factors_.size(); ++f) {
      members_.clear();
      for (auto [v, s] : pairs_of(static_cast<int>(f)))
        members_.push_back(local_[static_cast<std::size_t>(v)]);
      minfill_.connect(members_);
    }
    minfill_.start();
    order_.clear();
    while (!minfill_.done()) {
      const MinFill::Choice& c = minfill_.next();
      if (c.weight > kMaxFactorEntries) {
        std::vector<NodeId> scope{relevant_[static_cast<std::size_t>(c.variable)]};
        for (int u : c.neighbours) scope.push_back(relevant_[static_cast<std::size_t>(u)]);
        std::sort(scope.begin(), scope.end());
        return factor_too_large(c.weight, scope);
      }
      order_.push_back(relevant_[static_cast<std::size_t>(c.variable)]);
    }
    return ok_status();
  }

  Status eliminate(NodeId v) {
    inputs_.clear();
    scope_.clear();
    for (std::size_t i = 0; i < live_.size(); ++i) {
      if (!holds(live_[i], v)) continue;
      inputs_.push_back(static_cast<int>(i));
      for (auto [u, st] : pairs_of(live_[i])) scope_.push_back(u);
    }
    std::sort(scope_.begin(), scope_.end());
    scope_.erase(std::unique(scope_.begin(), scope_.end()), scope_.end());
    scope_.erase(std::find(scope_.begin(), scope_.end(), v));
    return combine(inputs_, scope_, v);
  }

  // Multiplies the live factors at positions `inputs`, sums out `summed` (-1: none) and replaces
  // the inputs by the result over `out_scope` (sorted).
  Status combine(const std::vector<int>& inputs, const std::vector<NodeId>& out_scope,
                 NodeId summed) {
    std::vector<NodeId>& scope = product_scope_;
    scope = out_scope;
    if (summed >= 0) scope.insert(std::upper_bound(scope.begin(), scope.end(), summed), summed);
    const std::uint64_t product = entries_of(scope);
    if (product > kMaxFactorEntries) return factor_too_large(product, scope);
    const std::uint64_t out_entries = entries_of(out_scope);
    if (auto s = charge(out_entries); !s) return s;
    // Inputs by size, smallest first, so that a zero is met as early as possible; the loop
    // takes each input's variables when it is its turn, so that it completes at that depth.
    std::vector<int>& ids = ids_;
    ids.clear();
    for (int i : inputs) ids.push_back(live_[static_cast<std::size_t>(i)]);
    // (an insertion sort: stable, and no buffer to allocate for these few inputs)
    for (std::size_t a = 1; a < ids.size(); ++a) {
      const int id = ids[a];
      const std::uint64_t size = factors_[static_cast<std::size_t>(id)].entries;
      std::size_t b = a;
      for (; b > 0 && factors_[static_cast<std::size_t>(ids[b - 1])].entries > size; --b)
        ids[b] = ids[b - 1];
      ids[b] = id;
    }
    std::vector<NodeId>& loop = loop_;
    loop.clear();
    std::vector<std::pair<int, int>>& order = depth_;  // (depth, position in ids)
    order.clear();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      int d = -1;
      for (auto [v, st] : pairs_of(ids[k])) {
        if (net_.cardinality(v) == 1) continue;
        auto at = std::find(loop.begin(), loop.end(), v);
        if (at == loop.end()) at = loop.insert(loop.end(), v);
        d = std::max(d, static_cast<int>(at - loop.begin()));
      }
      order.emplace_back(d, static_cast<int>(k));
    }
    // Every variable of the product is in the loop unless it has one value.
    for (NodeId v : out_scope) {
      if (net_.cardinality(v) > 1 && std::find(loop.begin(), loop.end(), v) == loop.end())
        loop.push_back(v);
    }
    std::sort(order.begin(), order.end());
    std::vector<int>& ints = ints_;
    Step step;
    const std::size_t m = loop.size(), k_count = ids.size(), width = k_count + 1;
    step.product = product;
    step.out_size = static_cast<int>(out_entries);
    step.vars = static_cast<int>(m);
    step.input_count = static_cast<int>(k_count);
    step.inputs_at = static_cast<int>(ints.size());
    for (auto [d, at] : order) {
      ints.push_back(ids[static_cast<std::size_t>(at)]);
      if (d < 0) ++step.constants;
    }
    step.levels_at = static_cast<int>(ints.size());
    for (std::size_t d = 0, k = 0; d <= m; ++d) {
      while (k < k_count && order[k].first < static_cast<int>(d)) ++k;
      ints.push_back(static_cast<int>(k));
    }
    step.cards_at = static_cast<int>(ints.size());
    for (std::size_t j = 0; j < m; ++j) ints.push_back(net_.cardinality(loop[j]));
    step.strides_at = static_cast<int>(ints.size());
    ints.resize(ints.size() + m * width, 0);
    int* strides = ints.data() + step.strides_at;
    for (std::size_t k = 0; k < k_count; ++k) {
      for (auto [v, st] : pairs_of(ids[static_cast<std::size_t>(order[k].second)])) {
        auto pos = std::find(loop.begin(), loop.end(), v);
        if (pos == loop.end()) continue;
        strides[static_cast<std::size_t>(pos - loop.begin()) * width + k] = st;
      }
    }
    PlanFactor out;
    out.at = static_cast<int>(pairs_.size());
    out.count = static_cast<int>(out_scope.size());
    out.entries = out_entries;
    pairs_.resize(pairs_.size() + out_scope.size());
    int stride = 1;
    for (std::size_t i = out_scope.size(); i-- > 0;) {
      pairs_[static_cast<std::size_t>(out.at) + i] = {out_scope[i], stride};
      if (masks_) out.mask |= std::uint64_t{1} << local_[static_cast<std::size_t>(out_scope[i])];
      auto pos = std::find(loop.begin(), loop.end(), out_scope[i]);
      if (pos != loop.end())
        strides[static_cast<std::size_t>(pos - loop.begin()) * width + k_count] = stride;
      stride *= net_.cardinality(out_scope[i]);
    }
    step.out_offset = offset_;
    offset_ += step.out_size;
    plan_->cost =
        std::min<std::uint64_t>(UINT64_MAX / 2, plan_->cost) + saturating_multiply(product, width);
    plan_->work.products = std::min<std::uint64_t>(UINT64_MAX / 2, plan_->work.products) +
                           saturating_multiply(product, width);
    ++plan_->work.steps;
    plan_->max_inputs = std::max(plan_->max_inputs, static_cast<int>(k_count));
    steps_.push_back(step);
    // Remove the inputs (keeping the others' order) and append the result.
    for (int i : inputs) live_[static_cast<std::size_t>(i)] = -1;
    live_.erase(std::remove(live_.begin(), live_.end(), -1), live_.end());
    live_.push_back(static_cast<int>(factors_.size()));
    factors_.push_back(out);
    return ok_status();
  }

  const Network& net_;
  std::vector<NodeId> kept_, evidence_;
  std::vector<int> slot_;   // per node: its evidence slot, or -1
  std::vector<char> mark_;  // per node, all 0 between plans
  std::vector<int> local_;  // per relevant node: its index in relevant_
  std::vector<NodeId> relevant_, stack_, order_;
  std::vector<PlanFactor> factors_;  // every factor: the CPTs, then each step's output
  std::vector<int> live_;            // factors not yet multiplied into a step
  std::vector<std::pair<NodeId, int>> pairs_, family_;
  std::vector<int> inputs_, ids_, all_, members_;
  std::vector<NodeId> scope_, loop_, product_scope_;
  std::vector<std::pair<int, int>> depth_;
  MinFill minfill_;
  bool masks_ = false;           // factors carry variable masks (at most 64 relevant variables)
  std::vector<CptSource> cpts_;  // the plan's arrays while it is built
  std::vector<Step> steps_;
  std::vector<int> ints_;
  std::vector<std::pair<int, int>> terms_;
  std::unique_ptr<Plan> plan_;
  int offset_ = 0;
  std::uint64_t plan_entries_ = 0;
};

namespace {

// Runs one step; `in[f]` is where factor f's table starts, `off` has room for the inputs and
// the output.
void run_step(const Step& s, const int* ints, const double* const* in, double* out, int* off) {
  std::fill(out, out + s.out_size, 0.0);
  const int k = s.input_count, width = k + 1;
  const int* input = ints + s.inputs_at;
  double base = 1;
  for (int i = 0; i < s.constants; ++i) base *= in[input[i]][0];
  const int m = s.vars;
  if (m == 0 || base == 0) {
    out[0] += m == 0 ? base : 0.0;
    return;
  }
  for (int i = 0; i <= k; ++i) off[i] = 0;
  // Only the loop's own digits are cleared (a full clear of both arrays cost more than a small
  // step's whole product).
  std::array<int, 64> digit;
  std::array<double, 64> prod;
  std::fill(digit.begin(), digit.begin() + m, 0);
  const int* card = ints + s.cards_at;
  const int* stride = ints + s.strides_at;
  const int* level = ints + s.levels_at;
  const int last = m - 1;
  const int* inner = stride + last * width;
  int j = 0;
  while (true) {
    if (j < last) {
      double p = j ? prod[static_cast<std::size_t>(j - 1)] : base;
      for (int i = level[j]; i < level[j + 1]; ++i) p *= in[input[i]][off[i]];
      if (p != 0) {
        prod[static_cast<std::size_t>(j)] = p;
        ++j;
        continue;
      }
    } else {
      // The innermost variable: one run over its values.
      const double p0 = j ? prod[static_cast<std::size_t>(j - 1)] : base;
      const int n = card[last], lo = level[last], hi = level[last + 1];
      for (int d = 0; d < n; ++d) {
        double p = p0;
        for (int i = lo; i < hi; ++i) p *= in[input[i]][off[i] + d * inner[i]];
        out[off[k] + d * inner[k]] += p;
      }
      if (j == 0) return;
      --j;
    }
    // Next value of digit j; at its end, back to the digit above.
    while (true) {
      const int* st = stride + j * width;
      if (++digit[static_cast<std::size_t>(j)] < card[j]) {
        for (int i = 0; i <= k; ++i) off[i] += st[i];
        break;
      }
      const int back = card[j] - 1;
      for (int i = 0; i <= k; ++i) off[i] -= back * st[i];
      digit[static_cast<std::size_t>(j)] = 0;
      if (j == 0) return;
      --j;
    }
  }
}

void execute(const Network& net, const Plan& plan, const int* values, double* ws,
             std::vector<const double*>& in, std::vector<int>& off) {
  in.resize(plan.cpts.size() + plan.steps.size());
  off.resize(static_cast<std::size_t>(plan.max_inputs) + 1);
  for (std::size_t f = 0; f < plan.cpts.size(); ++f) {
    int base = 0;
    const CptSource& c = plan.cpts[f];
    for (int t = c.terms_at; t < c.terms_at + c.term_count; ++t) {
      const auto [slot, stride] = plan.terms[static_cast<std::size_t>(t)];
      base += values[slot] * stride;
    }
    in[f] = net.cpt(c.node) + base;
  }
  for (std::size_t j = 0; j < plan.steps.size(); ++j) {
    const Step& s = plan.steps[j];
    run_step(s, plan.ints.data(), in.data(), ws + s.out_offset, off.data());
    in[plan.cpts.size() + j] = ws + s.out_offset;
  }
}

}  // namespace

Engine::Engine(const Network& net) : net_(net), planner_(std::make_unique<Planner>(net)) {}
Engine::~Engine() = default;

void Engine::clear_cache() {
  plans_.clear();
}

Result<const Plan*> Engine::plan_for(const std::vector<NodeId>& kept, const Evidence& evidence) {
  if (!net_.validated()) return make_error("the network has not been validated");
  if (auto s = check_evidence(net_, evidence); !s) return s.error();
  std::vector<Observation> sorted(evidence.begin(), evidence.end());
  std::sort(sorted.begin(), sorted.end(), [](auto a, auto b) { return a.node < b.node; });
  sorted.erase(
      std::unique(sorted.begin(), sorted.end(), [](auto a, auto b) { return a.node == b.node; }),
      sorted.end());
  key_.assign(kept.begin(), kept.end());
  key_.push_back(-1);
  values_.clear();
  for (const Observation& o : sorted) {
    key_.push_back(o.node);
    values_.push_back(o.value);
  }
  auto it = plans_.find(key_);
  if (it != plans_.end()) return static_cast<const Plan*>(it->second.get());
  const std::span<const NodeId> ev_nodes(key_.data() + kept.size() + 1,
                                         key_.size() - kept.size() - 1);
  auto plan = planner_->build(kept, ev_nodes);
  if (!plan) return plan.error();
  const Plan* raw = plan->get();
  plans_.emplace(key_, std::move(*plan));
  return raw;
}

Result<double> Engine::run(const std::vector<NodeId>& kept, const Evidence& evidence,
                           std::span<double> out) {
  auto plan = plan_for(kept, evidence);
  if (!plan) return plan.error();
  const Plan& p = **plan;
  if (work_.size() < static_cast<std::size_t>(p.workspace_size))
    work_.resize(static_cast<std::size_t>(p.workspace_size));
  execute(net_, p, values_.data(), work_.data(), inputs_, offsets_);
  double total = 0;
  for (int i = 0; i < p.result_size; ++i) {
    out[static_cast<std::size_t>(i)] = work_[static_cast<std::size_t>(p.result_offset + i)];
    total += out[static_cast<std::size_t>(i)];
  }
  return total;
}

Result<double> Engine::posterior(NodeId query, const Evidence& evidence, std::span<double> out) {
  if (query < 0 || query >= net_.size())
    return make_error("query names node id " + std::to_string(query) + ", which does not exist");
  const std::size_t card = static_cast<std::size_t>(net_.cardinality(query));
  if (out.size() != card)
    return make_error("posterior output has the wrong size", net_.node(query).name);
  auto observed =
      std::find_if(evidence.begin(), evidence.end(), [&](auto o) { return o.node == query; });
  double scalar = 0;
  // (the engine's own vector: a one-node query allocates nothing once a plan is cached)
  std::vector<NodeId>& kept = kept_;
  kept.clear();
  if (observed == evidence.end()) kept.push_back(query);
  auto total = run(kept, evidence, kept.empty() ? std::span<double>(&scalar, 1) : out);
  if (!total) return total;
  if (!(*total > 0)) return make_error("the evidence has probability zero", net_.node(query).name);
  if (kept.empty()) {
    std::fill(out.begin(), out.end(), 0.0);
    out[static_cast<std::size_t>(observed->value)] = 1.0;
  } else {
    for (double& x : out) x /= *total;
  }
  return *total;
}

Result<PlanWork> Engine::plan_work(NodeId query, const Evidence& evidence) {
  if (query < 0 || query >= net_.size())
    return make_error("query names node id " + std::to_string(query) + ", which does not exist");
  std::vector<NodeId>& kept = kept_;
  kept.clear();
  if (std::none_of(evidence.begin(), evidence.end(), [&](auto o) { return o.node == query; }))
    kept.push_back(query);
  auto plan = plan_for(kept, evidence);
  if (!plan) return plan.error();
  return (*plan)->work;
}

Result<std::uint64_t> Engine::plan_cost(NodeId query, const Evidence& evidence) {
  if (query < 0 || query >= net_.size())
    return make_error("query names node id " + std::to_string(query) + ", which does not exist");
  std::vector<NodeId>& kept = kept_;
  kept.clear();
  if (std::none_of(evidence.begin(), evidence.end(), [&](auto o) { return o.node == query; }))
    kept.push_back(query);
  auto plan = plan_for(kept, evidence);
  if (!plan) return plan.error();
  return (*plan)->cost;
}

Result<std::vector<double>> Engine::posterior(NodeId query, const Evidence& evidence) {
  if (query < 0 || query >= net_.size())
    return make_error("query names node id " + std::to_string(query) + ", which does not exist");
  std::vector<double> out(static_cast<std::size_t>(net_.cardinality(query)));
  auto total = posterior(query, evidence, out);
  if (!total) return total.error();
  return out;
}

Result<double> Engine::evidence_probability(const Evidence& evidence) {
  double p = 0;
  return run({}, evidence, std::span<double>(&p, 1));
}

Result<Argmax> Engine::argmax(NodeId query, const Evidence& evidence, double threshold) {
  auto post = posterior(query, evidence);
  if (!post) return post.error();
  return argmax_of(*post, threshold);
}

Result<std::vector<double>> Engine::joint(std::vector<NodeId> kept, const Evidence& evidence) {
  std::sort(kept.begin(), kept.end());
  std::uint64_t size = 1;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (kept[i] < 0 || kept[i] >= net_.size()) return make_error("joint: node id out of range");
    if (i > 0 && kept[i] == kept[i - 1])
      return make_error("joint: node listed twice", net_.node(kept[i]).name);
    for (const Observation& o : evidence) {
      if (o.node == kept[i])
        return make_error("joint: node is also observed", net_.node(kept[i]).name);
    }
    size = saturating_multiply(size, static_cast<std::uint64_t>(net_.cardinality(kept[i])));
    if (size > kMaxFactorEntries) {
      return make_error("joint: a table over these nodes would have " + describe_size(size) +
                        " entries, over the limit of " + describe_size(kMaxFactorEntries));
    }
  }
  std::vector<double> out(static_cast<std::size_t>(size));
  auto total = run(kept, evidence, out);
  if (!total) return total.error();
  return out;
}

Result<std::vector<double>> enumerate_posterior(const Network& net, NodeId query,
                                                const Evidence& evidence, double* p_evidence) {
  if (!net.validated()) return make_error("the network has not been validated");
  if (auto s = check_evidence(net, evidence); !s) return s.error();
  std::uint64_t total = 1;
  for (NodeId n = 0; n < net.size(); ++n) {
    total = saturating_multiply(total, static_cast<std::uint64_t>(net.cardinality(n)));
    if (total > 10'000'000) return make_error("network too large to enumerate");
  }
  std::vector<int> a(static_cast<std::size_t>(net.size()), 0);
  std::vector<double> post(static_cast<std::size_t>(net.cardinality(query)), 0.0);
  for (std::uint64_t k = 0; k < total; ++k) {
    bool consistent = true;
    for (const Observation& o : evidence)
      consistent = consistent && a[static_cast<std::size_t>(o.node)] == o.value;
    if (consistent) {
      double p = 1;
      for (NodeId n = 0; n < net.size(); ++n)
        p *= net.probability(n, net.row_of(n, a), a[static_cast<std::size_t>(n)]);
      post[static_cast<std::size_t>(a[static_cast<std::size_t>(query)])] += p;
    }
    for (NodeId n = net.size(); n-- > 0;) {
      if (++a[static_cast<std::size_t>(n)] < net.cardinality(n)) break;
      a[static_cast<std::size_t>(n)] = 0;
    }
  }
  double sum = 0;
  for (double p : post) sum += p;
  if (p_evidence) *p_evidence = sum;
  if (!(sum > 0)) return make_error("the evidence has probability zero");
  for (double& p : post) p /= sum;
  return post;
}

}  // namespace coplan::bn
