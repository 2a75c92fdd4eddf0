// Network pass: Bayesian-network structure (nodes, domains, parents, acyclicity), conditional
// probability tables (rows present, sizes, sums, signs) and the queries that use networks.
#include <algorithm>
#include <cmath>
#include <functional>
#include <unordered_map>

#include "compiler/ast/dump.hpp"
#include "compiler/ir/limits.hpp"
#include "compiler/sema/analyzer.hpp"
#include "compiler/sema/numbers.hpp"
#include "compiler/support/sizes.hpp"

namespace coplan::sema {

std::optional<std::size_t> Analyzer::value_index(const BnNode& node, std::string_view value) const {
  for (std::size_t i = 0; i < node.values.size(); ++i) {
    if (node.values[i] == value) return i;
  }
  return std::nullopt;
}

namespace {

template <typename Text>
std::string closest(const std::vector<Text>& options, std::string_view word) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(1, word.size() / 3) + 1;
  for (const auto& o : options) {
    std::size_t d = edit_distance(o, word);
    if (d < best_d) best = o, best_d = d;
  }
  return best;
}

// Adds "did you mean" with a fix-it when a node of `net` that may stand where `name` stands
// (`fits`) is close to the unknown `name`.
void suggest_node(Diagnostic& d, const Network& net, const ast::Name& name,
                  const std::function<bool(const BnNode&)>& fits) {
  std::vector<ast::NameText> names;
  for (const auto& n : net.nodes) {
    if (fits(n)) names.push_back(n.name);
  }
  if (auto c = closest(names, name.text); !c.empty()) {
    d.note("did you mean '" + c + "'?").fix(name.range, c);
  }
}

}  // namespace

void Analyzer::check_network(Network& net) {
  if (net.decl->nodes.empty()) {
    sink_
        .report("E0408", net.decl->name.range,
                "network '" + net.name + "' has no nodes, so nothing can be queried")
        .note("declare its nodes inside the braces, e.g. `node Effect { Got, Mounted };`");
    return;
  }
  for (const auto& n : net.decl->nodes) {
    BnNode node;
    node.name = n.name.text;
    node.decl = &n;
    if (n.type) {
      node.type = resolve_type(*n.type, net.module);
      if (node.type != kNone) {
        for (int o : m_.objects_of(node.type)) node.values.push_back(m_.objects[o].name);
        if (node.values.empty()) {
          sink_.report("E0405", n.type->range,
                       "node '" + n.name.text + "' has no values: type '" + n.type->text +
                           "' has no objects");
        }
      }
    } else {
      for (const auto& v : n.values) {
        if (std::find(node.values.begin(), node.values.end(), v.text) != node.values.end()) {
          sink_.report("E0103", v.range, "value '" + v.text + "' is listed twice");
          continue;
        }
        node.values.push_back(v.text);
      }
    }
    if (int previous = net.find_node(n.name.text); previous != kNone) {
      sink_
          .report("E0103", n.name.range,
                  "node '" + n.name.text + "' is already declared in network '" + net.name + "'")
          .note("previous declaration is here", net.nodes[previous].decl->name.range);
      continue;
    }
    net.nodes.push_back(std::move(node));
  }
  for (auto& node : net.nodes) {
    for (const auto& p : node.decl->parents) {
      int parent = net.find_node(p.text);
      if (parent == kNone) {
        // A parent is another node, not one listed already.
        suggest_node(sink_.report("E0102", p.range,
                                  "unknown node '" + p.text + "' in network '" + net.name + "'"),
                     net, p, [&](const BnNode& n) {
                       return &n != &node &&
                              std::none_of(node.decl->parents.begin(), node.decl->parents.end(),
                                           [&](const ast::Name& q) { return q.text == n.name; });
                     });
        continue;
      }
      if (std::find(node.parents.begin(), node.parents.end(), parent) != node.parents.end()) {
        sink_.report("E0103", p.range, "parent '" + p.text + "' is listed twice");
        continue;
      }
      node.parents.push_back(parent);
    }
  }
  // Acyclicity: depth-first search, reporting the first cycle found through each node.
  std::vector<int> state(net.nodes.size(), 0);
  std::vector<int> path;
  std::function<bool(int)> visit = [&](int v) {
    state[v] = 1;
    path.push_back(v);
    for (int p : net.nodes[v].parents) {
      if (state[p] == 1) {
        auto start = std::find(path.begin(), path.end(), p);
        std::vector<std::string> cycle;
        for (auto it = start; it != path.end(); ++it) cycle.push_back(net.nodes[*it].name);
        cycle.push_back(net.nodes[p].name);
        const ast::BnNode& decl = *net.nodes[v].decl;
        sink_
            .report("E0401", decl.range,
                    "network '" + net.name + "' has a cycle: " + join(cycle, " <- "))
            .note("a Bayesian network must be acyclic: remove one of these parent links");
        return true;
      }
      if (state[p] == 0 && visit(p)) return true;
    }
    path.pop_back();
    state[v] = 2;
    return false;
  };
  for (std::size_t v = 0; v < net.nodes.size(); ++v) {
    if (state[v] == 0 && visit(static_cast<int>(v))) break;
  }
}

