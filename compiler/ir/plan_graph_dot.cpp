#include "compiler/ir/plan_graph_dot.hpp"

#include <algorithm>
#include <cstdio>
#include <set>

namespace coplan::ir {

namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

// Length of the UTF-8 sequence that starts at s[i], or 0 when the bytes there are not one
// (overlong forms, surrogates and code points above U+10FFFF included).
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  unsigned min = 0, cp = 0;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2, min = 0x80, cp = c & 0x1Fu;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3, min = 0x800, cp = c & 0x0Fu;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4, min = 0x10000, cp = c & 0x07u;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3Fu);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

// Calls `emit` for every character of `text` as Graphviz will show it: a newline, a
// printable ASCII byte or a UTF-8 sequence; tabs become spaces, control characters and invalid
// bytes U+FFFD.
template <class Emit>
void for_each_shown(std::string_view text, Emit&& emit) {
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      emit(std::string_view("\n"));
      ++i;
    } else if (c == '\t') {
      emit(std::string_view(" "));
      ++i;
    } else if (c < 0x20 || c == 0x7F) {
      emit(kReplacement);
      ++i;
    } else if (std::size_t n = utf8_length(text, i); n == 0) {
      emit(kReplacement);
      ++i;
    } else {
      emit(text.substr(i, n));
      i += n;
    }
  }
}

std::string probability(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", p);
  return buf;
}

std::string seconds(double s) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

std::string id(const char* prefix, std::size_t i) {
  return prefix + std::to_string(i);
}

std::string given_text(const std::map<std::string, std::string>& given) {
  std::string out;
  for (const auto& [node, value] : given) out += (out.empty() ? "" : ", ") + node + "=" + value;
  return out;
}

std::string agents_text(const PlanNode& n) {
  std::string who;
  for (std::size_t i = 0; i < n.agents.size(); ++i) who += (i ? ", " : "") + n.agents[i];
  return who;
}

std::string path_text(const PlanGraph& g, int entry) {
  std::string out;
  for (const std::string& step : path_of(g, entry)) out += (out.empty() ? "" : " / ") + step;
  return out;
}

// What hovering over an action shows: everything the label leaves out.
std::string node_tooltip(const PlanGraph& g, const PlanNode& n) {
  std::string t = std::to_string(n.id) + ": " + n.op + " by " + agents_text(n) + "\nduration " +
                  seconds(n.duration) + ", at most " + std::to_string(n.attempts) + " attempts";
  if (n.variant) {
    t += "\nvariant " + n.variant->value + " from " + n.variant->network + "." + n.variant->node;
    if (!n.variant->given.empty()) t += " given " + given_text(n.variant->given);
  }
  if (n.parent >= 0) t += "\n" + path_text(g, n.parent);
  return t;
}

std::string ask_label(const AskPoint& a) {
  std::string label = "ask: " + a.task + "\n" + a.network + "." + a.node + " (threshold " +
                      probability(a.threshold) + ")";
  for (const auto& [outcome, p] : a.candidates) {
    label += "\n" + outcome + " " + probability(p) + (outcome == a.chosen ? "  (planned)" : "");
  }
  return label;
}

std::string attr(std::string_view name, std::string_view value) {
  return std::string(name) + "=" + dot_string(value);
}

// The node statement of an action, in the given view.
std::string action_statement(const PlanGraph& g, const PlanNode& n, const std::set<int>& critical,
                             const char* indent) {
  std::string classes = "action";
  if (n.variant) classes += " variant";
  if (n.agents.size() > 1) classes += " shared";
  if (critical.count(n.id)) classes += " critical";
  std::string label = dot_node_label(n);
  if (n.agents.size() > 1) label += "\n" + agents_text(n);
  std::string out = std::string(indent) + id("n", static_cast<std::size_t>(n.id)) + " [" +
                    attr("id", id("n", static_cast<std::size_t>(n.id))) + ", " +
                    attr("class", classes) + ", " + attr("label", label) + ", " +
                    attr("tooltip", node_tooltip(g, n));
  if (n.agents.size() > 1) out += ", style=\"rounded,filled,bold\"";
  if (critical.count(n.id)) out += ", penwidth=2";
  if (n.variant) out += ", fillcolor=\"#eef5ff\"";
  return out + "];\n";
}

// For each tree entry, the lowest-id action below it (-1 when none is).
std::vector<int> first_action_below(const PlanGraph& g) {
  std::vector<int> first(g.tree.size(), -1);
  for (const PlanNode& n : g.nodes) {
    for (int e = n.parent; e >= 0; e = g.tree[static_cast<std::size_t>(e)].parent) {
      int& f = first[static_cast<std::size_t>(e)];
      if (f != -1 && f <= n.id) break;  // so is everything above it
      f = n.id;
    }
  }
  return first;
}

