// Seeded random networks written as BIF: reading them back gives the engine's marginals and
// conditional queries equal to brute-force enumeration of the joint (computed here from the
// generator's own tables, not through the library); mutated texts give either an error inside the
// file or a network on which queries succeed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/compiled_query.hpp"
#include "runtime/bn/inference.hpp"

namespace coplan::bn::random_bif_test {
namespace {

// A network as the generator knows it: independent of Network.
struct RandomNode {
  std::string name;
  std::vector<std::string> values;
  std::vector<int> parents;  // indices into RandomNet::nodes
  std::vector<double> cpt;   // rows (first parent slowest) × values
};

struct RandomNet {
  std::vector<RandomNode> nodes;

  std::size_t rows(const RandomNode& n) const {
    std::size_t r = 1;
    for (int p : n.parents) r *= nodes[static_cast<std::size_t>(p)].values.size();
    return r;
  }
};

std::string number(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

RandomNet generate(std::mt19937_64& rng) {
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  RandomNet net;
  const int n = uniform(1, 8);
  // A random topological order, so declaration order and graph order differ.
  std::vector<int> rank(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) rank[static_cast<std::size_t>(i)] = i;
  std::shuffle(rank.begin(), rank.end(), rng);
  for (int i = 0; i < n; ++i) {
    RandomNode node;
    node.name = "N" + std::to_string(i);
    const int card = uniform(2, 4);
    for (int v = 0; v < card; ++v) node.values.push_back("v" + std::to_string(v));
    net.nodes.push_back(std::move(node));
  }
  for (int i = 0; i < n; ++i) {
    std::vector<int> earlier;
    for (int j = 0; j < n; ++j) {
      if (rank[static_cast<std::size_t>(j)] < rank[static_cast<std::size_t>(i)])
        earlier.push_back(j);
    }
    std::shuffle(earlier.begin(), earlier.end(), rng);
    const int k = std::min<int>(uniform(0, 3), static_cast<int>(earlier.size()));
    net.nodes[static_cast<std::size_t>(i)].parents.assign(earlier.begin(), earlier.begin() + k);
  }
  std::uniform_real_distribution<double> weight(0.0, 1.0);
  for (RandomNode& node : net.nodes) {
    const std::size_t card = node.values.size();
    for (std::size_t r = 0; r < net.rows(node); ++r) {
      std::vector<double> row(card);
      double sum = 0;
      for (double& x : row) {
        x = uniform(0, 9) == 0 ? 0.0 : weight(rng);  // some impossible values
        sum += x;
      }
      if (!(sum > 0)) row[0] = sum = 1.0;
      for (double& x : row) x /= sum;
      node.cpt.insert(node.cpt.end(), row.begin(), row.end());
    }
  }
  return net;
}

// BIF text in one of three styles: parent tuples, a pgmpy `table` (child's values slowest), or
// tuples with a `default` row for the rest. Properties and comments are sprinkled in.
std::string to_bif(const RandomNet& net, std::mt19937_64& rng) {
  auto coin = [&]() { return std::uniform_int_distribution<int>(0, 1)(rng) == 1; };
  std::string out = "// generated\nnetwork random {\n  property seed = 1 ;\n}\n";
  for (const RandomNode& n : net.nodes) {
    out +=
        "variable " + n.name + " {\n  type discrete [ " + std::to_string(n.values.size()) + " ] { ";
    for (std::size_t v = 0; v < n.values.size(); ++v) out += (v ? ", " : "") + n.values[v];
    out += " };\n";
    if (coin()) out += "  property position = (1, 2) ;\n";
    out += "}\n";
  }
  for (const RandomNode& n : net.nodes) {
    out += "probability ( " + n.name;
    for (std::size_t i = 0; i < n.parents.size(); ++i)
      out += (i ? ", " : " | ") + net.nodes[static_cast<std::size_t>(n.parents[i])].name;
    out += " ) {\n";
    const std::size_t card = n.values.size(), rows = net.rows(n);
    const int style = std::uniform_int_distribution<int>(0, 2)(rng);
    if (style == 1 || n.parents.empty()) {
      out += "  table";
      for (std::size_t v = 0; v < card; ++v) {
        for (std::size_t r = 0; r < rows; ++r) out += " " + number(n.cpt[r * card + v]) + ",";
      }
      out.back() = ';';
      out += "\n";
    } else {
      // Style 2: the last row becomes the default when every row equals it or it is listed.
      for (std::size_t r = 0; r < rows; ++r) {
        std::string key;
        std::size_t rest = r;
        for (std::size_t i = n.parents.size(); i-- > 0;) {
          const RandomNode& p = net.nodes[static_cast<std::size_t>(n.parents[i])];
          key = p.values[rest % p.values.size()] + (key.empty() ? "" : ", ") + key;
          rest /= p.values.size();
        }
        if (style == 2 && r + 1 == rows) {
          out += "  default";
        } else {
          out += "  (" + key + ")";
        }
        for (std::size_t v = 0; v < card; ++v)
          out += std::string(v ? "," : "") + " " + number(n.cpt[r * card + v]);
        out += ";\n";
      }
    }
    out += "}\n";
  }
  return out;
}

struct Query {
  int node = 0;
  std::vector<std::pair<int, int>> evidence;  // (node, value)
};

// P(node = · | evidence) by summing the full joint; returns P(evidence).
double brute_force(const RandomNet& net, const Query& q, std::vector<double>& post) {
  const std::size_t n = net.nodes.size();
  std::vector<std::size_t> a(n, 0);
  post.assign(net.nodes[static_cast<std::size_t>(q.node)].values.size(), 0.0);
  while (true) {
    bool consistent = true;
    for (auto [e, v] : q.evidence)
      consistent = consistent && a[static_cast<std::size_t>(e)] == static_cast<std::size_t>(v);
    if (consistent) {
      double p = 1;
      for (std::size_t i = 0; i < n; ++i) {
        const RandomNode& node = net.nodes[i];
        std::size_t row = 0;
        for (int par : node.parents) {
          row = row * net.nodes[static_cast<std::size_t>(par)].values.size() +
                a[static_cast<std::size_t>(par)];
        }
        p *= node.cpt[row * node.values.size() + a[i]];
      }
      post[a[static_cast<std::size_t>(q.node)]] += p;
    }
    std::size_t i = n;
    while (i-- > 0) {
      if (++a[i] < net.nodes[i].values.size()) break;
      a[i] = 0;
    }
    if (i == static_cast<std::size_t>(-1)) break;
  }
  double total = 0;
  for (double x : post) total += x;
  if (total > 0) {
    for (double& x : post) x /= total;
  }
  return total;
}

void expect_engine_matches(const RandomNet& truth, const Network& net, std::mt19937_64& rng,
                           const std::string& where) {
  Engine engine(net);
  std::vector<Query> queries;
  for (int i = 0; i < static_cast<int>(truth.nodes.size()); ++i) queries.push_back({i, {}});
  for (int k = 0; k < 4; ++k) {
    Query q;
    const int n = static_cast<int>(truth.nodes.size());
    q.node = std::uniform_int_distribution<int>(0, n - 1)(rng);
    const int count = std::uniform_int_distribution<int>(1, std::min(3, n))(rng);
    for (int e = 0; e < count; ++e) {
      const int node = std::uniform_int_distribution<int>(0, n - 1)(rng);
      if (std::any_of(q.evidence.begin(), q.evidence.end(),
                      [&](auto p) { return p.first == node; }))
        continue;
      const int card = static_cast<int>(truth.nodes[static_cast<std::size_t>(node)].values.size());
      q.evidence.emplace_back(node, std::uniform_int_distribution<int>(0, card - 1)(rng));
    }
    queries.push_back(q);
  }
  for (const Query& q : queries) {
    std::vector<double> expected;
    const double p_evidence = brute_force(truth, q, expected);
    Evidence ev;
    for (auto [e, v] : q.evidence) {
      ev.push_back({*net.node_id(truth.nodes[static_cast<std::size_t>(e)].name), v});
    }
    const NodeId id = *net.node_id(truth.nodes[static_cast<std::size_t>(q.node)].name);
    auto got = engine.posterior(id, ev);
    auto p = engine.evidence_probability(ev);
    ASSERT_TRUE(p.ok()) << where << ": " << p.error().describe();
    EXPECT_NEAR(*p, p_evidence, 1e-9) << where;
    if (!(p_evidence > 0)) {
      EXPECT_FALSE(got.ok()) << where << ": evidence of probability zero was accepted";
      continue;
    }
    ASSERT_TRUE(got.ok()) << where << ": " << got.error().describe();
    ASSERT_EQ(got->size(), expected.size());
    for (std::size_t v = 0; v < expected.size(); ++v)
      EXPECT_NEAR((*got)[v], expected[v], 1e-9) << where << ", query node " << q.node;
  }
}

TEST(BnRandomBif, ReadBackMatchesBruteForceEnumeration) {
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    std::mt19937_64 rng(seed);
    const RandomNet truth = generate(rng);
    const std::string text = to_bif(truth, rng);
    const std::string where = "seed " + std::to_string(seed);
    std::vector<std::string> warnings;
    auto net = read_bif(text, "random.bif", &warnings);
    ASSERT_TRUE(net.ok()) << where << ": " << net.error().describe() << "\n" << text;
    EXPECT_TRUE(warnings.empty()) << where << ": " << warnings.front();
    ASSERT_EQ(net->size(), static_cast<int>(truth.nodes.size()));
    expect_engine_matches(truth, *net, rng, where);
    // write_bif reads back as the same numbers.
    auto again = read_bif(write_bif(*net), "again.bif");
    ASSERT_TRUE(again.ok()) << where << ": " << again.error().describe();
    for (NodeId id = 0; id < net->size(); ++id) {
      EXPECT_EQ(again->node(id).probs, net->node(id).probs) << where;
    }
  }
}

// --- mutations ---------------------------------------------------------------------------------

struct Piece {
  std::size_t begin = 0, size = 0;
};

// Word and punctuation pieces of a BIF text (a rough split, enough to pick mutation points).
std::vector<Piece> pieces(const std::string& text) {
  std::vector<Piece> out;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (std::string_view("{}[]()|,;").find(c) != std::string_view::npos) {
      out.push_back({i++, 1});
    } else {
      std::size_t j = i;
      while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j])) &&
             std::string_view("{}[]()|,;").find(text[j]) == std::string_view::npos)
        ++j;
      out.push_back({i, j - i});
      i = j;
    }
  }
  return out;
}