void Analyzer::attach_cpt(const ast::CptDecl& cpt, uint32_t module, Network* owner) {
  Network* net = owner;
  if (!net) {
    if (!cpt.network) {
      sink_.report("E0406", cpt.node.range, "a table outside a bn block must name its network")
          .note("write cpt Network." + cpt.node.text + " ...");
      return;
    }
    const Symbol* s = lookup(*cpt.network, module, SymbolKind::Network);
    if (!s) return;
    net = &m_.networks[s->index];
  } else if (cpt.network && cpt.network->text != owner->name) {
    sink_.report("E0406", cpt.network->range,
                 "a table inside bn '" + owner->name + "' cannot belong to network '" +
                     cpt.network->text + "'");
    return;
  }
  int index = net->find_node(cpt.node.text);
  if (index == kNone) {
    // Reported once every table is attached: only a node without one is a likely meaning.
    net->unknown_tables.push_back(&cpt.node);
    return;
  }
  BnNode& node = net->nodes[index];
  if (node.cpt) {
    sink_
        .report("E0406", cpt.node.range,
                "node '" + net->name + "." + node.name + "' already has a table")
        .note("the first table is here", node.cpt->range);
    return;
  }
  node.cpt = &cpt;
}

void Analyzer::check_cpt(const Network& net, const BnNode& node) {
  const ast::CptDecl& cpt = *node.cpt;
  std::size_t k = node.parents.size();
  // A node or parent without values has been reported already (E0405); it has no rows.
  if (node.values.empty()) return;
  for (int p : node.parents) {
    if (net.nodes[p].values.empty()) return;
  }
  std::uint64_t rows64 = 1;
  for (int p : node.parents) rows64 = saturating_multiply(rows64, net.nodes[p].values.size());
  if (std::string error = table_size_error(node.name, rows64, node.values.size()); !error.empty()) {
    sink_.report("E0402", cpt.range, error);
    return;
  }
  const auto rows = static_cast<std::size_t>(rows64);
  std::vector<const ast::CptRow*> seen(rows, nullptr);
  std::size_t size = node.values.size();
  for (const auto& row : cpt.rows) {
    if (row.key.size() != k) {
      sink_.report("E0405", row.range,
                   "row of '" + node.name + "' names " + std::to_string(row.key.size()) +
                       " parent value" + (row.key.size() == 1 ? "" : "s") + ", but the node has " +
                       std::to_string(k) + " parent" + (k == 1 ? "" : "s"));
      continue;
    }
    std::size_t index = 0;
    bool ok = true;
    for (std::size_t i = 0; i < k; ++i) {
      const BnNode& parent = net.nodes[node.parents[i]];
      auto v = value_index(parent, row.key[i].text);
      if (!v) {
        auto& d = sink_.report("E0102", row.key[i].range,
                               "'" + row.key[i].text + "' is not a value of parent " + parent.name +
                                   " (" + join(parent.values) + ")");
        if (auto c = closest(parent.values, row.key[i].text); !c.empty()) {
          d.note("did you mean '" + c + "'?").fix(row.key[i].range, c);
        }
        ok = false;
        break;
      }
      index = index * parent.values.size() + *v;
    }
    if (!ok) continue;
    if (seen[index]) {
      sink_.report("E0402", row.range, "duplicate row for this parent configuration")
          .note("first given here", seen[index]->range);
      continue;
    }
    seen[index] = &row;
    if (row.values.size() != size) {
      sink_.report("E0405", row.range,
                   "row has " + std::to_string(row.values.size()) + " number" +
                       (row.values.size() == 1 ? "" : "s") + ", but node '" + node.name + "' has " +
                       std::to_string(size) + " values (" + join(node.values) + ")");
      continue;
    }
    double sum = 0;
    bool out_of_range = false;
    for (std::size_t i = 0; i < row.values.size(); ++i) {
      const SourceRange& at = row.value_ranges[i];
      const std::string_view literal =
          std::string_view(program_.sources.file(at.file).text).substr(at.begin, at.end - at.begin);
      if (cpt.counts
              ? check_upper_bound(sink_, row.values[i], at, ir::kMaxCount, "count", literal,
                                  "the largest count, 1000000000")
              : check_upper_bound(sink_, row.values[i], at, 1, "probability", literal, "1")) {
        out_of_range = true;
      } else if (!(row.values[i] >= 0)) {
        sink_.report("E0404", at,
                     std::string(cpt.counts ? "count" : "probability") +
                         " must be a finite number, 0 or more");
        out_of_range = true;
      }
      sum += row.values[i];
    }
    if (out_of_range) continue;
    if (!cpt.counts && std::fabs(sum - 1.0) > 1e-9) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.12g", sum);
      sink_
          .report(
              "E0403", row.range,
              std::string("probabilities of this row sum to ") + buf + ", not 1 (tolerance 1e-9)")
          .note("give counts instead (cpt " + net.name + "." + node.name +
                " counts { ... }) to have them normalised");
    } else if (cpt.counts && sum <= 0) {
      sink_.report("E0403", row.range,
                   "counts of this row are all zero, so it has no distribution");
    }
  }
  std::size_t missing = std::count(seen.begin(), seen.end(), nullptr);
  if (missing == 0) return;
  std::vector<std::string> examples;
  for (std::size_t index = 0; index < rows && examples.size() < 3; ++index) {
    if (seen[index]) continue;
    std::vector<std::string> key(k);
    std::size_t rest = index;
    for (std::size_t i = k; i-- > 0;) {
      const BnNode& parent = net.nodes[node.parents[i]];
      key[i] = parent.values[rest % parent.values.size()];
      rest /= parent.values.size();
    }
    examples.push_back("(" + join(key) + ")");
  }
  auto& d = sink_.report("E0402", cpt.node.range,
                         "table of '" + net.name + "." + node.name + "' is missing " +
                             std::to_string(missing) + " of " + std::to_string(rows) + " rows");
  d.note("missing: " + join(examples) + (missing > examples.size() ? ", ..." : ""));
}

