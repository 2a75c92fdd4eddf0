#include "runtime/bn/inference.hpp"

#include <algorithm>
#include <limits>
#include <set>
#include <tuple>

namespace coplan::bn {

namespace {

// A factor being planned: its variables (sorted NodeIds) and where its values live.
struct PlanFactor {
  std::vector<NodeId> scope;
  int offset = 0;
};

}  // namespace

struct InitFactor {
  NodeId node = 0;
  int offset = 0;
  std::vector<int> cpt_index;                       // CPT position per entry, evidence at value 0
  std::vector<std::pair<int, int>> evidence_terms;  // (evidence slot, CPT stride)
};

// One product of factors followed by an optional sum over one variable.
struct Step {
  std::vector<int> inputs;  // workspace offsets
  std::vector<int> maps;    // inputs.size() blocks of product_size indices
  int product_size = 1;
  int out_offset = 0;
  int out_size = 1;
  std::vector<int> out_map;  // product entry -> output entry
};

struct Plan {
  std::vector<InitFactor> factors;
  std::vector<Step> steps;
  int result_offset = 0;
  int result_size = 1;
  int scratch_offset = 0;
  int workspace_size = 0;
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

namespace {

class PlanBuilder {
 public:
  PlanBuilder(const Network& net, const std::vector<NodeId>& kept,
              const std::vector<NodeId>& evidence)
      : net_(net), kept_(kept), slot_(static_cast<std::size_t>(net.size()), -1) {
    for (std::size_t i = 0; i < evidence.size(); ++i)
      slot_[static_cast<std::size_t>(evidence[i])] = static_cast<int>(i);
  }

