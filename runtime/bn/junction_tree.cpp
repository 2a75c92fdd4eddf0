#include "runtime/bn/junction_tree.hpp"

#include <algorithm>
#include <array>

#include "runtime/bn/elimination.hpp"

namespace coplan::bn {

namespace {

// Greedy min-fill elimination of the moral graph: the elimination cliques in elimination order
// ({v} ∪ its neighbours when v is eliminated, sorted), with v for each.
struct Triangulation {
  std::vector<NodeId> order;
  std::vector<std::vector<NodeId>> cliques;
  std::vector<std::uint64_t> sizes;
};

std::uint64_t entries_of(const Network& net, const std::vector<NodeId>& vars) {
  std::uint64_t size = 1;
  for (NodeId v : vars)
    size = saturating_multiply(size, static_cast<std::uint64_t>(net.cardinality(v)));
  return size;
}

std::string vars_text(const Network& net, const std::vector<NodeId>& vars) {
  std::string out;
  for (std::size_t i = 0; i < vars.size() && i < 8; ++i)
    out += (i ? ", " : "") + net.node(vars[i]).name;
  if (vars.size() > 8) out += ", ... (" + std::to_string(vars.size()) + " variables)";
  return out;
}

Result<Triangulation> triangulate(const Network& net) {
  const std::size_t n = static_cast<std::size_t>(net.size());
  // The moral graph: each family is a clique.
  MinFill order;
  order.reset(n);
  std::vector<int> family;
  for (NodeId v = 0; v < net.size(); ++v) {
    order.set_variable(v, static_cast<std::uint64_t>(net.cardinality(v)), true);
    family.assign(net.node(v).parents.begin(), net.node(v).parents.end());
    family.push_back(v);
    order.connect(family);
  }
  order.start();
  Triangulation t;
  while (!order.done()) {
    const MinFill::Choice& c = order.next();
    std::vector<NodeId> clique = c.neighbours;
    clique.insert(std::upper_bound(clique.begin(), clique.end(), c.variable), c.variable);
    if (c.weight > kMaxFactorEntries) {
      return make_error("a junction tree needs a clique of " + describe_size(c.weight) +
                        " entries over " + vars_text(net, clique) + ", over the limit of " +
                        describe_size(kMaxFactorEntries));
    }
    t.order.push_back(c.variable);
    t.sizes.push_back(c.weight);
    t.cliques.push_back(std::move(clique));
  }
  return t;
}

// The kept cliques of a triangulation, as indices into its cliques, with tree parents (indices
// into the kept list, -1 for roots), and for each elimination clique the kept clique holding it.
struct Tree {
  std::vector<int> kept;
  std::vector<int> parent;
  std::vector<int> holder;
};

Tree build_tree(const Network& net, const Triangulation& t) {
  const std::size_t m = t.cliques.size();
  std::vector<int> pos(static_cast<std::size_t>(net.size()));
  for (std::size_t i = 0; i < m; ++i)
    pos[static_cast<std::size_t>(t.order[i])] = static_cast<int>(i);
  // Elimination tree: the parent of clique i is the clique of its first-eliminated other member,
  // which holds every other member of clique i.
  std::vector<int> parent(m, -1);
  std::vector<std::vector<int>> children(m);
  for (std::size_t i = 0; i < m; ++i) {
    int first = -1;
    for (NodeId v : t.cliques[i]) {
      if (v == t.order[i]) continue;
      const int p = pos[static_cast<std::size_t>(v)];
      if (first < 0 || p < first) first = p;
    }
    parent[i] = first;
    if (first >= 0) children[static_cast<std::size_t>(first)].push_back(static_cast<int>(i));
  }
  // A clique that is a subset of an earlier one is a subset of one of its children: that child
  // takes its place (its parent and its other children).
  std::vector<int> holder(m);
  for (std::size_t i = 0; i < m; ++i) holder[i] = static_cast<int>(i);
  std::vector<char> alive(m, 1);
  for (std::size_t i = 0; i < m; ++i) {
    const auto& c = t.cliques[i];
    int into = -1;
    for (int j : children[i]) {
      const auto& d = t.cliques[static_cast<std::size_t>(j)];
      if (d.size() >= c.size() && std::includes(d.begin(), d.end(), c.begin(), c.end())) {
        into = j;
        break;
      }
    }
    if (into < 0) continue;
    alive[i] = 0;
    holder[i] = into;
    const int up = parent[i];
    parent[static_cast<std::size_t>(into)] = up;
    if (up >= 0) {
      auto& siblings = children[static_cast<std::size_t>(up)];
      *std::find(siblings.begin(), siblings.end(), static_cast<int>(i)) = into;
    }
    for (int j : children[i]) {
      if (j == into) continue;
      parent[static_cast<std::size_t>(j)] = into;
      children[static_cast<std::size_t>(into)].push_back(j);
    }
    children[i].clear();
  }
  Tree tree;
  std::vector<int> index(m, -1);
  for (std::size_t i = 0; i < m; ++i) {
    if (!alive[i]) continue;
    index[i] = static_cast<int>(tree.kept.size());
    tree.kept.push_back(static_cast<int>(i));
  }
  for (int i : tree.kept) {
    const int p = parent[static_cast<std::size_t>(i)];
    tree.parent.push_back(p < 0 ? -1 : index[static_cast<std::size_t>(p)]);
  }
  tree.holder.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    int h = static_cast<int>(i);
    while (!alive[static_cast<std::size_t>(h)]) h = holder[static_cast<std::size_t>(h)];
    tree.holder[i] = index[static_cast<std::size_t>(h)];
  }
  return tree;
}

}  // namespace