// The tree entry of a task's ask point: the entry of its task called from its parent entry.
int ask_entry(const PlanGraph& g, const AskPoint& a) {
  if (a.action >= 0) return -1;
  for (std::size_t e = 0; e < g.tree.size(); ++e) {
    if (g.tree[e].parent == a.parent && g.tree[e].task == a.task) return static_cast<int>(e);
  }
  return -1;
}

std::string edge_classes(unsigned kinds) {
  std::string out = kinds & static_cast<unsigned>(EdgeKind::causal) ? "causal" : "ordering";
  for (EdgeKind k : {EdgeKind::resource, EdgeKind::interference, EdgeKind::sequence}) {
    if (kinds & static_cast<unsigned>(k)) out += " " + to_string(k);
  }
  return out;
}

std::string edge_style(unsigned kinds) {
  if (kinds & static_cast<unsigned>(EdgeKind::causal)) return "style=solid, penwidth=1.4";
  if (kinds & static_cast<unsigned>(EdgeKind::sequence)) return "style=dashed, color=\"#555555\"";
  if (kinds & static_cast<unsigned>(EdgeKind::interference)) {
    return "style=dashed, color=\"#8a5a9e\"";
  }
  return "style=dotted, color=\"#777777\"";
}

std::string header(const PlanGraph& g, const char* name, const char* rankdir) {
  std::string title = g.domain + " / " + g.problem;
  if (g.makespan > 0) title += "  (makespan " + seconds(g.makespan) + ")";
  return std::string("digraph ") + name + " {\n  graph [" + attr("rankdir", rankdir) + ", " +
         attr("label", title) +
         ", labelloc=t, fontname=\"DejaVu Sans\", fontsize=12, newrank=true];\n"
         "  node [shape=box, style=\"rounded,filled\", fillcolor=white, fontname=\"DejaVu "
         "Sans\", fontsize=10];\n"
         "  edge [fontname=\"DejaVu Sans\", fontsize=9];\n";
}

// Ask points and the `choose` decisions that have none, with an edge to what they decided.
std::string decisions(const PlanGraph& g, const std::vector<int>& first, bool tree) {
  std::string out;
  std::set<int> asked;
  for (std::size_t i = 0; i < g.ask_points.size(); ++i) {
    const AskPoint& a = g.ask_points[i];
    const int entry = ask_entry(g, a);
    if (entry >= 0) asked.insert(entry);
    out += "  " + id("ask", i) + " [" + attr("id", id("ask", i)) + ", class=\"ask\", " +
           attr("label", ask_label(a)) + ", " +
           attr("tooltip", "asked " + a.network + "." + a.node +
                               (a.given.empty() ? "" : " given " + given_text(a.given)) +
                               "; the plan goes on with " + a.chosen) +
           ", shape=diamond, style=filled, fillcolor=\"#fff3cd\"];\n";
    int target = a.action;
    if (target < 0 && entry >= 0) target = first[static_cast<std::size_t>(entry)];
    std::string to = target >= 0 ? id("n", static_cast<std::size_t>(target)) : "";
    if (tree && entry >= 0) to = id("t", static_cast<std::size_t>(entry));
    if (!to.empty()) {
      out += "  " + id("ask", i) + " -> " + to +
             " [class=\"ask\", style=dashed, color=\"#b8860b\", arrowhead=vee];\n";
    }
  }
  if (tree) return out;  // the tree view marks choices on their entries
  for (std::size_t e = 0; e < g.tree.size(); ++e) {
    const TaskEntry& t = g.tree[e];
    if (t.choice_network.empty() || asked.count(static_cast<int>(e))) continue;
    out += "  " + id("choice", e) + " [" + attr("id", id("choice", e)) + ", class=\"choice\", " +
           attr("label", "choose " + t.task + "\n" + t.choice_network + "." + t.choice_node +
                             " = " + t.choice_value) +
           ", " +
           attr("tooltip",
                "method " + t.method +
                    (t.choice_given.empty() ? "" : "; given " + given_text(t.choice_given))) +
           ", shape=hexagon, style=filled, fillcolor=\"#e8f5e9\"];\n";
    if (first[e] >= 0) {
      out += "  " + id("choice", e) + " -> " + id("n", static_cast<std::size_t>(first[e])) +
             " [class=\"choice\", style=dashed, color=\"#2e7d32\", arrowhead=vee];\n";
    }
  }
  return out;
}

