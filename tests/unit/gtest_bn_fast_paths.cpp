// The fast paths of inference give what a plain variable elimination gives: plans without index
// maps that skip the zeros of their tables (Engine), and the choice between a junction tree and
// per-node elimination for several posteriors (posteriors()). The reference here multiplies
// dense tables over the whole network, with no pruning and no skipping, in node order.
// COPLAN_BN_FAST_CASES=N runs N random networks instead of 300.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/loader.hpp"
#include "runtime/bn/marginals.hpp"
#include "runtime/bn/uai.hpp"

namespace coplan::bn::fast_paths_test {
namespace {

// A dense factor: variables (sorted ids) and a row-major table, the last variable fastest.
struct Dense {
  std::vector<NodeId> vars;
  std::vector<double> table;
};

int card_product(const Network& net, const std::vector<NodeId>& vars) {
  int n = 1;
  for (NodeId v : vars) n *= net.cardinality(v);
  return n;
}

// The value of each variable of `vars` at entry e of a table over them.
std::vector<int> digits_of(const Network& net, const std::vector<NodeId>& vars, int e) {
  std::vector<int> d(vars.size());
  for (std::size_t i = vars.size(); i-- > 0;) {
    d[i] = e % net.cardinality(vars[i]);
    e /= net.cardinality(vars[i]);
  }
  return d;
}

// For each variable of `outer`, its stride in a table over `inner` (0 when absent).
std::vector<int> strides_in(const Network& net, const std::vector<NodeId>& outer,
                            const std::vector<NodeId>& inner) {
  std::vector<int> out(outer.size(), 0);
  int stride = 1;
  for (std::size_t i = inner.size(); i-- > 0;) {
    const auto at = std::find(outer.begin(), outer.end(), inner[i]) - outer.begin();
    out[static_cast<std::size_t>(at)] = stride;
    stride *= net.cardinality(inner[i]);
  }
  return out;
}

// Calls visit(e, a, b) for every entry e of a table over `vars`, with the matching entries of
// tables over `a_vars` and `b_vars` (subsets of `vars`).
template <typename Visit>
void for_each_entry(const Network& net, const std::vector<NodeId>& vars,
                    const std::vector<NodeId>& a_vars, const std::vector<NodeId>& b_vars,
                    Visit visit) {
  const std::vector<int> sa = strides_in(net, vars, a_vars), sb = strides_in(net, vars, b_vars);
  std::vector<int> digit(vars.size(), 0);
  const int size = card_product(net, vars);
  int a = 0, b = 0;
  for (int e = 0; e < size; ++e) {
    visit(e, a, b);
    for (std::size_t i = vars.size(); i-- > 0;) {
      if (++digit[i] < net.cardinality(vars[i])) {
        a += sa[i];
        b += sb[i];
        break;
      }
      a -= (digit[i] - 1) * sa[i];
      b -= (digit[i] - 1) * sb[i];
      digit[i] = 0;
    }
  }
}

Dense multiply(const Network& net, const Dense& a, const Dense& b) {
  Dense out;
  std::set_union(a.vars.begin(), a.vars.end(), b.vars.begin(), b.vars.end(),
                 std::back_inserter(out.vars));
  out.table.resize(static_cast<std::size_t>(card_product(net, out.vars)));
  for_each_entry(net, out.vars, a.vars, b.vars, [&](int e, int i, int j) {
    out.table[static_cast<std::size_t>(e)] =
        a.table[static_cast<std::size_t>(i)] * b.table[static_cast<std::size_t>(j)];
  });
  return out;
}

Dense sum_out(const Network& net, const Dense& f, NodeId v) {
  Dense out;
  for (NodeId u : f.vars) {
    if (u != v) out.vars.push_back(u);
  }
  out.table.assign(static_cast<std::size_t>(card_product(net, out.vars)), 0.0);
  for_each_entry(net, f.vars, out.vars, {}, [&](int e, int i, int) {
    out.table[static_cast<std::size_t>(i)] += f.table[static_cast<std::size_t>(e)];
  });
  return out;
}

// Unnormalised P(query, evidence) over the query's values: every CPT as a dense factor, the
// evidence as indicator factors, every other variable summed out in id order.
std::vector<double> plain_joint(const Network& net, NodeId query, const Evidence& evidence) {
  std::vector<Dense> factors;
  for (NodeId n = 0; n < net.size(); ++n) {
    Dense f;
    f.vars = net.node(n).parents;
    f.vars.push_back(n);
    std::sort(f.vars.begin(), f.vars.end());
    f.table.resize(static_cast<std::size_t>(card_product(net, f.vars)));
    std::vector<int> a(static_cast<std::size_t>(net.size()), 0);
    for (int e = 0; e < static_cast<int>(f.table.size()); ++e) {
      const auto d = digits_of(net, f.vars, e);
      for (std::size_t i = 0; i < f.vars.size(); ++i) a[static_cast<std::size_t>(f.vars[i])] = d[i];
      f.table[static_cast<std::size_t>(e)] =
          net.probability(n, net.row_of(n, a), a[static_cast<std::size_t>(n)]);
    }
    factors.push_back(std::move(f));
  }
  for (const Observation& o : evidence) {
    Dense f{{o.node}, std::vector<double>(static_cast<std::size_t>(net.cardinality(o.node)), 0.0)};
    f.table[static_cast<std::size_t>(o.value)] = 1;
    factors.push_back(std::move(f));
  }
  for (NodeId v = 0; v < net.size(); ++v) {
    if (v == query) continue;
    Dense product{{}, {1.0}};
    std::vector<Dense> rest;
    for (Dense& f : factors) {
      if (std::binary_search(f.vars.begin(), f.vars.end(), v))
        product = multiply(net, product, f);
      else
        rest.push_back(std::move(f));
    }
    rest.push_back(sum_out(net, product, v));
    factors = std::move(rest);
  }
  Dense all{{}, {1.0}};
  for (const Dense& f : factors) all = multiply(net, all, f);
  return all.table;
}

// Random networks with many zeros: 1–10 nodes of 1–4 values, up to `max_parents` parents, rows
// that are often deterministic, so that zero skipping is exercised.
Network random_network(std::mt19937_64& rng, int n, int max_parents) {
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  Network net("random");
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> values;
    for (int v = uniform(0, 9) == 0 ? 1 : uniform(2, 4); v-- > 0;)
      values.push_back("v" + std::to_string(values.size()));
    EXPECT_TRUE(net.add_node("N" + std::to_string(i), values).ok());
  }
  std::vector<int> rank(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) rank[static_cast<std::size_t>(i)] = i;
  std::shuffle(rank.begin(), rank.end(), rng);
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
    const int card = net.cardinality(i);
    const int zeros = uniform(0, 2);  // none, some, many
    std::vector<double> table;
    for (int r = 0; r < net.row_count(i); ++r) {
      std::vector<double> row(static_cast<std::size_t>(card));
      double sum = 0;
      for (double& x : row) sum += x = uniform(0, 3) < zeros ? 0.0 : weight(rng);
      if (!(sum > 0)) row[static_cast<std::size_t>(uniform(0, card - 1))] = sum = 1;
      for (double& x : row) table.push_back(x / sum);
    }
    EXPECT_TRUE(net.set_probabilities(i, table, 1e-9).ok());
  }
  EXPECT_TRUE(net.validate().ok());
  return net;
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

int cases() {
  const char* env = std::getenv("COPLAN_BN_FAST_CASES");
  return env ? std::atoi(env) : 300;
}

TEST(BnFastPaths, EliminationAgreesWithPlainEliminationOnRandomNetworks) {
  std::mt19937_64 rng(20261217);
  int impossible = 0, answered = 0;
  for (int k = 0; k < cases(); ++k) {
    const int n = std::uniform_int_distribution<int>(1, 10)(rng);
    const Network net = random_network(rng, n, k % 4 == 0 ? 1 : 4);
    Engine engine(net);
    for (int q = 0; q < 4; ++q) {
      const Evidence ev =
          q == 0 ? Evidence{}
                 : random_evidence(net, rng, std::uniform_int_distribution<int>(1, 4)(rng));
      const std::string what = "case " + std::to_string(k) + ", evidence " + std::to_string(q);
      auto pe = engine.evidence_probability(ev);
      ASSERT_TRUE(pe.ok()) << what << ": " << pe.error().describe();
      const std::vector<double> plain_pe = plain_joint(net, 0, ev);
      double want_pe = 0;
      for (double x : plain_pe) want_pe += x;
      ASSERT_NEAR(*pe, want_pe, 1e-9) << what;
      for (NodeId node = 0; node < net.size(); ++node) {
        auto got = engine.posterior(node, ev);
        if (!(want_pe > 0)) {
          ASSERT_FALSE(got.ok()) << what << ": the evidence is impossible";
          EXPECT_NE(got.error().message.find("probability zero"), std::string::npos);
          ++impossible;
          continue;
        }
        ASSERT_TRUE(got.ok()) << what << ": " << got.error().describe();
        const std::vector<double> want = plain_joint(net, node, ev);
        double total = 0;
        for (double x : want) total += x;
        for (std::size_t v = 0; v < want.size(); ++v)
          ASSERT_NEAR((*got)[v], want[v] / total, 1e-9) << what << ", node " << node;
        ++answered;
      }
    }
  }
  EXPECT_GT(impossible, 0);  // the generator makes impossible evidence too
  EXPECT_GT(answered, 1000);
}

TEST(BnFastPaths, SeveralPosteriorsAgreeWithPlainEliminationWhicheverMethodAnswers) {
  std::mt19937_64 rng(17);
  int by_tree = 0, by_elimination = 0;
  for (int k = 0; k < cases(); ++k) {
    const int n = std::uniform_int_distribution<int>(2, 10)(rng);
    const Network net = random_network(rng, n, k % 3 == 0 ? 2 : 4);
    std::vector<NodeId> nodes;
    for (NodeId i = 0; i < net.size(); ++i) nodes.push_back(i);
    const Evidence ev =
        k % 2 ? Evidence{}
              : random_evidence(net, rng, std::uniform_int_distribution<int>(1, 3)(rng));
    const std::string what = "case " + std::to_string(k);
    auto got = posteriors(net, nodes, ev);
    std::vector<double> any = plain_joint(net, 0, ev);
    double pe = 0;
    for (double x : any) pe += x;
    if (!(pe > 0)) {
      ASSERT_FALSE(got.ok()) << what;
      continue;
    }
    ASSERT_TRUE(got.ok()) << what << ": " << got.error().describe();
    (got->method == MarginalMethod::junction_tree ? by_tree : by_elimination) += 1;
    ASSERT_EQ(got->posteriors.size(), nodes.size());
    for (NodeId node : nodes) {
      const std::vector<double> want = plain_joint(net, node, ev);
      double total = 0;
      for (double x : want) total += x;
      for (std::size_t v = 0; v < want.size(); ++v) {
        ASSERT_NEAR(got->posteriors[static_cast<std::size_t>(node)][v], want[v] / total, 1e-9)
            << what << ", node " << node;
      }
    }
  }
  EXPECT_GT(by_tree + by_elimination, 0);
}

TEST(BnFastPaths, OneNodeIsAnsweredByEliminationAndAnUnknownIdIsAnError) {
  std::mt19937_64 rng(3);
  const Network net = random_network(rng, 5, 2);
  auto one = posteriors(net, {2}, {});
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->method, MarginalMethod::elimination);
  auto bad = posteriors(net, {0, 9}, {});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("node id 9"), std::string::npos);
}