// The entries of a table over `cards` (last fastest) as runs of `inner` consecutive entries; run r
// maps to index at(r) + j · inner_stride of another table. Dimensions whose strides chain are
// merged, so that the inner run is as long as the layouts allow.
JunctionTree::Projection JunctionTree::project(const std::vector<int>& cards,
                                               const std::vector<int>& strides) {
  Projection p;
  for (std::size_t i = 0; i < cards.size(); ++i) {
    if (cards[i] == 1) continue;
    if (!p.size.empty() && p.stride.back() == strides[i] * cards[i]) {
      p.size.back() *= cards[i];
      p.stride.back() = strides[i];
    } else {
      p.size.push_back(cards[i]);
      p.stride.push_back(strides[i]);
    }
  }
  if (p.size.empty()) {
    p.size.push_back(1);
    p.stride.push_back(0);
  }
  return p;
}

namespace {

// Calls run(entry, mapped, n, mapped_stride) for each run of the projection, in entry order.
template <typename Run>
void walk(const JunctionTree::Projection& p, Run&& run) {
  const int d = static_cast<int>(p.size.size());
  const int n = p.size.back(), step = p.stride.back();
  std::array<int, 64> digit;
  std::fill(digit.begin(), digit.begin() + d, 0);
  int e = 0, m = 0;
  while (true) {
    run(e, m, n, step);
    e += n;
    int k = d - 1;
    while (k-- > 0) {
      if (++digit[static_cast<std::size_t>(k)] < p.size[static_cast<std::size_t>(k)]) {
        m += p.stride[static_cast<std::size_t>(k)];
        break;
      }
      m -= (p.size[static_cast<std::size_t>(k)] - 1) * p.stride[static_cast<std::size_t>(k)];
      digit[static_cast<std::size_t>(k)] = 0;
    }
    if (k < 0) return;
  }
}

// Strides of `vars` in a table over `sub` (sorted subset; 0 for variables not in it).
std::vector<int> strides_in(const Network& net, const std::vector<NodeId>& vars,
                            const std::vector<NodeId>& sub) {
  std::vector<int> out(vars.size(), 0);
  int stride = 1;
  for (std::size_t i = sub.size(); i-- > 0;) {
    const auto at = std::lower_bound(vars.begin(), vars.end(), sub[i]) - vars.begin();
    out[static_cast<std::size_t>(at)] = stride;
    stride *= net.cardinality(sub[i]);
  }
  return out;
}

std::uint64_t tree_entries(const Network& net, const Triangulation& t, const Tree& tree) {
  // The kept cliques' tables and the separators with their parents.
  std::uint64_t total = 0;
  auto add = [&](std::uint64_t x) { total = std::min<std::uint64_t>(UINT64_MAX - x, total) + x; };
  for (std::size_t k = 0; k < tree.kept.size(); ++k) {
    const auto& c = t.cliques[static_cast<std::size_t>(tree.kept[k])];
    add(entries_of(net, c));
    if (tree.parent[k] < 0) continue;
    const auto& p =
        t.cliques[static_cast<std::size_t>(tree.kept[static_cast<std::size_t>(tree.parent[k])])];
    std::vector<NodeId> sep;
    std::set_intersection(c.begin(), c.end(), p.begin(), p.end(), std::back_inserter(sep));
    add(entries_of(net, sep));
  }
  return total;
}

// to[m] += from[e] over the projection from `from`'s table onto `to`'s.
void sum_into(const JunctionTree::Projection& p, const double* from, double* to) {
  walk(p, [&](int e, int m, int len, int step) {
    if (step == 0) {
      double s = 0;
      for (int j = 0; j < len; ++j) s += from[e + j];
      to[m] += s;
    } else {
      for (int j = 0; j < len; ++j) to[m + j * step] += from[e + j];
    }
  });
}

// table[e] *= by[m] over the projection from `table` onto `by`.
void multiply_by(const JunctionTree::Projection& p, double* table, const double* by) {
  walk(p, [&](int e, int m, int len, int step) {
    for (int j = 0; j < len; ++j) table[e + j] *= by[m + j * step];
  });
}

}  // namespace

