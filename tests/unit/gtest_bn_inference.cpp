// Variable elimination against brute-force enumeration, on seeded random networks.
#include <gtest/gtest.h>

#include <random>

#include "runtime/bn/inference.hpp"

namespace coplan::bn {
namespace {

// A random DAG over `n` nodes (edges only from lower to higher index, in a shuffled naming order),
// domains of 2-4 values, random CPT rows (some rows given as counts).
Network random_network(std::mt19937& rng, int n) {
  Network net("random");
  std::uniform_int_distribution<int> card(2, 4);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<int> names(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) names[static_cast<std::size_t>(i)] = i;
  std::shuffle(names.begin(), names.end(), rng);
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> values;
    for (int v = card(rng); v > 0; --v) values.push_back("v" + std::to_string(v));
    EXPECT_TRUE(
        net.add_node("N" + std::to_string(names[static_cast<std::size_t>(i)]), values).ok());
  }
  for (NodeId i = 0; i < n; ++i) {
    std::vector<NodeId> parents;
    for (NodeId j = 0; j < i; ++j) {
      if (unit(rng) < 0.35 && parents.size() < 3) parents.push_back(j);
    }
    std::shuffle(parents.begin(), parents.end(), rng);
    EXPECT_TRUE(net.set_parents(i, parents).ok());
    const int rows = net.row_count(i), c = net.cardinality(i);
    std::vector<double> table(static_cast<std::size_t>(rows * c));
    for (double& x : table) x = unit(rng) < 0.1 ? 0.0 : unit(rng);
    if (i % 2 == 0) {
      EXPECT_TRUE(net.set_counts(i, table).ok());
      continue;
    }
    for (int r = 0; r < rows; ++r) {
      double sum = 0;
      for (int v = 0; v < c; ++v) sum += table[static_cast<std::size_t>(r * c + v)];
      if (sum == 0) table[static_cast<std::size_t>(r * c)] = sum = 1;
      for (int v = 0; v < c; ++v) table[static_cast<std::size_t>(r * c + v)] /= sum;
    }
    EXPECT_TRUE(net.set_probabilities(i, table).ok());
  }
  EXPECT_TRUE(net.validate().ok());
  return net;
}

Evidence random_evidence(std::mt19937& rng, const Network& net, int count) {
  Evidence ev;
  std::vector<NodeId> ids(static_cast<std::size_t>(net.size()));
  for (NodeId i = 0; i < net.size(); ++i) ids[static_cast<std::size_t>(i)] = i;
  std::shuffle(ids.begin(), ids.end(), rng);
  for (int k = 0; k < count && k < net.size(); ++k) {
    NodeId n = ids[static_cast<std::size_t>(k)];
    ev.push_back({n, std::uniform_int_distribution<int>(0, net.cardinality(n) - 1)(rng)});
  }
  return ev;
}

TEST(BnInference, MatchesEnumerationOnRandomNetworks) {
  std::mt19937 rng(20240611);
  int compared = 0, impossible = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Network net = random_network(rng, 3 + trial % 7);
    Engine engine(net);
    for (int q = 0; q < 6; ++q) {
      Evidence ev = random_evidence(rng, net, std::uniform_int_distribution<int>(0, 3)(rng));
      NodeId query = std::uniform_int_distribution<int>(0, net.size() - 1)(rng);
      double p_brute = 0;
      auto brute = enumerate_posterior(net, query, ev, &p_brute);
      auto fast = engine.posterior(query, ev);
      auto p_fast = engine.evidence_probability(ev);
      ASSERT_TRUE(p_fast.ok());
      EXPECT_NEAR(*p_fast, p_brute, 1e-12);
      ASSERT_EQ(brute.ok(), fast.ok()) << "trial " << trial;
      if (!brute.ok()) {
        ++impossible;
        continue;
      }
      for (std::size_t v = 0; v < brute->size(); ++v) EXPECT_NEAR((*fast)[v], (*brute)[v], 1e-12);
      ++compared;
    }
  }
  EXPECT_GT(compared, 700);
  (void)impossible;
}

}  // namespace
}  // namespace coplan::bn
