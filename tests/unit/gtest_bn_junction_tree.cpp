// The junction tree gives every posterior and P(evidence) that variable elimination gives: on
// seeded random networks with random evidence (including impossible evidence), on the reference
// networks beside the sources, and on the BIF networks of $COPLAN_BIF_DIR when it is set.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/junction_tree.hpp"

namespace coplan::bn::junction_tree_test {
namespace {

namespace fs = std::filesystem;

// A random network: `n` nodes of 1–4 values, each with up to `max_parents` earlier nodes (in a
// shuffled order) as parents, tables with some zeros; sometimes several components.
Network random_network(std::mt19937_64& rng, int n, int max_parents) {
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  Network net("random");
  std::vector<int> rank(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) rank[static_cast<std::size_t>(i)] = i;
  std::shuffle(rank.begin(), rank.end(), rng);
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> values;
    // Mostly 2–4 values; now and then a node with a single value.
    for (int v = uniform(0, 9) == 0 ? 1 : uniform(2, 4); v-- > 0;)
      values.push_back("v" + std::to_string(values.size()));
    EXPECT_TRUE(net.add_node("N" + std::to_string(i), values).ok());
  }
  std::uniform_real_distribution<double> weight(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    std::vector<NodeId> earlier;
    for (int j = 0; j < n; ++j) {
      if (rank[static_cast<std::size_t>(j)] < rank[static_cast<std::size_t>(i)])
        earlier.push_back(j);
    }
    std::shuffle(earlier.begin(), earlier.end(), rng);
    earlier.resize(
        std::min<std::size_t>(earlier.size(), static_cast<std::size_t>(uniform(0, max_parents))));
    EXPECT_TRUE(net.set_parents(i, earlier).ok());
    std::vector<double> table;
    const int card = net.cardinality(i);
    for (int r = 0; r < net.row_count(i); ++r) {
      std::vector<double> row(static_cast<std::size_t>(card));
      double sum = 0;
      for (double& x : row) sum += x = uniform(0, 7) == 0 ? 0.0 : weight(rng);
      if (!(sum > 0)) row[0] = sum = 1;
      for (double& x : row) table.push_back(x / sum);
    }
    EXPECT_TRUE(net.set_probabilities(i, table, 1e-9).ok());
  }
  EXPECT_TRUE(net.validate().ok());
  return net;
}

// Every posterior of the tree equals variable elimination's, and so does P(evidence).
void expect_same_as_elimination(const Network& net, JunctionTree& jt, const Evidence& evidence,
                                double tolerance, const std::string& what) {
  Engine engine(net);
  auto pe = jt.calibrate(evidence);
  auto want = engine.evidence_probability(evidence);
  ASSERT_TRUE(want.ok()) << what << ": " << want.error().describe();
  if (!(*want > 0)) {
    ASSERT_FALSE(pe.ok()) << what << ": the evidence is impossible";
    EXPECT_NE(pe.error().message.find("probability zero"), std::string::npos);
    return;
  }
  ASSERT_TRUE(pe.ok()) << what << ": " << pe.error().describe();
  EXPECT_NEAR(*pe / *want, 1.0, tolerance) << what;
  for (NodeId n = 0; n < net.size(); ++n) {
    auto ve = engine.posterior(n, evidence);
    ASSERT_TRUE(ve.ok()) << what << ": " << ve.error().describe();
    const std::vector<double> got = jt.posterior(n);
    for (std::size_t v = 0; v < got.size(); ++v)
      ASSERT_NEAR(got[v], (*ve)[v], tolerance) << what << ", node " << net.node(n).name;
  }
}

Evidence random_evidence(const Network& net, std::mt19937_64& rng, int count) {
  std::vector<NodeId> ids(static_cast<std::size_t>(net.size()));
  for (NodeId i = 0; i < net.size(); ++i) ids[static_cast<std::size_t>(i)] = i;
  std::shuffle(ids.begin(), ids.end(), rng);
  Evidence ev;
  for (int k = 0; k < count && k < net.size(); ++k) {
    const NodeId n = ids[static_cast<std::size_t>(k)];
    ev.push_back({n, std::uniform_int_distribution<int>(0, net.cardinality(n) - 1)(rng)});
  }
  return ev;
}

TEST(BnJunctionTree, AgreesWithVariableEliminationOnRandomNetworks) {
  std::mt19937_64 rng(20261217);
  const int cases =
      std::getenv("COPLAN_BN_JT_CASES") ? std::atoi(std::getenv("COPLAN_BN_JT_CASES")) : 300;
  for (int k = 0; k < cases; ++k) {
    const int n = std::uniform_int_distribution<int>(1, 14)(rng);
    Network net = random_network(rng, n, k % 3 == 0 ? 1 : 3);
    auto jt = JunctionTree::compile(net);
    ASSERT_TRUE(jt.ok()) << jt.error().describe();
    const std::string what = "case " + std::to_string(k);
    expect_same_as_elimination(net, *jt, {}, 1e-12, what + ", no evidence");
    for (int q = 0; q < 3; ++q) {
      const Evidence ev = random_evidence(net, rng, std::uniform_int_distribution<int>(1, 4)(rng));
      expect_same_as_elimination(net, *jt, ev, 1e-10, what + ", evidence " + std::to_string(q));
    }
  }
}

TEST(BnJunctionTree, EveryCliqueFamilyAndRunningIntersectionHold) {
  std::mt19937_64 rng(7);
  for (int k = 0; k < 100; ++k) {
    Network net = random_network(rng, std::uniform_int_distribution<int>(2, 16)(rng), 3);
    auto jt = JunctionTree::compile(net);
    ASSERT_TRUE(jt.ok());
    // Running intersection: the cliques holding a node form a connected subtree, i.e. exactly
    // one of them has a parent that does not hold the node.
    for (NodeId v = 0; v < net.size(); ++v) {
      int tops = 0;
      for (std::size_t c = 0; c < jt->clique_count(); ++c) {
        const auto& vars = jt->clique(c);
        if (!std::binary_search(vars.begin(), vars.end(), v)) continue;
        const int p = jt->clique_parent(c);
        const bool up =
            p >= 0 && std::binary_search(jt->clique(static_cast<std::size_t>(p)).begin(),
                                         jt->clique(static_cast<std::size_t>(p)).end(), v);
        tops += !up;
      }
      EXPECT_EQ(tops, 1) << "case " << k << ", node " << v;
    }
    // Every family lies in one clique.
    for (NodeId v = 0; v < net.size(); ++v) {
      std::vector<NodeId> family = net.node(v).parents;
      family.push_back(v);
      std::sort(family.begin(), family.end());
      bool held = false;
      for (std::size_t c = 0; c < jt->clique_count() && !held; ++c)
        held =
            std::includes(jt->clique(c).begin(), jt->clique(c).end(), family.begin(), family.end());
      EXPECT_TRUE(held) << "case " << k << ", node " << v;
    }
  }
}

TEST(BnJunctionTree, ObservedNodesAndTableChanges) {
  std::mt19937_64 rng(3);
  Network net = random_network(rng, 6, 2);
  auto jt = JunctionTree::compile(net);
  ASSERT_TRUE(jt.ok());
  Engine engine(net);
  const auto prior = *engine.posterior(2, {});
  const int value = static_cast<int>(std::max_element(prior.begin(), prior.end()) - prior.begin());
  ASSERT_TRUE(jt->calibrate({{2, value}}).ok());
  EXPECT_TRUE(jt->calibrated());
  const auto post = jt->posterior(2);
  for (std::size_t v = 0; v < post.size(); ++v)
    EXPECT_EQ(post[v], static_cast<int>(v) == value ? 1.0 : 0.0);
  // Tables read at calibration: learning that changes a table changes the answer.
  std::vector<double> flat(net.node(0).probs.size(), 0.0);
  for (int r = 0; r < net.row_count(0); ++r)
    flat[static_cast<std::size_t>(r * net.cardinality(0))] = 1;
  ASSERT_TRUE(net.set_probabilities(0, flat).ok());
  ASSERT_TRUE(net.validate().ok());
  ASSERT_TRUE(jt->calibrate({}).ok());
  EXPECT_DOUBLE_EQ(jt->posterior(0)[0], 1.0);
  expect_same_as_elimination(net, *jt, {}, 1e-12, "after a table change");
}

TEST(BnJunctionTree, TooLargeATreeIsAnErrorNamingTheSizes) {
  // 26 binary roots with one child per pair: the moral graph is complete.
  Network net("dense");
  for (int i = 0; i < 26; ++i) ASSERT_TRUE(net.add_node("R" + std::to_string(i), {"a", "b"}).ok());
  for (int i = 0; i < 26; ++i) ASSERT_TRUE(net.set_probabilities(i, {0.5, 0.5}).ok());
  int c = 0;
  for (int i = 0; i < 26; ++i) {
    for (int j = i + 1; j < 26; ++j) {
      auto id = net.add_node("C" + std::to_string(c++), {"a", "b"});
      ASSERT_TRUE(id.ok());
      ASSERT_TRUE(net.set_parents(*id, std::vector<NodeId>{i, j}).ok());
      ASSERT_TRUE(net.set_probabilities(*id, {1, 0, 0, 1, 0, 1, 1, 0}).ok());
    }
  }
  ASSERT_TRUE(net.validate().ok());
  auto jt = JunctionTree::compile(net);
  ASSERT_FALSE(jt.ok());
  EXPECT_NE(jt.error().message.find("over the limit of 16777216 (2^24)"), std::string::npos)
      << jt.error().message;
  std::mt19937_64 rng(5);
  Network small = random_network(rng, 10, 3);
  auto refused = JunctionTree::compile(small, 4);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("over the limit of 4"), std::string::npos)
      << refused.error().message;
}