TEST(BnFastPaths, AnUnknownFileTypeListsEveryKnownType) {
  std::vector<std::string> warnings;
  auto net = load_network("network.xyz", "", warnings);
  ASSERT_FALSE(net.ok());
  const std::string& m = net.error().message;
  EXPECT_NE(m.find("unknown network file type '.xyz'"), std::string::npos) << m;
  for (const char* ext : {".bif", ".uai", ".task"}) EXPECT_NE(m.find(ext), std::string::npos) << m;
  auto bare = load_network("network", "", warnings);
  ASSERT_FALSE(bare.ok());
  EXPECT_NE(bare.error().message.find("needs an extension"), std::string::npos);
}

TEST(BnFastPaths, AnEmptyEvidenceFileIsAnErrorAndZeroIsNoEvidence) {
  auto net = read_uai("BAYES\n1\n2\n1\n1 0\n2 0.5 0.5\n", "m.uai");
  ASSERT_TRUE(net.ok());
  for (const char* text : {"", "  \n\n"}) {
    auto ev = read_uai_evidence(*net, text, "e.evid");
    ASSERT_FALSE(ev.ok());
    EXPECT_EQ(ev.error().describe().rfind("e.evid:", 0), 0u) << ev.error().describe();
    EXPECT_NE(ev.error().message.find("write 0"), std::string::npos) << ev.error().message;
  }
  auto none = read_uai_evidence(*net, "0\n", "e.evid");
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace coplan::bn::fast_paths_test
