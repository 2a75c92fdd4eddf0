// The plan graph drawn for Graphviz (docs/plan-graph.md, "Drawing"): the plan view (one cluster,
// a swim lane, per agent; shared actions between them; ordering and causal edges drawn apart;
// variants with their posteriors; ask points and `choose` decisions marked) and the tree view
// (the decomposition tree down to the actions). Only DOT text is written here; rendering it to
// SVG or PNG is runtime/report/graph_render.hpp.
#pragma once

#include <string>
#include <string_view>

#include "compiler/ir/plan_graph.hpp"

namespace coplan::ir {

// A DOT string (with its quotes) that Graphviz shows as exactly `text`: the one escaping rule of
// every string this writer emits. A newline in `text` is a line break; `"` and `\` are escaped
// for the DOT lexer and for Graphviz's label escapes (`\N`, `\n`, `\l` stay literal); `&` is
// written `&amp;`, since Graphviz reads HTML entities in labels; a tab is a space, and other
// control characters and bytes that are not UTF-8 are shown as U+FFFD.
std::string dot_string(std::string_view text);

// The text Graphviz shows for dot_string(text): `text` with tabs as spaces and control
// characters and invalid UTF-8 as U+FFFD (what a drawing of `text` reads back as).
std::string dot_shown_text(std::string_view text);

enum class DotView { plan, tree };

// The label of a node in either view: "3: get(left_arm, LL)", then its variant with the
// posterior that chose it. Plain text with newlines; dot_string escapes it.
std::string dot_node_label(const PlanNode& n);

std::string to_dot(const PlanGraph& g, DotView view = DotView::plan);

}  // namespace coplan::ir
