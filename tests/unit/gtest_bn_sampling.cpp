// Forward sampling (runtime/bn/sampling.hpp) and table rules (runtime/bn/table_rules.hpp):
// the sampler's frequencies converge to the network's joint given the evidence on seeded random
// networks, it never draws a value of probability zero, a seed gives the same samples, and the
// CSV it writes learns back to its own tallies; table rules give their rows, and bad rule files
// (written and randomly mutated) are errors at a line and column inside the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/learning.hpp"
#include "runtime/bn/sampling.hpp"
#include "runtime/bn/table_rules.hpp"

namespace bn_sampling_test {

using namespace coplan::bn;

// A random network: n nodes of 2-3 values, each with up to 2 earlier nodes as parents, random
// tables with some zeros.
Network random_network(std::mt19937_64& rng, int nodes) {
  Network net("r");
  std::uniform_int_distribution<int> card(2, 3);
  for (int i = 0; i < nodes; ++i) {
    std::vector<std::string> values;
    const int c = card(rng);
    for (int v = 0; v < c; ++v) values.push_back("v" + std::to_string(v));
    EXPECT_TRUE(net.add_node("N" + std::to_string(i), values).ok());
    std::vector<NodeId> parents;
    for (int p = 0; p < i && parents.size() < 2; ++p) {
      if (rng() % 3 == 0) parents.push_back(p);
    }
    EXPECT_TRUE(net.set_parents(i, parents).ok());
  }
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < nodes; ++i) {
    const int c = net.cardinality(i);
    std::vector<double> table;
    for (int r = 0; r < net.row_count(i); ++r) {
      std::vector<double> row(static_cast<std::size_t>(c));
      double sum = 0;
      for (double& x : row) {
        x = rng() % 5 == 0 ? 0 : u(rng);
        sum += x;
      }
      if (sum == 0) row[0] = sum = 1;
      for (double& x : row) table.push_back(x / sum);
    }
    EXPECT_TRUE(net.set_probabilities(i, table, 1e-9).ok());
  }
  EXPECT_TRUE(net.validate().ok());
  return net;
}

// Over many seeded random networks and random evidence (roots, inner nodes and leaves), the
// frequency of every joint configuration of the other nodes is within 5 standard deviations of
// its probability given the evidence, and configurations of probability zero are never drawn.
TEST(BnSampling, FrequenciesConvergeToTheJointGivenTheEvidence) {
  // COPLAN_SAMPLING_CASES=N runs N networks instead of 200 (by hand, for long campaigns).
  const char* env = std::getenv("COPLAN_SAMPLING_CASES");
  const int cases = env ? std::atoi(env) : 200, samples = 3000;
  std::mt19937_64 rng(20261217);
  int with_evidence = 0, below_evidence = 0;
  for (int c = 0; c < cases; ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    Network net = random_network(rng, 2 + static_cast<int>(rng() % 4));
    Engine engine(net);
    Evidence given;
    const int observed = static_cast<int>(rng() % 3);
    for (int k = 0; k < observed; ++k) {
      const NodeId n = static_cast<NodeId>(rng() % static_cast<std::uint64_t>(net.size()));
      bool seen = false;
      for (const Observation& o : given) seen = seen || o.node == n;
      if (!seen)
        given.push_back(
            {n, static_cast<int>(rng() % static_cast<std::uint64_t>(net.cardinality(n)))});
    }
    auto p_given = engine.evidence_probability(given);
    ASSERT_TRUE(p_given.ok());
    auto sampler = Sampler::create(net, given, 1000 + static_cast<std::uint64_t>(c));
    if (*p_given <= 0) {
      EXPECT_FALSE(sampler.ok());
      continue;
    }
    ASSERT_TRUE(sampler.ok()) << sampler.error().describe();
    with_evidence += !given.empty();
    for (const Observation& o : given) below_evidence += !net.node(o.node).parents.empty();
    std::vector<NodeId> kept;
    for (NodeId n = 0; n < net.size(); ++n) {
      bool observed_node = false;
      for (const Observation& o : given) observed_node = observed_node || o.node == n;
      if (!observed_node) kept.push_back(n);
    }
    if (kept.empty()) continue;
    auto joint = engine.joint(kept, given);
    ASSERT_TRUE(joint.ok());
    double total = 0;
    for (double x : *joint) total += x;
    std::vector<long> count(joint->size(), 0);
    std::vector<int> values;
    for (int s = 0; s < samples; ++s) {
      ASSERT_TRUE((*sampler)->draw(values).ok());
      for (const Observation& o : given)
        ASSERT_EQ(values[static_cast<std::size_t>(o.node)], o.value);
      std::size_t cell = 0;
      for (NodeId n : kept)
        cell = cell * static_cast<std::size_t>(net.cardinality(n)) +
               static_cast<std::size_t>(values[static_cast<std::size_t>(n)]);
      ++count[cell];
    }
    for (std::size_t cell = 0; cell < count.size(); ++cell) {
      const double p = (*joint)[cell] / total;
      if (p <= 0) {
        EXPECT_EQ(count[cell], 0) << "cell " << cell << " has probability zero";
        continue;
      }
      const double sd = std::sqrt(samples * p * (1 - p));
      EXPECT_LE(std::fabs(static_cast<double>(count[cell]) - samples * p), 5 * sd + 1)
          << "cell " << cell << ": " << count[cell] << " of " << samples << ", p = " << p;
    }
  }
  EXPECT_GT(with_evidence, cases / 3);
  EXPECT_GT(below_evidence, cases / 6);  // evidence on nodes with parents, drawn by posterior
}

