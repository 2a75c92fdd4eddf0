// Drawing plan graphs (docs/plan-graph.md, "Drawing"): every DOT string shows exactly its text
// once Graphviz renders it (checked on generated names through libgvc itself), the plan and tree
// views against golden DOT and the structure of their SVG, and `coplan graph` as a user runs it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "compiler/ir/plan_graph_dot.hpp"
#include "runtime/report/graph_render.hpp"
#include "tests/support/cli_fixture.hpp"

namespace coplan::graph_render_tests {
namespace {

namespace fs = std::filesystem;
using testing_cli::slurp;

const fs::path kGoldenDir = fs::path(COPLAN_SOURCE_DIR) / "tests/golden/graph";

void append_utf8(std::string& out, unsigned cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// XML character data as a reader sees it. Graphviz writes the second of two spaces as &#160;,
// which reads here as the space it stands for.
std::string xml_text(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    std::size_t end = s.find(';', i);
    std::string_view e = s.substr(i + 1, end - i - 1);
    if (e == "amp") {
      out += '&';
    } else if (e == "lt") {
      out += '<';
    } else if (e == "gt") {
      out += '>';
    } else if (e == "quot") {
      out += '"';
    } else if (e == "apos") {
      out += '\'';
    } else if (!e.empty() && e[0] == '#') {
      unsigned cp = e.size() > 1 && (e[1] == 'x' || e[1] == 'X')
                        ? static_cast<unsigned>(std::stoul(std::string(e.substr(2)), nullptr, 16))
                        : static_cast<unsigned>(std::stoul(std::string(e.substr(1))));
      if (cp == 160) cp = ' ';
      append_utf8(out, cp);
    } else {
      ADD_FAILURE() << "unknown entity &" << e << ";";
    }
    i = end;
  }
  return out;
}

// The SVG group of the element Graphviz drew for `id` (a node, a cluster), up to the next
// element's comment.
std::string svg_group(const std::string& svg, const std::string& id) {
  std::size_t start = svg.find("<g id=\"" + id + "\"");
  if (start == std::string::npos) return "";
  std::size_t end = svg.find("<!--", start);
  std::size_t next_cluster = svg.find("<g id=\"clust", start + 1);
  end = std::min(end, next_cluster);
  return svg.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

// The lines of text drawn in a group, decoded.
std::vector<std::string> text_lines(const std::string& group) {
  std::vector<std::string> out;
  for (std::size_t at = group.find("<text"); at != std::string::npos;
       at = group.find("<text", at + 1)) {
    std::size_t open = group.find('>', at) + 1;
    std::size_t close = group.find("</text>", open);
    out.push_back(xml_text(group.substr(open, close - open)));
  }
  return out;
}

// What a person reads in the drawing of `text`: its shown text, line by line. Graphviz leaves
// a line with no characters out of the SVG (its space stays), so empty lines are not compared.
std::vector<std::string> shown_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(ir::dot_shown_text(text));
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

std::vector<std::string> non_empty(std::vector<std::string> lines) {
  std::erase_if(lines, [](const std::string& l) { return l.empty(); });
  return lines;
}

// Pieces names are made of: what DOT, Graphviz's label escapes, its HTML entities and SVG treat
// specially, UTF-8 of every length, control characters and bytes that are not UTF-8.
const std::vector<std::string> kPieces = {
    "\"",    "\\",   "\\n", "\\N",  "\\G",  "\\l",  "\\\"",     "&",        "&amp;", "&lt;",
    "&#65;", "<",    ">",   "'",    "\n",   "\n\n", " ",        "  ",       "\t",    "é",
    "日本",  "🙂", "ß",   "\x01", "\x7f", "\xff", "\xc3",     "\xe6\x97", "{",     "}",
    "|",     "-",    "--",  "->",   "%s",   "a",    "left_arm", "CF",       "x y",   "\u00a0"};

std::string random_name(std::mt19937& rng) {
  std::uniform_int_distribution<std::size_t> count(1, 8), piece(0, kPieces.size() - 1);
  std::string out;
  for (std::size_t n = count(rng); n > 0; --n) out += kPieces[piece(rng)];
  return out;
}

ir::PlanGraph one_action(const std::string& op, const std::string& agent,
                         const std::string& param) {
  ir::PlanGraph g;
  g.domain = "d";
  g.problem = "p";
  g.agents.push_back({agent, "Arm", 1});
  ir::PlanNode n;
  n.op = op;
  n.agents = {agent};
  n.params = {{"x", param}};
  g.nodes.push_back(n);
  compute_derived(g);
  return g;
}

std::string render_svg(const std::string& dot) {
  std::string error;
  auto svg = report::render_dot(dot, "svg", error);
  EXPECT_TRUE(svg) << error << "\n" << dot;
  return svg.value_or("");
}

TEST(DotString, EscapesForTheLexerTheLabelEscapesAndEntities) {
  EXPECT_EQ(ir::dot_string("a\nb"), "\"a\\nb\"");
  EXPECT_EQ(ir::dot_string("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(ir::dot_string("\\N"), "\"\\\\N\"");
  EXPECT_EQ(ir::dot_string("a&b"), "\"a&amp;b\"");
  EXPECT_EQ(ir::dot_string("\xff"), "\"\xEF\xBF\xBD\"");
  EXPECT_EQ(ir::dot_string("日本"), "\"日本\"");
}

// The cause of the literal "\n" in drawn labels: the label held DOT's escape already and the
// quoting escaped its backslash again. The label is plain text; only dot_string escapes.
TEST(GraphRender, AVariantIsALineOfItsOwnNotALiteralBackslashN) {
  ir::PlanGraph g = one_action("get", "left_arm", "CF");
  g.nodes[0].variant = ir::Variant{"Robot", "Action", "GrabCenter", {{"GrabCenter", 0.75}}};
  EXPECT_EQ(ir::dot_node_label(g.nodes[0]), "0: get(CF)\nGrabCenter  P=0.75");
  std::string svg = render_svg(ir::to_dot(g));
  EXPECT_EQ(svg.find("\\n"), std::string::npos) << svg;
  EXPECT_EQ(text_lines(svg_group(svg, "n0")),
            (std::vector<std::string>{"0: get(CF)", "GrabCenter  P=0.75"}));
}

// Invariant: whatever the names of operators, objects and agents, Graphviz reads the DOT
// without an error, and the drawing shows each label exactly (line for line) as
// dot_shown_text gives it. Seeded; COPLAN_GRAPH_CASES runs more.
TEST(GraphRender, GeneratedNamesAreDrawnExactly) {
  const char* env = std::getenv("COPLAN_GRAPH_CASES");
  const int cases = env ? std::atoi(env) : 300;
  std::mt19937 rng(20261217);
  for (int c = 0; c < cases; ++c) {
    const std::string op = random_name(rng), agent = random_name(rng), param = random_name(rng);
    ir::PlanGraph g = one_action(op, agent, param);
    const std::string dot = ir::to_dot(g);
    std::string error;
    auto svg = report::render_dot(dot, "svg", error);
    ASSERT_TRUE(svg) << "case " << c << ": " << error << "\n" << dot;
    EXPECT_EQ(non_empty(text_lines(svg_group(*svg, "n0"))),
              shown_lines(ir::dot_node_label(g.nodes[0])))
        << "case " << c << "\n"
        << dot;
    EXPECT_EQ(non_empty(text_lines(svg_group(*svg, "lane0"))), shown_lines(agent + " (Arm)"))
        << "case " << c << "\n"
        << dot;
    if (HasFailure()) return;
  }
}

std::string golden(const std::string& name, const std::string& actual) {
  const fs::path path = kGoldenDir / name;
  if (std::getenv("UPDATE_GOLDEN")) {
    std::ofstream(path, std::ios::binary) << actual;
    return actual;
  }
  EXPECT_TRUE(fs::exists(path)) << path << " is missing (UPDATE_GOLDEN=1 writes it)";
  return slurp(path);
}

ir::PlanGraph golden_plan() {
  std::string error;
  auto g = ir::read_plan_graph(slurp(kGoldenDir / "stool_asks.plan.json"), error);
  EXPECT_TRUE(g) << error;
  return g.value_or(ir::PlanGraph{});
}

// What an SVG drawing is made of, one line per element, sorted: clusters, nodes with their
// classes and edges with theirs (not coordinates or pixels, nor the order Graphviz writes them
// in, which varies between layouts in one process).
std::string svg_structure(const std::string& svg) {
  std::vector<std::string> lines;
  for (std::size_t at = svg.find("<g id=\""); at != std::string::npos;
       at = svg.find("<g id=\"", at + 1)) {
    std::size_t id_end = svg.find('"', at + 7);
    std::string id = svg.substr(at + 7, id_end - at - 7);
    std::size_t tag_end = svg.find('>', at);
    std::string tag = svg.substr(at, tag_end - at);
    std::size_t cls = tag.find("class=\"");
    if (cls == std::string::npos) continue;  // the links inside nodes
    std::string classes = tag.substr(cls + 7, tag.find('"', cls + 7) - cls - 7);
    std::size_t title = svg.find("<title>", tag_end);
    std::string name = xml_text(svg.substr(title + 7, svg.find("</title>", title) - title - 7));
    lines.push_back(classes + " " + (classes.rfind("edge", 0) == 0 ? name : id + " " + name));
  }
  std::sort(lines.begin(), lines.end());
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

TEST(GraphRender, PlanViewMatchesItsGoldenDotAndSvgStructure) {
  ir::PlanGraph g = golden_plan();
  const std::string dot = ir::to_dot(g, ir::DotView::plan);
  EXPECT_EQ(dot, golden("stool_asks.plan.dot", dot));
  const std::string structure = svg_structure(render_svg(dot));
  EXPECT_EQ(structure, golden("stool_asks.plan.svg.txt", structure));
  // One lane per agent, each action once, both ask points, choices without an ask point.
  for (const char* lane :
       {"cluster lane lane0 cluster_agent_0", "cluster lane lane1", "cluster lane lane2"}) {
    EXPECT_NE(structure.find(lane), std::string::npos) << lane << "\n" << structure;
  }
  for (const auto& n : g.nodes) {
    EXPECT_NE(structure.find(" n" + std::to_string(n.id) + " n" + std::to_string(n.id) + "\n"),
              std::string::npos)
        << n.id;
  }
  EXPECT_NE(structure.find("node ask ask0"), std::string::npos);
  EXPECT_NE(structure.find("node ask ask1"), std::string::npos);
  EXPECT_NE(structure.find("edge ask ask0->n1"), std::string::npos) << structure;
  EXPECT_NE(structure.find("node choice"), std::string::npos);
  EXPECT_NE(structure.find("edge causal"), std::string::npos);
  EXPECT_NE(structure.find("edge ordering resource"), std::string::npos);
}

TEST(GraphRender, TreeViewMatchesItsGoldenDotAndSvgStructure) {
  ir::PlanGraph g = golden_plan();
  const std::string dot = ir::to_dot(g, ir::DotView::tree);
  EXPECT_EQ(dot, golden("stool_asks.tree.dot", dot));
  const std::string structure = svg_structure(render_svg(dot));
  EXPECT_EQ(structure, golden("stool_asks.tree.svg.txt", structure));
  for (std::size_t e = 0; e < g.tree.size(); ++e) {
    EXPECT_NE(structure.find(" t" + std::to_string(e) + " t" + std::to_string(e) + "\n"),
              std::string::npos)
        << e;
  }
  EXPECT_NE(structure.find("node task choice"), std::string::npos);
  EXPECT_NE(structure.find("edge decomposition t0->t1"), std::string::npos) << structure;
  EXPECT_NE(structure.find("node ask ask1"), std::string::npos);
}

// Graphviz 2.42 writes a graph's clusters in another order on a second layout in one process;
// the renderer puts them back in order, so a report's plan graph does not depend on what was
// drawn before it.
TEST(GraphRender, EqualDotGivesEqualSvgAgainInOneProcess) {
  const std::string dot = ir::to_dot(golden_plan());
  const std::string first = render_svg(dot);
  render_svg(ir::to_dot(golden_plan(), ir::DotView::tree));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(render_svg(dot), first) << "drawing " << i + 2;
}

TEST(GraphRender, BadDotIsAnErrorNotACrash) {
  std::string error;
  EXPECT_FALSE(report::render_dot("digraph { a -> ", "svg", error));
  EXPECT_NE(error.find("could not read"), std::string::npos) << error;
  EXPECT_FALSE(report::render_dot("digraph { a }", "gif", error));
  EXPECT_NE(error.find("svg, png"), std::string::npos) << error;
}

class GraphCli : public testing_cli::CliTest {
 protected:
  fs::path plan() { return kGoldenDir / "stool_asks.plan.json"; }
};

TEST_F(GraphCli, TheFormatIsTakenFromTheFileName) {
  auto r = coplan("graph " + plan().string() + " -o " + (dir_ / "plan.svg").string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::string svg = slurp(dir_ / "plan.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("class=\"cluster lane\""), std::string::npos);
  r = coplan("graph " + plan().string() + " --view tree -o " + (dir_ / "tree.png").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(dir_ / "tree.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  r = coplan("graph " + plan().string() + " -o " + (dir_ / "plan.gv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(dir_ / "plan.gv"), ir::to_dot(golden_plan()));
  r = coplan("graph " + plan().string() + " --format svg");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("<svg"), std::string::npos);
}

TEST_F(GraphCli, AnUnknownExtensionOrAConflictIsAnErrorNamingTheFormats) {
  auto r = coplan("graph " + plan().string() + " -o " + (dir_ / "plan.jpg").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("plan.jpg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dot, svg, png, json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "plan.jpg"));
  r = coplan("graph " + plan().string() + " --format svg -o " + (dir_ / "plan.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--format svg"), std::string::npos) << r.err;
  r = coplan("graph " + plan().string() + " --format pdf");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("dot, svg, png, json"), std::string::npos) << r.err;
  r = coplan("graph " + plan().string() + " --view sideways");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("plan, tree"), std::string::npos) << r.err;
  // Without -o an unnamed format is still dot.
  r = coplan("graph " + plan().string() + " -o " + (dir_ / "plan.txt").string() + " --format dot");
  EXPECT_EQ(r.status, 0) << r.err;
}

}  // namespace
}  // namespace coplan::graph_render_tests