  Result<std::unique_ptr<Plan>> build() {
    plan_ = std::make_unique<Plan>();
    std::vector<NodeId> relevant = relevant_nodes();
    for (NodeId n : relevant) {
      if (auto s = add_cpt_factor(n); !s) return s.error();
    }
    auto order = elimination_order(relevant);
    if (!order) return order.error();
    for (NodeId v : *order) {
      if (auto s = eliminate(v); !s) return s.error();
    }
    std::vector<int> all(factors_.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    auto result = combine(all, kept_, -1);
    if (!result) return result.error();
    plan_->result_offset = factors_[static_cast<std::size_t>(*result)].offset;
    plan_->result_size = size_of(kept_);
    plan_->scratch_offset = offset_;
    plan_->workspace_size = offset_ + max_product_;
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
  // For scopes already checked against kMaxFactorEntries.
  int size_of(const std::vector<NodeId>& scope) const {
    return static_cast<int>(entries_of(scope));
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

  // Ancestors of the kept and observed nodes (others are barren and sum to one).
  std::vector<NodeId> relevant_nodes() const {
    std::vector<char> mark(static_cast<std::size_t>(net_.size()), 0);
    std::vector<NodeId> stack = kept_;
    for (NodeId n = 0; n < net_.size(); ++n) {
      if (observed(n)) stack.push_back(n);
    }
    std::vector<NodeId> out;
    while (!stack.empty()) {
      NodeId n = stack.back();
      stack.pop_back();
      if (mark[static_cast<std::size_t>(n)]) continue;
      mark[static_cast<std::size_t>(n)] = 1;
      out.push_back(n);
      for (NodeId p : net_.node(n).parents) stack.push_back(p);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  int allocate(int size) {
    int at = offset_;
    offset_ += size;
    return at;
  }

  // The CPT of `n` restricted to the evidence, as a factor over the unobserved family members.
  Status add_cpt_factor(NodeId n) {
    const Node& node = net_.node(n);
    std::vector<std::pair<NodeId, int>> family;  // (variable, CPT stride)
    int stride = net_.cardinality(n);
    family.emplace_back(n, 1);
    for (auto p = node.parents.rbegin(); p != node.parents.rend(); ++p) {
      family.emplace_back(*p, stride);
      stride *= net_.cardinality(*p);
    }
    std::sort(family.begin(), family.end());
    InitFactor init;
    init.node = n;
    PlanFactor f;
    std::vector<int> strides;
    for (auto [v, s] : family) {
      if (observed(v)) {
        init.evidence_terms.emplace_back(slot_[static_cast<std::size_t>(v)], s);
      } else {
        f.scope.push_back(v);
        strides.push_back(s);
      }
    }
    // A restricted CPT is no larger than the CPT (at most kMaxTableEntries entries).
    if (auto s = charge(2 * entries_of(f.scope)); !s) return s;
    const int size = size_of(f.scope);
    init.cpt_index.resize(static_cast<std::size_t>(size));
    fill_maps(f.scope, {&strides, 1}, {init.cpt_index.data()});
    f.offset = init.offset = allocate(size);
    plan_->factors.push_back(std::move(init));
    factors_.push_back(std::move(f));
    return ok_status();
  }

  // For every entry e of a table over `scope` (last variable fastest) and every map k,
  // outs[k][e] = Σ_i digit_i(e) · strides[k][i], kept up to date as the digits count up rather
  // than recomputed per entry.
  void fill_maps(const std::vector<NodeId>& scope, std::span<const std::vector<int>> strides,
                 std::initializer_list<int*> out_list) {
    outs_.assign(out_list.begin(), out_list.end());
    fill_maps(scope, strides);
  }
  void fill_maps(const std::vector<NodeId>& scope, std::span<const std::vector<int>> strides) {
    const std::size_t vars = scope.size(), maps = outs_.size();
    digits_.assign(vars, 0);
    at_.assign(maps, 0);
    const int size = size_of(scope);
    for (int e = 0; e < size; ++e) {
      for (std::size_t k = 0; k < maps; ++k) outs_[k][e] = at_[k];
      for (std::size_t i = vars; i-- > 0;) {
        const int card = net_.cardinality(scope[i]);
        if (++digits_[i] < card) {
          for (std::size_t k = 0; k < maps; ++k) at_[k] += strides[k][i];
          break;
        }
        digits_[i] = 0;
        for (std::size_t k = 0; k < maps; ++k) at_[k] -= (card - 1) * strides[k][i];
      }
    }
  }

  // Min-fill greedy order (ties: smallest clique weight, then lowest NodeId) over the unobserved,
  // not kept relevant variables. The interaction graph is kept as sorted adjacency lists over the
  // relevant variables and only the scores that an elimination can change are recomputed. A
  // variable whose clique would exceed kMaxFactorEntries is chosen last; when it has to be chosen,
  // the elimination needs a factor that large and planning stops before building it.
  Result<std::vector<NodeId>> elimination_order(const std::vector<NodeId>& relevant) const {
    const std::size_t n = relevant.size();
    auto local = [&](NodeId v) {
      return static_cast<int>(std::lower_bound(relevant.begin(), relevant.end(), v) -
                              relevant.begin());
    };
    std::vector<std::vector<int>> adj(n);
    for (const PlanFactor& f : factors_) {
      for (NodeId a : f.scope) {
        for (NodeId b : f.scope) {
          if (a != b) adj[static_cast<std::size_t>(local(a))].push_back(local(b));
        }
      }
    }
    for (auto& list : adj) {
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    auto adjacent = [&](int a, int b) {
      const auto& list = adj[static_cast<std::size_t>(a)];
      return std::binary_search(list.begin(), list.end(), b);
    };
    auto card = [&](int i) {
      return static_cast<std::uint64_t>(net_.cardinality(relevant[static_cast<std::size_t>(i)]));
    };
    using Score = std::tuple<std::uint64_t, std::uint64_t, int>;  // (fill, weight, variable)
    auto score = [&](int i) {
      const auto& nb = adj[static_cast<std::size_t>(i)];
      std::uint64_t weight = card(i);
      for (int u : nb) weight = saturating_multiply(weight, card(u));
      if (weight > kMaxFactorEntries) return Score{UINT64_MAX, weight, i};
      std::uint64_t fill = 0;
      for (std::size_t a = 0; a < nb.size(); ++a) {
        for (std::size_t b = a + 1; b < nb.size(); ++b) fill += !adjacent(nb[a], nb[b]);
      }
      return Score{fill, weight, i};
    };
    // The best score: a scan over the candidates when there are few (no allocation), else an
    // ordered set.
    const bool scan = n <= 128;
    std::vector<char> todo(n, 0);
    std::vector<Score> current(n);
    std::set<Score> queue;
    std::size_t left = 0;
    for (std::size_t i = 0; i < n; ++i) {
      NodeId v = relevant[i];
      if (observed(v) || std::find(kept_.begin(), kept_.end(), v) != kept_.end()) continue;
      todo[i] = 1;
      current[i] = score(static_cast<int>(i));
      if (!scan) queue.insert(current[i]);
      ++left;
    }
    std::vector<NodeId> order;
    std::vector<int> affected;
    for (; left > 0; --left) {
      Score best;
      if (scan) {
        std::size_t at = n;
        for (std::size_t c = 0; c < n; ++c) {
          if (todo[c] && (at == n || current[c] < current[at])) at = c;
        }
        best = current[at];
      } else {
        best = *queue.begin();
        queue.erase(queue.begin());
      }
      const auto [fill, weight, i] = best;
      const std::vector<int> nb = std::move(adj[static_cast<std::size_t>(i)]);
      if (weight > kMaxFactorEntries) {
        std::vector<NodeId> scope{relevant[static_cast<std::size_t>(i)]};
        for (int u : nb) scope.push_back(relevant[static_cast<std::size_t>(u)]);
        std::sort(scope.begin(), scope.end());
        return factor_too_large(weight, scope);
      }
      todo[static_cast<std::size_t>(i)] = 0;
      adj[static_cast<std::size_t>(i)].clear();
      for (int a : nb) {
        auto& list = adj[static_cast<std::size_t>(a)];
        list.erase(std::lower_bound(list.begin(), list.end(), i));
        for (int b : nb) {
          if (a == b) continue;
          auto at = std::lower_bound(list.begin(), list.end(), b);
          if (at == list.end() || *at != b) list.insert(at, b);
        }
      }
      affected.clear();
      for (int a : nb) {
        affected.push_back(a);
        for (int b : adj[static_cast<std::size_t>(a)]) affected.push_back(b);
      }
      std::sort(affected.begin(), affected.end());
      affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
      for (int a : affected) {
        if (!todo[static_cast<std::size_t>(a)]) continue;
        if (!scan) queue.erase(current[static_cast<std::size_t>(a)]);
        current[static_cast<std::size_t>(a)] = score(a);
        if (!scan) queue.insert(current[static_cast<std::size_t>(a)]);
      }
      order.push_back(relevant[static_cast<std::size_t>(i)]);
    }
    return order;
  }

  Status eliminate(NodeId v) {
    std::vector<int> inputs;
    std::vector<NodeId> scope;
    for (std::size_t i = 0; i < factors_.size(); ++i) {
      const auto& s = factors_[i].scope;
      if (!std::binary_search(s.begin(), s.end(), v)) continue;
      inputs.push_back(static_cast<int>(i));
      scope.insert(scope.end(), s.begin(), s.end());
    }
    std::sort(scope.begin(), scope.end());
    scope.erase(std::unique(scope.begin(), scope.end()), scope.end());
    scope.erase(std::find(scope.begin(), scope.end(), v));
    auto out = combine(inputs, scope, v);
    return out ? ok_status() : Status(out.error());
  }

  // Multiplies factors `inputs` (indices into factors_), sums out `summed` (-1: none) and
  // replaces the inputs by the result over `out_scope`. Returns the result's index.
  Result<int> combine(const std::vector<int>& inputs, const std::vector<NodeId>& out_scope,
                      NodeId summed) {
    std::vector<NodeId> scope = out_scope;
    if (summed >= 0) scope.insert(std::upper_bound(scope.begin(), scope.end(), summed), summed);
    const std::uint64_t product = entries_of(scope);
    if (product > kMaxFactorEntries) return factor_too_large(product, scope);
    // The product's entries, one index map per input and one for the output, and the output.
    if (auto s = charge(saturating_multiply(product, inputs.size() + 1) + entries_of(out_scope));
        !s)
      return s.error();
    Step step;
    step.product_size = static_cast<int>(product);
    step.out_size = size_of(out_scope);
    std::vector<std::vector<int>> strides;
    for (int i : inputs) {
      step.inputs.push_back(factors_[static_cast<std::size_t>(i)].offset);
      strides.push_back(strides_within(scope, factors_[static_cast<std::size_t>(i)].scope));
    }
    strides.push_back(strides_within(scope, out_scope));
    step.maps.resize(inputs.size() * static_cast<std::size_t>(product));
    step.out_map.resize(static_cast<std::size_t>(product));
    outs_.clear();
    for (std::size_t k = 0; k < inputs.size(); ++k)
      outs_.push_back(step.maps.data() + k * static_cast<std::size_t>(product));
    outs_.push_back(step.out_map.data());
    fill_maps(scope, strides);
    PlanFactor out{out_scope, allocate(step.out_size)};
    step.out_offset = out.offset;
    max_product_ = std::max(max_product_, step.product_size);
    plan_->steps.push_back(std::move(step));
    // Remove the inputs (in place, keeping the others' order) and append the result.
    std::size_t kept = 0;
    for (std::size_t i = 0; i < factors_.size(); ++i) {
      if (std::find(inputs.begin(), inputs.end(), static_cast<int>(i)) != inputs.end()) continue;
      if (kept != i) factors_[kept] = std::move(factors_[i]);
      ++kept;
    }
    factors_.resize(kept);
    factors_.push_back(std::move(out));
    return static_cast<int>(factors_.size()) - 1;
  }

  // For each variable of `outer`, its stride in a factor over `inner` (0 if absent).
  std::vector<int> strides_within(const std::vector<NodeId>& outer,
                                  const std::vector<NodeId>& inner) const {
    std::vector<int> out(outer.size(), 0);
    int stride = 1;
    for (std::size_t i = inner.size(); i-- > 0;) {
      auto at = std::find(outer.begin(), outer.end(), inner[i]) - outer.begin();
      out[static_cast<std::size_t>(at)] = stride;
      stride *= net_.cardinality(inner[i]);
    }
    return out;
  }

  const Network& net_;
  std::vector<NodeId> kept_;
  std::vector<int> slot_;
  std::vector<PlanFactor> factors_;
  std::unique_ptr<Plan> plan_;
  int offset_ = 0;
  int max_product_ = 1;
  std::uint64_t plan_entries_ = 0;
  std::vector<int*> outs_;  // fill_maps scratch
  std::vector<int> digits_, at_;
};

void execute(const Network& net, const Plan& plan, const int* values, double* ws) {
  for (const InitFactor& f : plan.factors) {
    int base = 0;
    for (auto [slot, stride] : f.evidence_terms) base += values[slot] * stride;
    const double* cpt = net.cpt(f.node) + base;
    double* out = ws + f.offset;
    for (std::size_t e = 0; e < f.cpt_index.size(); ++e) out[e] = cpt[f.cpt_index[e]];
  }
  double* scratch = ws + plan.scratch_offset;
  for (const Step& s : plan.steps) {
    const std::size_t n = static_cast<std::size_t>(s.product_size);
    std::fill(scratch, scratch + n, 1.0);
    for (std::size_t k = 0; k < s.inputs.size(); ++k) {
      const double* in = ws + s.inputs[k];
      const int* map = s.maps.data() + k * n;
      for (std::size_t e = 0; e < n; ++e) scratch[e] *= in[map[e]];
    }
    double* out = ws + s.out_offset;
    std::fill(out, out + s.out_size, 0.0);
    for (std::size_t e = 0; e < n; ++e) out[s.out_map[e]] += scratch[e];
  }
}

}  // namespace

Engine::Engine(const Network& net) : net_(net) {}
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
  std::vector<NodeId> ev_nodes(key_.begin() + static_cast<long>(kept.size()) + 1, key_.end());
  auto plan = PlanBuilder(net_, kept, ev_nodes).build();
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
  execute(net_, p, values_.data(), work_.data());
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
  std::vector<NodeId> kept;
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