Network sprinkler() {
  Network net("sprinkler");
  auto rain = net.add_node("Rain", {"yes", "no"});
  auto sprinkler = net.add_node("Sprinkler", {"on", "off"});
  auto grass = net.add_node("Grass", {"wet", "dry"});
  EXPECT_TRUE(net.set_parents(*grass, std::vector<NodeId>{*rain, *sprinkler}).ok());
  EXPECT_TRUE(net.set_probabilities(*rain, {0.2, 0.8}).ok());
  EXPECT_TRUE(net.set_probabilities(*sprinkler, {0.4, 0.6}).ok());
  EXPECT_TRUE(net.set_probabilities(*grass, {0.99, 0.01, 0.8, 0.2, 0.9, 0.1, 0, 1}).ok());
  EXPECT_TRUE(net.validate().ok());
  return net;
}

TEST(BnSampling, TheSameSeedGivesTheSameSamples) {
  Network net = sprinkler();
  auto a = sample_csv(net, 500, 7), b = sample_csv(net, 500, 7), c = sample_csv(net, 500, 8);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(*a, *b);
  EXPECT_NE(*a, *c);
  EXPECT_EQ(a->substr(0, a->find('\n')), "Rain,Sprinkler,Grass");
}

// The CSV reads back: learning from it gives exactly its tallies, counted here by hand.
TEST(BnSampling, TheCsvLearnsBackToItsTallies) {
  Network net = sprinkler();
  auto csv = sample_csv(net, 2000, 3, *parse_evidence(net, "Grass=wet"));
  ASSERT_TRUE(csv.ok()) << csv.error().describe();
  std::map<std::string, double> tally;
  std::istringstream in(*csv);
  std::string line;
  std::getline(in, line);
  long rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    ++tally[line];
    EXPECT_EQ(line.substr(line.rfind(',') + 1), "wet");
    EXPECT_NE(line, "no,off,wet");  // probability zero
  }
  EXPECT_EQ(rows, 2000);
  Network learned = net;
  auto report = learn_from_csv(learned, *csv, {});
  ASSERT_TRUE(report.ok()) << report.error().describe();
  const Node& grass = learned.node(2);
  const std::vector<std::string> r = {"yes", "no"}, s = {"on", "off"};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(
          grass.table[static_cast<std::size_t>((i * 2 + j) * 2)],
          tally[r[static_cast<std::size_t>(i)] + "," + s[static_cast<std::size_t>(j)] + ",wet"]);
      EXPECT_EQ(grass.table[static_cast<std::size_t>((i * 2 + j) * 2 + 1)], 0);
    }
  }
}

TEST(BnSampling, ImpossibleEvidenceAndBadCountsAreErrors) {
  Network net = sprinkler();
  auto impossible = sample_csv(net, 10, 1, *parse_evidence(net, "Rain=no,Sprinkler=off,Grass=wet"));
  ASSERT_FALSE(impossible.ok());
  EXPECT_NE(impossible.error().message.find("probability zero"), std::string::npos);
  EXPECT_FALSE(sample_csv(net, -1, 1).ok());
  EXPECT_FALSE(sample_csv(net, kMaxSamples + 1, 1).ok());
  auto none = sample_csv(net, 0, 1);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(*none, "Rain,Sprinkler,Grass\n");
}

TEST(BnSampling, NamesThatCannotBeCsvFieldsAreRefused) {
  for (const std::string& bad : {std::string("a,b"), std::string(" a"), std::string("a\n")}) {
    Network net("n");
    auto a = net.add_node("A", {"x", bad});
    ASSERT_TRUE(a.ok());
    ASSERT_TRUE(net.set_probabilities(*a, {0.5, 0.5}).ok());
    ASSERT_TRUE(net.validate().ok());
    auto csv = sample_csv(net, 3, 1);
    ASSERT_FALSE(csv.ok());
    EXPECT_NE(csv.error().message.find("cannot be a CSV field"), std::string::npos);
  }
}

