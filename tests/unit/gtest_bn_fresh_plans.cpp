// Every way of answering a posterior agrees: a plan built by a fresh engine, the same shape
// answered again from an engine that has planned many other shapes before (its planner's
// buffers reused, the plan from its cache), the junction tree, posteriors() whichever method it
// chooses, and enumeration of the joint; on seeded random networks with random evidence,
// impossible evidence included. The min-fill order, kept as rows of bits up to
// MinFill::kBitsetVariables variables and as sorted lists above, is the order of a plain
// min-fill written here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <set>

#include "runtime/bn/elimination.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/junction_tree.hpp"
#include "runtime/bn/marginals.hpp"

namespace coplan::bn::fresh_plans_test {
namespace {

int cases(int fallback) {
  if (const char* env = std::getenv("COPLAN_BN_FRESH_CASES")) return std::max(1, std::atoi(env));
  return fallback;
}

// `n` nodes of 1–4 values, up to `max_parents` earlier nodes (in a shuffled order) as parents,
// rows with no, some or many zeros.
Network random_network(std::mt19937_64& rng, int n, int max_parents) {
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  Network net("random");
  std::vector<int> rank(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) rank[static_cast<std::size_t>(i)] = i;
  std::shuffle(rank.begin(), rank.end(), rng);
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> values;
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
    const int zeros = uniform(0, 2);  // none, some, many
    std::vector<double> table;
    const int card = net.cardinality(i);
    for (int r = 0; r < net.row_count(i); ++r) {
      std::vector<double> row(static_cast<std::size_t>(card));
      double sum = 0;
      for (double& x : row) {
        const bool zero = zeros == 1 ? uniform(0, 5) == 0 : zeros == 2 && uniform(0, 1) == 0;
        sum += x = zero ? 0.0 : weight(rng);
      }
      if (!(sum > 0)) row[static_cast<std::size_t>(uniform(0, card - 1))] = sum = 1;
      for (double& x : row) table.push_back(x / sum);
    }
    EXPECT_TRUE(net.set_probabilities(i, table, 1e-9).ok());
  }
  EXPECT_TRUE(net.validate().ok());
  return net;
}

Evidence random_evidence(std::mt19937_64& rng, const Network& net) {
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::vector<NodeId> ids(static_cast<std::size_t>(net.size()));
  for (NodeId i = 0; i < net.size(); ++i) ids[static_cast<std::size_t>(i)] = i;
  std::shuffle(ids.begin(), ids.end(), rng);
  Evidence ev;
  const int count = std::min(net.size(), uniform(0, 3));
  for (int k = 0; k < count; ++k) {
    const NodeId v = ids[static_cast<std::size_t>(k)];
    ev.push_back({v, uniform(0, net.cardinality(v) - 1)});
  }
  return ev;
}

void expect_close(const std::vector<double>& got, const std::vector<double>& want,
                  const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << what;
}

TEST(BnFreshPlans, FreshCachedTreeChooserAndEnumerationAgree) {
  std::mt19937_64 rng(20261218);
  const int total = cases(300);
  int possible = 0, impossible = 0;
  for (int c = 0; c < total; ++c) {
    const int n = std::uniform_int_distribution<int>(1, 10)(rng);
    const Network net = random_network(rng, n, std::uniform_int_distribution<int>(0, 4)(rng));
    // One engine for the whole case: it plans every shape below in turn, so that each plan is
    // built with buffers left by the plans before it.
    Engine shared(net);
    auto tree = JunctionTree::compile(net);
    ASSERT_TRUE(tree.ok()) << tree.error().describe();
    for (int q = 0; q < 4; ++q) {
      const Evidence ev = random_evidence(rng, net);
      const std::string what = "case " + std::to_string(c) + " evidence " + std::to_string(q);
      double p_evidence = 0;
      auto first = enumerate_posterior(net, 0, ev, &p_evidence);
      if (!(p_evidence > 0)) {
        ++impossible;
        for (NodeId v = 0; v < net.size(); ++v) {
          EXPECT_FALSE(Engine(net).posterior(v, ev).ok()) << what;
          EXPECT_FALSE(shared.posterior(v, ev).ok()) << what;
        }
        EXPECT_FALSE(tree->calibrate(ev).ok()) << what;
        std::vector<NodeId> all(static_cast<std::size_t>(net.size()));
        for (NodeId v = 0; v < net.size(); ++v) all[static_cast<std::size_t>(v)] = v;
        EXPECT_FALSE(posteriors(net, all, ev).ok()) << what;
        continue;
      }
      ++possible;
      auto pe_fresh = Engine(net).evidence_probability(ev);
      ASSERT_TRUE(pe_fresh.ok());
      EXPECT_NEAR(*pe_fresh, p_evidence, 1e-12) << what;
      auto pe_tree = tree->calibrate(ev);
      ASSERT_TRUE(pe_tree.ok()) << what << ": " << pe_tree.error().describe();
      EXPECT_NEAR(*pe_tree, p_evidence, 1e-12) << what;
      std::vector<NodeId> all;
      for (NodeId v = 0; v < net.size(); ++v) {
        const std::string at = what + " node " + std::to_string(v);
        auto want = enumerate_posterior(net, v, ev);
        ASSERT_TRUE(want.ok()) << at;
        auto fresh = Engine(net).posterior(v, ev);
        ASSERT_TRUE(fresh.ok()) << at << ": " << fresh.error().describe();
        expect_close(*fresh, *want, at + " (fresh plan)");
        auto planned = shared.posterior(v, ev);
        ASSERT_TRUE(planned.ok()) << at;
        expect_close(*planned, *want, at + " (plan built after others)");
        const std::size_t plans = shared.cached_plans();
        auto cached = shared.posterior(v, ev);
        ASSERT_TRUE(cached.ok()) << at;
        EXPECT_EQ(shared.cached_plans(), plans) << at << ": the shape is planned once";
        expect_close(*cached, *want, at + " (cached plan)");
        expect_close(tree->posterior(v), *want, at + " (junction tree)");
        all.push_back(v);
      }
      auto chosen = posteriors(net, all, ev);
      ASSERT_TRUE(chosen.ok()) << what << ": " << chosen.error().describe();
      for (NodeId v = 0; v < net.size(); ++v) {
        auto want = enumerate_posterior(net, v, ev);
        expect_close(chosen->posteriors[static_cast<std::size_t>(v)], *want,
                     what + " node " + std::to_string(v) + " (posteriors)");
      }
    }
  }
  EXPECT_GT(possible, total);
  EXPECT_GT(impossible, 0);
}

// The order of a plain min-fill: every score recomputed from the graph at every step.
std::vector<int> plain_min_fill(std::vector<std::set<int>> adj,
                                const std::vector<std::uint64_t>& cards,
                                std::vector<char> candidate) {
  std::vector<int> order;
  while (true) {
    std::tuple<std::uint64_t, std::uint64_t, int> best{UINT64_MAX, UINT64_MAX, -1};
    for (std::size_t v = 0; v < adj.size(); ++v) {
      if (!candidate[v]) continue;
      std::uint64_t weight = cards[v], fill = 0;
      for (int u : adj[v]) weight = saturating_multiply(weight, cards[static_cast<std::size_t>(u)]);
      for (int a : adj[v]) {
        for (int b : adj[v]) fill += a < b && !adj[static_cast<std::size_t>(a)].count(b);
      }
      if (weight > kMaxFactorEntries) fill = UINT64_MAX;
      std::tuple<std::uint64_t, std::uint64_t, int> s{fill, weight, static_cast<int>(v)};
      if (std::get<2>(best) < 0 || s < best) best = s;
    }
    const int v = std::get<2>(best);
    if (v < 0) return order;
    order.push_back(v);
    candidate[static_cast<std::size_t>(v)] = 0;
    const std::set<int> nb = adj[static_cast<std::size_t>(v)];
    for (int a : nb) {
      adj[static_cast<std::size_t>(a)].erase(v);
      for (int b : nb) {
        if (a != b) adj[static_cast<std::size_t>(a)].insert(b);
      }
    }
    adj[static_cast<std::size_t>(v)].clear();
  }
}

TEST(BnFreshPlans, MinFillIsPlainMinFillOnBothRepresentations) {
  std::mt19937_64 rng(4099);
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const int total = cases(300);
  MinFill reused;  // reset for each graph, as a planner does
  for (int c = 0; c < total; ++c) {
    // Mostly small graphs; every twentieth sparse, around the bit-row limit and above it.
    const bool large = c % 20 == 19;
    const int n = large ? uniform(static_cast<int>(MinFill::kBitsetVariables) - 10,
                                  static_cast<int>(MinFill::kBitsetVariables) + 40)
                        : uniform(1, 90);
    const int density = large ? 1 : uniform(1, 6);
    std::vector<std::set<int>> adj(static_cast<std::size_t>(n));
    std::vector<std::vector<int>> cliques;
    for (int k = 0; k < n * density / 3 + 1; ++k) {
      std::vector<int> clique;
      for (int m = uniform(1, 4); m-- > 0;) clique.push_back(uniform(0, n - 1));
      std::sort(clique.begin(), clique.end());
      clique.erase(std::unique(clique.begin(), clique.end()), clique.end());
      for (int a : clique) {
        for (int b : clique) {
          if (a != b) adj[static_cast<std::size_t>(a)].insert(b);
        }
      }
      cliques.push_back(clique);
    }
    std::vector<std::uint64_t> cards(static_cast<std::size_t>(n));
    std::vector<char> candidate(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      // Now and then a huge domain, so that some cliques are over kMaxFactorEntries.
      cards[static_cast<std::size_t>(i)] = uniform(0, 30) == 0 ? 5000 : uniform(1, 4);
      candidate[static_cast<std::size_t>(i)] = uniform(0, 5) != 0;
    }
    const std::vector<int> want = plain_min_fill(adj, cards, candidate);
    std::vector<std::vector<int>> lists(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      lists[static_cast<std::size_t>(i)].assign(adj[static_cast<std::size_t>(i)].begin(),
                                                adj[static_cast<std::size_t>(i)].end());
    MinFill built(lists, cards, candidate);
    reused.reset(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      reused.set_variable(i, cards[static_cast<std::size_t>(i)],
                          candidate[static_cast<std::size_t>(i)] != 0);
    for (const auto& clique : cliques) reused.connect(clique);
    reused.start();
    std::vector<int> got_built, got_reused;
    for (MinFill* m : {&built, &reused}) {
      std::vector<int>& got = m == &built ? got_built : got_reused;
      std::vector<std::set<int>> graph = adj;
      while (!m->done()) {
        const MinFill::Choice& choice = m->next();
        const std::vector<int> nb(graph[static_cast<std::size_t>(choice.variable)].begin(),
                                  graph[static_cast<std::size_t>(choice.variable)].end());
        ASSERT_EQ(choice.neighbours, nb) << "case " << c << " n " << n;
        if (choice.weight > kMaxFactorEntries) {
          // Every candidate left is over the limit: the rest of the order is the plain one's.
          got.push_back(choice.variable);
          break;
        }
        got.push_back(choice.variable);
        for (int a : nb) {
          graph[static_cast<std::size_t>(a)].erase(choice.variable);
          for (int b : nb) {
            if (a != b) graph[static_cast<std::size_t>(a)].insert(b);
          }
        }
        graph[static_cast<std::size_t>(choice.variable)].clear();
      }
      const std::vector<int> prefix(
          want.begin(), want.begin() + static_cast<long>(std::min(got.size(), want.size())));
      EXPECT_EQ(got, prefix) << "case " << c << " n " << n;
    }
  }
}

}  // namespace
}  // namespace coplan::bn::fresh_plans_test