void Analyzer::check_query(const ast::BnQuery& q, const Scope& scope, int* network, int* node) {
  const Symbol* s = lookup(q.network, scope.module, SymbolKind::Network);
  if (!s) return;
  Network& net = m_.networks[s->index];
  std::vector<int> given;
  // Evidence is a node other than the one queried and than those given already.
  auto find_node = [&](const ast::Name& n, bool evidence) -> int {
    if (int index = net.find_node(n.text); index != kNone) return index;
    suggest_node(
        sink_.report("E0407", n.range, "network '" + net.name + "' has no node '" + n.text + "'"),
        net, n, [&](const BnNode& c) {
          int i = static_cast<int>(&c - net.nodes.data());
          return !evidence ||
                 (i != *node && std::find(given.begin(), given.end(), i) == given.end() &&
                  std::none_of(q.evidence.begin(), q.evidence.end(),
                               [&](const ast::Binding& b) { return b.node.text == c.name; }));
        });
    return kNone;
  };
  *network = s->index;
  *node = find_node(q.node, false);
  if (*node != kNone) set_flag(net.nodes[*node].queried);
  for (const auto& b : q.evidence) {
    int e = find_node(b.node, true);
    if (e == kNone) {
      term_type(b.value, scope);
      continue;
    }
    if (e == *node) {
      sink_.report("E0407", b.node.range,
                   "'" + b.node.text + "' is the node being queried; it cannot be evidence too");
      continue;
    }
    if (std::find(given.begin(), given.end(), e) != given.end()) {
      sink_.report("E0407", b.node.range, "evidence for '" + b.node.text + "' is given twice");
      continue;
    }
    given.push_back(e);
    BnNode& ev = net.nodes[e];
    set_flag(ev.queried);
    if (ev.type != kNone) {
      int t = term_type(b.value, scope);
      if (!m_.compatible(t, ev.type)) {
        sink_.report(
            "E0202", b.value.range,
            "node " + ev.name + " takes " + with_article(m_.types[ev.type].name) + ", but '" +
                b.value.head.text + "' is " +
                (t == kNone ? std::string("of unknown type") : with_article(m_.types[t].name)));
      }
      continue;
    }
    if (b.value.is_call || !value_index(ev, b.value.head.text)) {
      auto& d = sink_.report("E0407", b.value.range,
                             "'" + ast::to_string(b.value) + "' is not a value of node " + ev.name +
                                 " (" + join(ev.values) + ")");
      if (auto c = closest(ev.values, b.value.head.text); !c.empty()) {
        d.note("did you mean '" + c + "'?").fix(b.value.range, c);
      }
    }
  }
}