Result<std::uint64_t> JunctionTree::estimate_entries(const Network& net) {
  if (!net.validated()) return make_error("the network has not been validated");
  auto t = triangulate(net);
  if (!t) return t.error();
  return tree_entries(net, *t, build_tree(net, *t));
}

Result<JunctionTree> JunctionTree::compile(const Network& net, std::uint64_t max_entries) {
  auto jt = shape(net, max_entries);
  if (jt) jt->finish();
  return jt;
}

Result<JunctionTree> JunctionTree::shape(const Network& net, std::uint64_t max_entries) {
  if (!net.validated()) return make_error("the network has not been validated");
  auto t = triangulate(net);
  if (!t) return t.error();
  const Tree tree = build_tree(net, *t);
  const std::uint64_t needed = tree_entries(net, *t, tree);
  if (needed > max_entries) {
    return make_error("a junction tree of this network needs " + describe_size(needed) +
                      " entries, over the limit of " + describe_size(max_entries));
  }
  JunctionTree jt(net);
  const std::size_t k = tree.kept.size();
  jt.cliques_.resize(k);
  int offset = 0, sep_offset = 0;
  for (std::size_t c = 0; c < k; ++c) {
    Clique& q = jt.cliques_[c];
    q.vars = t->cliques[static_cast<std::size_t>(tree.kept[c])];
    q.size = static_cast<int>(entries_of(net, q.vars));
    q.offset = offset;
    offset += q.size;
    q.parent = tree.parent[c];
    jt.max_clique_vars_ = std::max(jt.max_clique_vars_, q.vars.size());
    jt.total_clique_entries_ += static_cast<std::uint64_t>(q.size);
  }
  jt.belief_entries_ = static_cast<std::size_t>(offset);
  jt.sep_entries_ = static_cast<std::size_t>(needed) - jt.belief_entries_;
  jt.order_ = std::move(t->order);
  jt.holder_ = tree.holder;
  return jt;
}

