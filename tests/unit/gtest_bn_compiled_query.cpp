// Precompiled queries agree with brute-force enumeration, whether the query and evidence nodes
// are closed under parents (their joint is a product of tables) or not (variable elimination).
#include <gtest/gtest.h>

#include <random>

#include "runtime/bn/compiled_query.hpp"
#include "runtime/bn/inference.hpp"

namespace coplan::bn {
namespace {

// A random DAG over `n` nodes (parents only among lower ids), 2-3 values each, random tables;
// every third node's table is given as counts, some rows all zero (uniform).
Network random_network(int n, std::mt19937& rng) {
  Network net("random");
  std::uniform_int_distribution<int> card(2, 3);
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> values;
    for (int v = card(rng); v-- > 0;) values.push_back("v" + std::to_string(values.size()));
    EXPECT_TRUE(net.add_node("N" + std::to_string(i), values).ok());
  }
  std::bernoulli_distribution edge(0.4);
  std::uniform_real_distribution<double> weight(0.05, 1.0);
  for (int i = 0; i < n; ++i) {
    std::vector<NodeId> parents;
    for (int p = 0; p < i; ++p) {
      if (edge(rng) && parents.size() < 3) parents.push_back(p);
    }
    EXPECT_TRUE(net.set_parents(i, parents).ok());
    const int k = net.cardinality(i);
    std::vector<double> table;
    for (int r = 0; r < net.row_count(i); ++r) {
      std::vector<double> row;
      double sum = 0;
      for (int v = 0; v < k; ++v) sum += row.emplace_back(weight(rng));
      const bool zero_row = i % 3 == 0 && r % 4 == 1;
      for (double x : row) table.push_back(i % 3 == 0 ? (zero_row ? 0.0 : x * 10) : x / sum);
    }
    auto s = i % 3 == 0 ? net.set_counts(i, table) : net.set_probabilities(i, table);
    EXPECT_TRUE(s.ok()) << s.error().describe();
  }
  EXPECT_TRUE(net.validate().ok());
  return net;
}

bool closed_under_parents(const Network& net, const std::vector<NodeId>& nodes) {
  for (NodeId v : nodes) {
    for (NodeId p : net.node(v).parents) {
      if (std::find(nodes.begin(), nodes.end(), p) == nodes.end()) return false;
    }
  }
  return true;
}

void expect_matches_enumeration(const Network& net, NodeId query,
                                const std::vector<NodeId>& evidence_nodes) {
  auto cq = CompiledQuery::compile(net, query, evidence_nodes);
  ASSERT_TRUE(cq.ok()) << cq.error().describe();
  std::vector<int> values(evidence_nodes.size(), 0);
  for (;;) {
    Evidence ev;
    for (std::size_t i = 0; i < evidence_nodes.size(); ++i)
      ev.push_back({evidence_nodes[i], values[i]});
    double p_evidence = 0;
    auto expected = enumerate_posterior(net, query, ev, &p_evidence);
    EXPECT_NEAR(cq->evidence_probability(values), p_evidence, 1e-12);
    if (expected.ok() && p_evidence > 0) {
      auto got = cq->posterior(values);
      for (std::size_t k = 0; k < got.size(); ++k) EXPECT_NEAR(got[k], (*expected)[k], 1e-12);
    }
    std::size_t i = values.size();
    while (i-- > 0) {
      if (++values[i] < net.cardinality(evidence_nodes[i])) break;
      values[i] = 0;
    }
    if (i == static_cast<std::size_t>(-1)) break;
  }
}

TEST(BnCompiledQuery, MatchesEnumerationForClosedAndOpenShapes) {
  std::mt19937 rng(7);
  int closed = 0, open = 0;
  for (int trial = 0; trial < 40; ++trial) {
    Network net = random_network(6, rng);
    std::uniform_int_distribution<int> node(0, net.size() - 1);
    const NodeId query = node(rng);
    // Half the trials observe exactly the query's ancestors-closed parent set, half a random set.
    std::vector<NodeId> evidence;
    if (trial % 2 == 0) {
      evidence = net.node(query).parents;
    } else {
      for (NodeId v = 0; v < net.size(); ++v) {
        if (v != query && rng() % 2) evidence.push_back(v);
      }
    }
    std::vector<NodeId> kept = evidence;
    kept.push_back(query);
    (closed_under_parents(net, kept) ? closed : open)++;
    SCOPED_TRACE("trial " + std::to_string(trial));
    expect_matches_enumeration(net, query, evidence);
  }
  // Both code paths were exercised.
  EXPECT_GT(closed, 5);
  EXPECT_GT(open, 5);
}

}  // namespace
}  // namespace coplan::bn