TEST(BnSampling, DrawIndexNeverPicksAZeroEntry) {
  const std::vector<double> d = {0.25, 0.75 - 1e-12, 0};
  EXPECT_EQ(draw_index(d, 0.0), 0);
  EXPECT_EQ(draw_index(d, 0.3), 1);
  EXPECT_EQ(draw_index(d, 1 - 1e-16), 1);  // beyond the rounded sum: the last positive entry
  EXPECT_EQ(draw_index(std::vector<double>{0, 0, 1}, 0), 2);
}

// --- table rules ------------------------------------------------------------------------------

Network human() {
  Network net("Human");
  auto part = net.add_node("ObjectId", {"CF", "LL"});
  auto place = net.add_node("ObjectPosition", {"workspace", "table"});
  auto action = net.add_node("Action", {"Act", "Support", "Other"});
  EXPECT_TRUE(net.set_parents(*action, std::vector<NodeId>{*part, *place}).ok());
  EXPECT_TRUE(net.set_probabilities(*part, {0.5, 0.5}).ok());
  EXPECT_TRUE(net.set_probabilities(*place, {0.5, 0.5}).ok());
  EXPECT_TRUE(net.set_counts(*action, std::vector<double>(12, 1.0)).ok());
  EXPECT_TRUE(net.validate().ok());
  return net;
}

Status apply_rules(Network& net, const std::string& text) {
  auto rules = parse_table_rules(text, "p.rules");
  if (!rules) return rules.error();
  return apply_table_rules(net, *rules, "p.rules");
}

TEST(BnTableRules, TheFirstMatchingRuleGivesARowAndTheRestIsShared) {
  Network net = human();
  ASSERT_TRUE(
      apply_rules(net,
                  "# comment\n"
                  "Human.Action given ObjectId = CF, ObjectPosition = table: Support 0.9  # x\n"
                  "\n"
                  "Human.Action given ObjectPosition = table: Support 0.7, Act 0.3\n"
                  "Other.Action: uniform\n"
                  "Human.Action: Act 0.6\n")
          .ok());
  const Node& a = net.node(2);
  EXPECT_EQ(a.kind, TableKind::probabilities);
  const std::vector<double> want = {0.6,  0.2, 0.2,   // CF, workspace
                                    0.05, 0.9, 0.05,  // CF, table
                                    0.6,  0.2, 0.2,   // LL, workspace
                                    0.3,  0.7, 0};    // LL, table
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(a.table[i], want[i], 1e-12) << i;
  EXPECT_EQ(net.node(0).table, (std::vector<double>{0.5, 0.5}));  // no rules: kept
}

struct BadRules {
  std::string text;
  int line, column;
  std::string message;
};