void JunctionTree::finish() {
  const Network& net = *net_;
  JunctionTree& jt = *this;
  const std::size_t k = cliques_.size();
  int sep_offset = 0;
  auto cards_of = [&](const std::vector<NodeId>& vars) {
    std::vector<int> cards;
    for (NodeId v : vars) cards.push_back(net.cardinality(v));
    return cards;
  };
  for (std::size_t c = 0; c < k; ++c) {
    Clique& q = jt.cliques_[c];
    if (q.parent < 0) continue;
    const Clique& p = jt.cliques_[static_cast<std::size_t>(q.parent)];
    std::vector<NodeId> sep;
    std::set_intersection(q.vars.begin(), q.vars.end(), p.vars.begin(), p.vars.end(),
                          std::back_inserter(sep));
    q.sep_size = static_cast<int>(entries_of(net, sep));
    q.sep_offset = sep_offset;
    sep_offset += q.sep_size;
    q.to_sep = project(cards_of(q.vars), strides_in(net, q.vars, sep));
    q.parent_to_sep = project(cards_of(p.vars), strides_in(net, p.vars, sep));
  }
  // Collect order: children before parents (a post-order of each tree from its root).
  std::vector<std::vector<int>> children(k);
  std::vector<int> roots;
  for (std::size_t c = 0; c < k; ++c) {
    const int p = jt.cliques_[c].parent;
    (p < 0 ? roots : children[static_cast<std::size_t>(p)]).push_back(static_cast<int>(c));
  }
  for (int r : roots) {
    std::vector<std::pair<int, std::size_t>> stack{{r, 0}};
    while (!stack.empty()) {
      auto& [c, next] = stack.back();
      if (next < children[static_cast<std::size_t>(c)].size()) {
        const int child = children[static_cast<std::size_t>(c)][next++];
        stack.emplace_back(child, 0);
      } else {
        jt.collect_order_.push_back(c);
        stack.pop_back();
      }
    }
  }
  // Each CPT goes to the smallest clique that holds its family (the clique of the family's
  // first-eliminated member always does), so that large cliques multiply in few tables.
  std::vector<int> pos(static_cast<std::size_t>(net.size()));
  for (std::size_t i = 0; i < order_.size(); ++i)
    pos[static_cast<std::size_t>(order_[i])] = static_cast<int>(i);
  std::vector<std::vector<int>> cliques_of(static_cast<std::size_t>(net.size()));
  for (std::size_t c = 0; c < k; ++c) {
    for (NodeId v : jt.cliques_[c].vars)
      cliques_of[static_cast<std::size_t>(v)].push_back(static_cast<int>(c));
  }
  for (NodeId v = 0; v < net.size(); ++v) {
    const Node& node = net.node(v);
    int first = pos[static_cast<std::size_t>(v)];
    for (NodeId p : node.parents) first = std::min(first, pos[static_cast<std::size_t>(p)]);
    Assigned a;
    a.node = v;
    a.clique = holder_[static_cast<std::size_t>(first)];
    std::vector<NodeId> family = node.parents;
    family.push_back(v);
    std::sort(family.begin(), family.end());
    for (int c : cliques_of[static_cast<std::size_t>(v)]) {
      const auto& vars = jt.cliques_[static_cast<std::size_t>(c)].vars;
      if (jt.cliques_[static_cast<std::size_t>(c)].size <
              jt.cliques_[static_cast<std::size_t>(a.clique)].size &&
          std::includes(vars.begin(), vars.end(), family.begin(), family.end()))
        a.clique = c;
    }
    const Clique& q = jt.cliques_[static_cast<std::size_t>(a.clique)];
    std::vector<int> strides(q.vars.size(), 0);
    int stride = net.cardinality(v);
    strides[static_cast<std::size_t>(std::lower_bound(q.vars.begin(), q.vars.end(), v) -
                                     q.vars.begin())] = 1;
    for (auto p = node.parents.rbegin(); p != node.parents.rend(); ++p) {
      strides[static_cast<std::size_t>(std::lower_bound(q.vars.begin(), q.vars.end(), *p) -
                                       q.vars.begin())] = stride;
      stride *= net.cardinality(*p);
    }
    a.to_cpt = project(cards_of(q.vars), strides);
    jt.assigned_.push_back(std::move(a));
  }
  std::stable_sort(jt.assigned_.begin(), jt.assigned_.end(),
                   [](const Assigned& a, const Assigned& b) { return a.clique < b.clique; });
  // Each node's home: its smallest clique.
  jt.home_.assign(static_cast<std::size_t>(net.size()), Home{-1, 1});
  for (std::size_t c = 0; c < k; ++c) {
    const Clique& q = jt.cliques_[c];
    int stride = 1;
    for (std::size_t i = q.vars.size(); i-- > 0;) {
      Home& h = jt.home_[static_cast<std::size_t>(q.vars[i])];
      if (h.clique < 0 || q.size < jt.cliques_[static_cast<std::size_t>(h.clique)].size)
        h = Home{static_cast<int>(c), stride};
      stride *= net.cardinality(q.vars[i]);
    }
  }
  // Without evidence, a subtree whose assigned CPTs are exactly those of the variables summed
  // out in it sends a message of ones: count both per subtree.
  jt.top_.assign(static_cast<std::size_t>(net.size()), -1);
  std::vector<int> tops(k, 0), heads(k, 0);
  for (std::size_t c = 0; c < k; ++c) {
    const Clique& q = jt.cliques_[c];
    for (NodeId v : q.vars) {
      const bool in_parent =
          q.parent >= 0 &&
          std::binary_search(jt.cliques_[static_cast<std::size_t>(q.parent)].vars.begin(),
                             jt.cliques_[static_cast<std::size_t>(q.parent)].vars.end(), v);
      if (in_parent) continue;
      jt.top_[static_cast<std::size_t>(v)] = static_cast<int>(c);
      ++tops[c];
    }
  }
  for (const Assigned& a : jt.assigned_) ++heads[static_cast<std::size_t>(a.clique)];
  for (int c : jt.collect_order_) {
    const int p = jt.cliques_[static_cast<std::size_t>(c)].parent;
    if (p < 0) continue;
    tops[static_cast<std::size_t>(p)] += tops[static_cast<std::size_t>(c)];
    heads[static_cast<std::size_t>(p)] += heads[static_cast<std::size_t>(c)];
  }
  jt.unit_message_.resize(k);
  for (std::size_t c = 0; c < k; ++c) jt.unit_message_[c] = tops[c] == heads[c];
  jt.evidence_below_.assign(k, 0);
  // The tables are allocated by the first calibration, so that compiling costs graph work only.
  (void)sep_offset;  // == sep_entries_, counted by shape()
  jt.observed_.assign(static_cast<std::size_t>(net.size()), -1);
  order_ = {};
  holder_ = {};
  finished_ = true;
}