// An object declared in a problem is of a type whose objects are the values of a node: the node
// has that value when the problem is planned, but the domain's tables, written for the domain's
// objects, have no number or row for it (E0409, at the object's declaration).
void Analyzer::check_problem_objects() {
  for (const auto& obj : m_.objects) {
    if (obj.problem == kNone || obj.type == kNone) continue;
    const Problem& prob = m_.problems[obj.problem];
    for (const auto& net : m_.networks) {
      if (!program_.visible[obj.module][net.module]) continue;
      const BnNode* value_of = nullptr;
      std::vector<std::string> tables;
      const ast::CptDecl* first = nullptr;
      for (std::size_t i = 0; i < net.nodes.size(); ++i) {
        const BnNode& node = net.nodes[i];
        if (node.type == kNone || !m_.is_subtype(obj.type, node.type)) continue;
        if (!value_of) value_of = &node;
        auto lacks = [&](const BnNode& n) {
          if (!n.cpt) return;
          std::string t = net.name + "." + n.name;
          if (std::find(tables.begin(), tables.end(), t) != tables.end()) return;
          tables.push_back(t);
          if (!first) first = n.cpt;
        };
        lacks(node);
        for (const auto& child : net.nodes) {
          if (std::find(child.parents.begin(), child.parents.end(), static_cast<int>(i)) !=
              child.parents.end())
            lacks(child);
        }
      }
      if (!value_of || tables.empty()) continue;
      std::string list = tables.size() == 1 ? "the table of " + tables[0] : "the tables of ";
      for (std::size_t t = 0; tables.size() > 1 && t < tables.size(); ++t)
        list += (t == 0 ? "" : t + 1 == tables.size() ? " and " : ", ") + tables[t];
      sink_
          .report("E0409", obj.range,
                  "object '" + obj.name + "' of problem '" + prob.decl->name.text +
                      "' is a value of node " + net.name + "." + value_of->name + " (" +
                      with_article(m_.types[value_of->type].name) + "), but " + list +
                      (tables.size() == 1 ? " has" : " have") + " no entry for it")
          .note("the table of " + tables[0] + " is here", first->node.range)
          .note("a problem cannot add entries to its domain's tables: declare '" + obj.name +
                "' in the domain, whose tables then give it its numbers and rows");
    }
  }
}

void Analyzer::check_networks() {
  for_each(m_.networks.size(),
           [&](Analyzer& a, std::size_t i) { a.check_network(m_.networks[i]); });
  for_each(m_.networks.size(), [&](Analyzer& a, std::size_t i) {
    Network& net = m_.networks[i];
    for (const auto& cpt : net.decl->cpts) a.attach_cpt(cpt, net.module, &net);
  });
  for (const auto& [cpt, module] : top_level_cpts_) attach_cpt(*cpt, module, nullptr);
  for (const auto& net : m_.networks) {
    for (const ast::Name* name : net.unknown_tables) {
      suggest_node(sink_.report("E0102", name->range,
                                "unknown node '" + name->text + "' in network '" + net.name + "'"),
                   net, *name, [](const BnNode& n) { return n.cpt == nullptr; });
    }
  }
  for_each(m_.networks.size(), [&](Analyzer& a, std::size_t i) {
    const Network& net = m_.networks[i];
    // A network without any table is a template (a library module declaring the structure a
    // domain fills in); it must be complete once a problem is there to plan.
    bool any_table = std::any_of(net.nodes.begin(), net.nodes.end(),
                                 [](const BnNode& n) { return n.cpt != nullptr; });
    if (!any_table && m_.problems.empty()) return;
    for (const auto& node : net.nodes) {
      if (!node.cpt) {
        a.sink_
            .report("E0406", node.decl->name.range,
                    "node '" + net.name + "." + node.name + "' has no table")
            .note("give one with cpt " + net.name + "." + node.name +
                  " probabilities { ... } or counts { ... }");
        continue;
      }
      a.check_cpt(net, node);
    }
  });
  check_problem_objects();
}

}  // namespace coplan::sema