void check_bif_file(const fs::path& path) {
  auto net = read_bif_file(path.string());
  ASSERT_TRUE(net.ok()) << net.error().describe();
  auto jt = JunctionTree::compile(*net);
  if (!jt) {
    std::cout << path << ": answered per query instead: " << jt.error().message << "\n";
    return;
  }
  // Rows of bnlearn files sum to 1 within 1e-7 only, and the tree counts rows that variable
  // elimination prunes as barren.
  std::mt19937_64 rng(11);
  expect_same_as_elimination(*net, *jt, {}, 1e-6, path.stem().string());
  expect_same_as_elimination(*net, *jt, random_evidence(*net, rng, 3), 1e-6,
                             path.stem().string() + " with evidence");
}

TEST(BnJunctionTree, ReferencePosteriorsOfTheSharedNetworks) {
  const fs::path dir(COPLAN_SOURCE_DIR "/../shared/data/bif");
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".bif") continue;
    fs::path reference = entry.path();
    reference.replace_extension(".reference.json");
    if (!fs::exists(reference)) continue;
    auto net = read_bif_file(entry.path().string());
    ASSERT_TRUE(net.ok()) << net.error().describe();
    auto jt = JunctionTree::compile(*net);
    ASSERT_TRUE(jt.ok()) << jt.error().describe();
    nlohmann::json ref = nlohmann::json::parse(std::ifstream(reference));
    ASSERT_TRUE(jt->calibrate({}).ok());
    for (auto& [node, want] : ref["marginals"].items()) {
      const NodeId id = *net->node_id(node);
      const auto got = jt->posterior(id);
      for (auto& [value, p] : want.items())
        EXPECT_NEAR(got[static_cast<std::size_t>(*net->value_index(id, value))], p.get<double>(),
                    1e-6)
            << entry.path().stem() << " " << node << " = " << value;
    }
    for (const auto& q : ref["queries"]) {
      std::vector<std::pair<std::string, std::string>> pairs;
      for (auto& [k, v] : q["evidence"].items()) pairs.emplace_back(k, v.get<std::string>());
      auto ev = make_evidence(*net, pairs);
      ASSERT_TRUE(ev.ok());
      auto pe = jt->calibrate(*ev);
      ASSERT_TRUE(pe.ok()) << pe.error().describe();
      EXPECT_NEAR(*pe / q["p_evidence"].get<double>(), 1.0, 1e-6);
      const NodeId id = *net->node_id(q["target"].get<std::string>());
      const auto got = jt->posterior(id);
      for (auto& [value, p] : q["posterior"].items())
        EXPECT_NEAR(got[static_cast<std::size_t>(*net->value_index(id, value))], p.get<double>(),
                    1e-6);
    }
    ++checked;
  }
  EXPECT_GE(checked, 1);
}

TEST(BnJunctionTree, LargerBifNetworksWhenGiven) {
  const char* dir = std::getenv("COPLAN_BIF_DIR");
  if (!dir || !fs::is_directory(dir))
    GTEST_SKIP() << "set COPLAN_BIF_DIR to a folder of .bif files";
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".bif") continue;
    SCOPED_TRACE(entry.path().string());
    check_bif_file(entry.path());
  }
}

}  // namespace
}  // namespace coplan::bn::junction_tree_test