Result<double> JunctionTree::calibrate(const Evidence& evidence) {
  calibrated_ = false;
  const Network& net = *net_;
  if (auto s = check_evidence(net, evidence); !s) return s.error();
  if (!finished_) finish();
  std::fill(observed_.begin(), observed_.end(), -1);
  for (const Observation& o : evidence) observed_[static_cast<std::size_t>(o.node)] = o.value;
  if (belief_.size() != belief_entries_) belief_.resize(belief_entries_);
  if (sep_.size() != sep_entries_) sep_.resize(sep_entries_);
  double* belief = belief_.data();
  // Clique tables: the product of their CPTs (1 where none is assigned).
  std::size_t a = 0;
  for (std::size_t c = 0; c < cliques_.size(); ++c) {
    const Clique& q = cliques_[c];
    double* b = belief + q.offset;
    const std::size_t n = static_cast<std::size_t>(q.size);
    bool first = true;
    for (; a < assigned_.size() && assigned_[a].clique == static_cast<int>(c); ++a) {
      const double* cpt = net.cpt(assigned_[a].node);
      if (first) {
        walk(assigned_[a].to_cpt, [&](int e, int m, int len, int step) {
          for (int j = 0; j < len; ++j) b[e + j] = cpt[m + j * step];
        });
      } else {
        walk(assigned_[a].to_cpt, [&](int e, int m, int len, int step) {
          for (int j = 0; j < len; ++j) b[e + j] *= cpt[m + j * step];
        });
      }
      first = false;
    }
    if (first) std::fill(b, b + n, 1.0);
  }
  // Evidence: zero the entries of the home clique that disagree with the observed value.
  for (NodeId v = 0; v < net.size(); ++v) {
    const int value = observed_[static_cast<std::size_t>(v)];
    if (value < 0) continue;
    const Home& h = home_[static_cast<std::size_t>(v)];
    const Clique& q = cliques_[static_cast<std::size_t>(h.clique)];
    const std::size_t stride = static_cast<std::size_t>(h.stride);
    const std::size_t card = static_cast<std::size_t>(net.cardinality(v));
    double* b = belief + q.offset;
    for (std::size_t block = 0; block < static_cast<std::size_t>(q.size); block += stride * card) {
      for (std::size_t d = 0; d < card; ++d) {
        if (d == static_cast<std::size_t>(value)) continue;
        std::fill(b + block + d * stride, b + block + (d + 1) * stride, 0.0);
      }
    }
  }
  std::fill(evidence_below_.begin(), evidence_below_.end(), 0);
  for (NodeId v = 0; v < net.size(); ++v) {
    if (observed_[static_cast<std::size_t>(v)] < 0) continue;
    for (int c = home_[static_cast<std::size_t>(v)].clique;
         c >= 0 && !evidence_below_[static_cast<std::size_t>(c)];
         c = cliques_[static_cast<std::size_t>(c)].parent)
      evidence_below_[static_cast<std::size_t>(c)] = 1;
  }
  // Collect: each clique's sum onto its separator multiplies into the parent.
  for (int c : collect_order_) {
    const Clique& q = cliques_[static_cast<std::size_t>(c)];
    if (q.parent < 0) continue;
    double* sep = sep_.data() + q.sep_offset;
    if (unit_message_[static_cast<std::size_t>(c)] &&
        !evidence_below_[static_cast<std::size_t>(c)]) {
      std::fill(sep, sep + q.sep_size, 1.0);
      continue;
    }
    std::fill(sep, sep + q.sep_size, 0.0);
    sum_into(q.to_sep, belief + q.offset, sep);
    multiply_by(q.parent_to_sep, belief + cliques_[static_cast<std::size_t>(q.parent)].offset, sep);
  }
  double p_evidence = 1;
  for (const Clique& q : cliques_) {
    if (q.parent >= 0) continue;
    double sum = 0;
    for (int e = 0; e < q.size; ++e) sum += belief[q.offset + e];
    p_evidence *= sum;
  }
  if (!(p_evidence > 0)) return make_error("the evidence has probability zero");
  // Distribute: each child is multiplied by (new separator) / (separator it sent).
  std::vector<double>& ratio = scratch_;
  for (auto it = collect_order_.rbegin(); it != collect_order_.rend(); ++it) {
    const Clique& q = cliques_[static_cast<std::size_t>(*it)];
    if (q.parent < 0) continue;
    const Clique& p = cliques_[static_cast<std::size_t>(q.parent)];
    ratio.assign(static_cast<std::size_t>(q.sep_size), 0.0);
    sum_into(q.parent_to_sep, belief + p.offset, ratio.data());
    const double* sent = sep_.data() + q.sep_offset;
    for (std::size_t s = 0; s < ratio.size(); ++s)
      ratio[s] = sent[s] > 0 ? ratio[s] / sent[s] : 0.0;
    multiply_by(q.to_sep, belief + q.offset, ratio.data());
  }
  calibrated_ = true;
  return p_evidence;
}

void JunctionTree::posterior(NodeId node, std::span<double> out) const {
  const Network& net = *net_;
  const std::size_t card = static_cast<std::size_t>(net.cardinality(node));
  std::fill(out.begin(), out.end(), 0.0);
  const Home& h = home_[static_cast<std::size_t>(node)];
  const Clique& q = cliques_[static_cast<std::size_t>(h.clique)];
  const std::size_t stride = static_cast<std::size_t>(h.stride);
  const double* b = belief_.data() + q.offset;
  for (std::size_t block = 0; block < static_cast<std::size_t>(q.size); block += stride * card) {
    for (std::size_t d = 0; d < card; ++d) {
      double sum = 0;
      for (std::size_t e = 0; e < stride; ++e) sum += b[block + d * stride + e];
      out[d] += sum;
    }
  }
  double total = 0;
  for (double x : out) total += x;
  if (total > 0) {
    for (double& x : out) x /= total;
  }
}

std::vector<double> JunctionTree::posterior(NodeId node) const {
  std::vector<double> out(static_cast<std::size_t>(net_->cardinality(node)));
  posterior(node, out);
  return out;
}

}  // namespace coplan::bn