const std::vector<std::string> kReplacements = {
    "{",           "}",          "(",        ")",           "[",          "]",     ";",
    ",",           "|",          "variable", "probability", "network",    "table", "default",
    "property",    "type",       "discrete", "continuous",  "0",          "1",     "0.5",
    "-1",          "2",          "1e309",    "1e-400",      "nan",        "inf",   "0x10",
    "99999999999", "2147483648", "16777217", "65537",       "4294967296", "N0",    "N1",
    "v0",          "v1",         "v9",       "\"",          "\"q\"",      "/*",    "*/",
    "//",          "",           "\n",       "\xff"};

std::string mutate(const std::string& text, std::mt19937_64& rng) {
  std::string out = text;
  const int count = std::uniform_int_distribution<int>(1, 3)(rng);
  for (int m = 0; m < count; ++m) {
    const std::vector<Piece> p = pieces(out);
    if (p.empty()) return out;
    const Piece at = p[std::uniform_int_distribution<std::size_t>(0, p.size() - 1)(rng)];
    const std::string& pick =
        kReplacements[std::uniform_int_distribution<std::size_t>(0, kReplacements.size() - 1)(rng)];
    switch (std::uniform_int_distribution<int>(0, 4)(rng)) {
      case 0:  // delete
        out.erase(at.begin, at.size);
        break;
      case 1:  // duplicate
        out.insert(at.begin, out.substr(at.begin, at.size) + " ");
        break;
      case 2:  // replace
        out.replace(at.begin, at.size, pick);
        break;
      case 3:  // insert
        out.insert(at.begin, pick + " ");
        break;
      default: {  // a huge cardinality for a declared count
        const std::size_t bracket = out.find("[ ", at.begin);
        if (bracket == std::string::npos) break;
        const std::size_t end = out.find(' ', bracket + 2);
        out.replace(bracket + 2, end - bracket - 2, pick.empty() ? "16777217" : "65537");
        break;
      }
    }
  }
  return out;
}