std::string plan_view(const PlanGraph& g) {
  const std::set<int> critical(g.critical_path.begin(), g.critical_path.end());
  std::string out = header(g, "plan", "LR");
  for (std::size_t a = 0; a < g.agents.size(); ++a) {
    const AgentInfo& agent = g.agents[a];
    out += "  subgraph " + id("cluster_agent_", a) + " {\n    " + attr("id", id("lane", a)) +
           ";\n    class=\"lane\";\n    " + attr("label", agent.name + " (" + agent.kind + ")") +
           ";\n    style=\"rounded,filled\";\n    fillcolor=\"#f5f7fa\";\n    color=\"#9aa5b1\";\n";
    for (const PlanNode& n : g.nodes) {
      if (n.agents.size() == 1 && n.agents[0] == agent.name) {
        out += action_statement(g, n, critical, "    ");
      }
    }
    out += "  }\n";
  }
  for (const PlanNode& n : g.nodes) {
    if (n.agents.size() != 1) out += action_statement(g, n, critical, "  ");
  }
  for (const PlanEdge& e : g.edges) {
    out += "  " + id("n", static_cast<std::size_t>(e.from)) + " -> " +
           id("n", static_cast<std::size_t>(e.to)) + " [" + attr("class", edge_classes(e.kinds)) +
           ", " + edge_style(e.kinds) + "];\n";
  }
  out += decisions(g, first_action_below(g), false);
  return out + "}\n";
}

std::string tree_view(const PlanGraph& g) {
  const std::set<int> critical(g.critical_path.begin(), g.critical_path.end());
  std::string out = header(g, "tree", "TB");
  for (std::size_t e = 0; e < g.tree.size(); ++e) {
    const TaskEntry& t = g.tree[e];
    std::string label = t.task;
    if (!t.method.empty()) label += "\nmethod " + t.method;
    bool chosen = !t.choice_network.empty();
    if (chosen) {
      label += "\nchoose " + t.choice_network + "." + t.choice_node + " = " + t.choice_value;
    }
    out += "  " + id("t", e) + " [" + attr("id", id("t", e)) + ", " +
           attr("class", chosen ? "task choice" : "task") + ", " + attr("label", label) + ", " +
           attr("tooltip",
                path_text(g, static_cast<int>(e)) +
                    (t.choice_given.empty() ? "" : "\ngiven " + given_text(t.choice_given))) +
           ", shape=box, style=filled, fillcolor=" + (chosen ? "\"#e8f5e9\"" : "\"#eef1f6\"") +
           "];\n";
    if (t.parent >= 0) {
      out += "  " + id("t", static_cast<std::size_t>(t.parent)) + " -> " + id("t", e) +
             " [class=\"decomposition\"];\n";
    }
  }
  for (const PlanNode& n : g.nodes) {
    out += action_statement(g, n, critical, "  ");
    if (n.parent >= 0) {
      out += "  " + id("t", static_cast<std::size_t>(n.parent)) + " -> " +
             id("n", static_cast<std::size_t>(n.id)) + " [class=\"decomposition\"];\n";
    }
  }
  out += decisions(g, first_action_below(g), true);
  return out + "}\n";
}

}  // namespace

std::string dot_string(std::string_view text) {
  std::string out = "\"";
  out.reserve(text.size() + 2);
  for_each_shown(text, [&](std::string_view ch) {
    if (ch == "\n") {
      out += "\\n";
    } else if (ch == "\"") {
      out += "\\\"";
    } else if (ch == "\\") {
      out += "\\\\";
    } else if (ch == "&") {
      out += "&amp;";
    } else {
      out += ch;
    }
  });
  return out + "\"";
}

std::string dot_shown_text(std::string_view text) {
  std::string out;
  for_each_shown(text, [&](std::string_view ch) { out += ch; });
  return out;
}

std::string dot_node_label(const PlanNode& n) {
  std::string label = std::to_string(n.id) + ": " + n.op + "(";
  for (std::size_t i = 0; i < n.params.size(); ++i) {
    label += (i ? ", " : "") + n.params[i].second;
  }
  label += ")";
  if (n.variant) {
    const Variant& v = *n.variant;
    auto chosen = v.posterior.find(v.value);
    label += "\n" + v.value;
    if (chosen != v.posterior.end()) label += "  P=" + probability(chosen->second);
    std::string others;
    for (const auto& [value, p] : v.posterior) {
      if (value != v.value) others += (others.empty() ? "" : ", ") + value + " " + probability(p);
    }
    if (!others.empty()) label += "\n(" + others + ")";
  }
  return label;
}

std::string to_dot(const PlanGraph& g, DotView view) {
  return view == DotView::tree ? tree_view(g) : plan_view(g);
}

}  // namespace coplan::ir