TEST(BnTableRules, BadRulesAreErrorsAtTheirLineAndColumn) {
  const std::vector<BadRules> cases = {
      {"Human.Action given ObjectId = XX: Act 1\n", 1, 20, "'XX' is not a value of 'ObjectId'"},
      {"Human.Action given Effect = Got: Act 1\n", 1, 20, "'Effect' is not a parent"},
      {"Human.Action: Act 0.5, Act 0.2\n", 1, 24, "listed twice"},
      {"Human.Action: Act 1.5\n", 1, 19, "from 0 to 1"},
      {"Human.Action: Act 0.8, Support 0.3\n", 1, 1, "more than 1"},
      {"Human.Action: Act 0.5, Support 0.3, Other 0.1\n", 1, 1, "not 1"},
      {"\nHuman.Action given ObjectId = CF: Act 1\n", 2, 1, "no rule gives the row"},
      {"Human.Action: uniform\nHuman.Action given ObjectId = CF: Act 1\n", 2, 1, "never used"},
      {"Human.Actoin: uniform\n", 1, 7, "has no node 'Actoin'"},
      {"Robot.Action: uniform\n", 0, 0, "no rule is for network 'Human'"},
      {"Human.Action given ObjectId CF: Act 1\n", 1, 29, "expected '='"},
      {"Human.Action Act 1\n", 1, 14, "expected 'given' or ':'"},
      {"Action: Act 1\n", 1, 1, "NETWORK.NODE"},
      {"Human.Action: Act\n", 1, 18, "probability of value 'Act'"},
      {"Human.Action: Act 0.5 Support 0.5\n", 1, 23, "expected ',' or the end"},
      {"Human.Action given ObjectId = CF, ObjectId = LL: Act 1\nHuman.Action: uniform\n", 1, 35,
       "given twice"},
  };
  for (const BadRules& c : cases) {
    SCOPED_TRACE(c.text);
    Network net = human();
    const Network before = net;
    Status s = apply_rules(net, c.text);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().file, "p.rules");
    EXPECT_EQ(s.error().line, c.line);
    EXPECT_EQ(s.error().column, c.column);
    EXPECT_NE(s.error().message.find(c.message), std::string::npos) << s.error().message;
    EXPECT_EQ(net.node(2).table, before.node(2).table);  // unchanged
  }
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Mutations of the stool's person file (deleted, duplicated, swapped and replaced tokens and
// lines) applied to a network of the stool's shape: every result is an error whose line and
// column lie inside the text, or tables whose rows are distributions.
TEST(BnTableRules, MutatedRuleFilesGiveLocatedErrorsOrDistributions) {
  const std::string original = read(COPLAN_SOURCE_DIR "/domains/stool/data/person.rules");
  ASSERT_FALSE(original.empty());
  const std::vector<std::string> junk = {
      "Human.Action", "given",   "=",  ",",      ":",  "0.5", "1e400", "-1",          "nan", "#",
      "Act",          "uniform", "CF", "Effect", "..", "\t",  "\n",    "Robot.Action"};
  std::mt19937_64 rng(4242);
  int errors = 0, applied = 0;
  for (int c = 0; c < 300; ++c) {
    std::string text = original;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % (text.size() + 1);
      const std::size_t len = rng() % 12;
      switch (rng() % 4) {
        case 0:
          text.erase(at, len);
          break;
        case 1:
          text.insert(at, junk[rng() % junk.size()]);
          break;
        case 2:
          text.insert(at, text.substr(at, len));
          break;
        default:
          text.replace(at, std::min(len, text.size() - at), junk[rng() % junk.size()]);
      }
    }
    int lines = 1;
    for (char ch : text) lines += ch == '\n';
    for (const bool is_human : {true, false}) {
      // The stool's two networks, with one more value for Action than the domain has.
      Network net(is_human ? "Human" : "Robot");
      std::vector<NodeId> parents = {*net.add_node("ObjectId", {"CF", "LL", "RL", "TO"})};
      if (is_human) parents.push_back(*net.add_node("ObjectPosition", {"workspace", "table"}));
      parents.push_back(*net.add_node(
          "Effect", is_human ? std::vector<std::string>{"Got", "Mounted"}
                             : std::vector<std::string>{"Got", "Passed", "HandedOver", "Held"}));
      auto action = net.add_node(
          "Action",
          is_human ? std::vector<std::string>{"Act", "Support", "Wait"}
                   : std::vector<std::string>{"GrabLeft", "GrabRight", "GrabCenter", "PassLeft",
                                              "PassRight", "HoldSide", "HoldCenter", "Extra"});
      ASSERT_TRUE(net.set_parents(*action, parents).ok());
      for (NodeId p : parents) {
        const int card = net.cardinality(p);
        ASSERT_TRUE(net.set_probabilities(
                           p, std::vector<double>(static_cast<std::size_t>(card), 1.0 / card))
                        .ok());
      }
      const int card = net.cardinality(*action);
      ASSERT_TRUE(
          net.set_counts(*action, std::vector<double>(
                                      static_cast<std::size_t>(net.row_count(*action) * card), 1.0))
              .ok());
      ASSERT_TRUE(net.validate().ok());
      if (c == 0) {
        Network plain = net;
        ASSERT_TRUE(apply_rules(plain, original).ok()) << "the file as shipped";
      }
      Status s = apply_rules(net, text);
      if (!s.ok()) {
        ++errors;
        if (s.error().line == 0) {
          EXPECT_NE(s.error().message.find("no rule is for network"), std::string::npos);
        } else {
          EXPECT_GE(s.error().line, 1);
          EXPECT_LE(s.error().line, lines) << s.error().describe();
          EXPECT_GE(s.error().column, 1) << s.error().describe();
        }
        continue;
      }
      ++applied;
      const Node& a = net.node(*action);
      for (int r = 0; r < net.row_count(*action); ++r) {
        double sum = 0;
        for (int v = 0; v < card; ++v) {
          const double p = a.table[static_cast<std::size_t>(r * card + v)];
          EXPECT_GE(p, 0);
          sum += p;
        }
        EXPECT_NEAR(sum, 1, 1e-9);
      }
    }
  }
  EXPECT_GT(errors, 50);
  EXPECT_GT(applied, 20);
}

}  // namespace bn_sampling_test