// line:col of an error must point into the text (the column may be one past a line's end).
void expect_position_inside(const std::string& text, const Error& e, const std::string& where) {
  std::vector<std::size_t> lengths{0};
  for (char c : text) {
    if (c == '\n') {
      lengths.push_back(0);
    } else {
      ++lengths.back();
    }
  }
  ASSERT_EQ(e.file, "mutated.bif") << where;
  ASSERT_GE(e.line, 1) << where << ": " << e.describe();
  ASSERT_LE(e.line, static_cast<int>(lengths.size())) << where << ": " << e.describe();
  EXPECT_GE(e.column, 1) << where << ": " << e.describe();
  EXPECT_LE(e.column, static_cast<int>(lengths[static_cast<std::size_t>(e.line - 1)]) + 1)
      << where << ": " << e.describe();
  EXPECT_FALSE(e.message.empty()) << where;
}

TEST(BnRandomBif, MutatedTextsGiveALocatedErrorOrAWorkingNetwork) {
  int errors = 0, accepted = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    std::mt19937_64 rng(seed * 7919);
    const RandomNet truth = generate(rng);
    const std::string text = mutate(to_bif(truth, rng), rng);
    const std::string where = "mutation seed " + std::to_string(seed);
    auto net = read_bif(text, "mutated.bif");
    if (!net.ok()) {
      ++errors;
      expect_position_inside(text, net.error(), where);
      continue;
    }
    ++accepted;
    ASSERT_GT(net->size(), 0) << where;
    Engine engine(*net);
    for (NodeId id = 0; id < net->size(); ++id) {
      auto post = engine.posterior(id, {});
      ASSERT_TRUE(post.ok()) << where << ": " << post.error().describe();
      double sum = 0;
      for (double x : *post) sum += x;
      EXPECT_NEAR(sum, 1.0, 1e-9) << where;
    }
    // One evidence query: it succeeds or says the evidence is impossible.
    Evidence ev{{net->size() - 1, 0}};
    auto post = engine.posterior(0, ev);
    if (!post.ok()) {
      EXPECT_NE(post.error().message.find("probability zero"), std::string::npos) << where;
    }
  }
  // Both outcomes occur, so the property is exercised on both sides.
  EXPECT_GT(errors, 100);
  EXPECT_GT(accepted, 10);
}

}  // namespace
}  // namespace coplan::bn::random_bif_test
