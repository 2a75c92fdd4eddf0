// UAI model and evidence files: BIF → UAI → BIF keeps every table exactly (the networks of
// tests/data/bn, the shared reference networks, seeded random networks); bad input is an error
// at file:line:col; mutated texts give a located error or a network on which queries succeed;
// with $COPLAN_UAI_DIR, the MAR solutions of UAI competition problems are reproduced.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/junction_tree.hpp"
#include "runtime/bn/uai.hpp"

namespace coplan::bn::uai_test {
namespace {

namespace fs = std::filesystem;

// Same structure and exactly the same numbers, node by node (names are not part of UAI).
void expect_same_tables(const Network& a, const Network& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (NodeId n = 0; n < a.size(); ++n) {
    EXPECT_EQ(a.cardinality(n), b.cardinality(n)) << what << " node " << n;
    EXPECT_EQ(a.node(n).parents, b.node(n).parents) << what << " node " << n;
    EXPECT_EQ(a.node(n).probs, b.node(n).probs) << what << " node " << n;
  }
}

void expect_round_trip(const Network& net, const std::string& what) {
  const std::string uai = write_uai(net);
  auto from_uai = read_uai(uai, what + ".uai");
  ASSERT_TRUE(from_uai.ok()) << what << ": " << from_uai.error().describe();
  expect_same_tables(net, *from_uai, what + " (UAI)");
  auto bif_again = read_bif(write_bif(*from_uai), what + ".bif");
  ASSERT_TRUE(bif_again.ok()) << what << ": " << bif_again.error().describe();
  expect_same_tables(net, *bif_again, what + " (BIF → UAI → BIF)");
  EXPECT_EQ(write_uai(*bif_again), uai) << what;
}

TEST(BnUai, BifToUaiToBifKeepsTheDataNetworks) {
  int checked = 0;
  for (const fs::path& dir : {fs::path(COPLAN_SOURCE_DIR "/tests/data/bn"),
                             fs::path(COPLAN_SOURCE_DIR "/../shared/data/bif")}) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().extension() != ".bif") continue;
      auto net = read_bif_file(entry.path().string());
      if (!net) continue;  // the files that show a BIF error
      expect_round_trip(*net, entry.path().stem().string());
      ++checked;
    }
  }
  EXPECT_GE(checked, 1);
}

Network random_network(std::mt19937_64& rng) {
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  Network net("random");
  const int n = uniform(1, 9);
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> values;
    for (int v = uniform(1, 4); v-- > 0;) values.push_back("v" + std::to_string(values.size()));
    EXPECT_TRUE(net.add_node("N" + std::to_string(i), values).ok());
  }
  std::uniform_real_distribution<double> weight(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    std::vector<NodeId> parents;
    for (int j = 0; j < i; ++j) {
      if (uniform(0, 2) == 0 && parents.size() < 3) parents.push_back(j);
    }
    std::shuffle(parents.begin(), parents.end(), rng);
    EXPECT_TRUE(net.set_parents(i, parents).ok());
    std::vector<double> table;
    for (int r = 0; r < net.row_count(i); ++r) {
      std::vector<double> row(static_cast<std::size_t>(net.cardinality(i)));
      double sum = 0;
      for (double& x : row) sum += x = uniform(0, 6) == 0 ? 0.0 : weight(rng);
      if (!(sum > 0)) row[0] = sum = 1;
      for (double& x : row) table.push_back(x / sum);
    }
    EXPECT_TRUE(net.set_probabilities(i, table, 1e-9).ok());
  }
  EXPECT_TRUE(net.validate().ok());
  return net;
}

TEST(BnUai, RandomNetworksRoundTripExactly) {
  std::mt19937_64 rng(2014);
  for (int k = 0; k < 200; ++k)
    expect_round_trip(random_network(rng), "random " + std::to_string(k));
}

struct BadCase {
  const char* text;
  const char* error;
};

TEST(BnUai, BadModelsAreLocatedErrors) {
  const BadCase cases[] = {
      {"", "bad.uai:1:1: expected 'BAYES' (the UAI model type), found end of file"},
      {"MARKOV\n1\n2\n1\n1 0\n2\n0.5 0.5\n",
       "bad.uai:1:1: MARKOV models (undirected factors) are not Bayesian networks; coplan reads "
       "BAYES models"},
      {"BAYES\n0\n", "bad.uai:1:1: the model declares no variables; a network needs at least one"},
      {"BAYES\n99999999999999999999 2\n",
       "bad.uai:2:1: the number of variables 99999999999999999999 is over the limit of"},
      {"BAYES\n1\nx\n", "bad.uai:3:1: expected the cardinality of variable 0, found 'x'"},
      {"BAYES\n1\n0\n", "bad.uai:3:1: variable 0 has cardinality 0; give it at least one value"},
      {"BAYES\n1\n16777217\n",
       "bad.uai:3:1: the cardinality of variable 0 16777217 is over the limit of 16777216 (2^24)"},
      {"BAYES\n2\n2 2\n1\n1 0\n",
       "bad.uai:4:1: a BAYES model has one function per variable: 2 variables, 1 functions"},
      {"BAYES\n1\n2\n1\n1 3\n",
       "bad.uai:5:3: function 0 names variable 3; the model has variables 0 to 0"},
      {"BAYES\n2\n2 2\n2\n2 0 0\n", "bad.uai:5:5: function 0 lists variable 0 twice"},
      {"BAYES\n2\n2 2\n2\n1 0\n1 0\n",
       "bad.uai:6:1: functions 0 and 1 are both the CPT of variable 0 (the last variable of a "
       "scope "
       "is the child)"},
      {"BAYES\n1\n2\n1\n0\n", "bad.uai:5:1: function 0 has an empty scope"},
      {"BAYES\n1\n2\n1\n1 0\n3\n0.5 0.5 0\n",
       "bad.uai:6:1: function 0 (the CPT of X0) has 3 entries, expected 2"},
      {"BAYES\n1\n2\n1\n1 0\n2\n0.5\n", "bad.uai:8:1: function 0 ends after 1 of its 2 entries"},
      {"BAYES\n1\n2\n1\n1 0\n2\n0.5 abc\n", "bad.uai:7:5: 'abc' is not a number"},
      {"BAYES\n1\n2\n1\n1 0\n2\n1.5 -0.5\n", "bad.uai:7:1: probability 1.5 is not in [0, 1]"},
      {"BAYES\n1\n2\n1\n1 0\n2\n0.5 0.4\n", "bad.uai:7:1: row 0 of function 0 sums to 0.9, not 1"},
      {"BAYES\n1\n2\n1\n1 0\n2\n0.5 0.5\n7\n", "bad.uai:8:1: unexpected '7' after the last table"},
      {"BAYES\n2\n2 2\n2\n2 1 0\n2 0 1\n4\n1 0 0 1\n4\n1 0 0 1\n",
       "bad.uai:5:1: the graph has a cycle through node"},
  };
  for (const BadCase& c : cases) {
    auto net = read_uai(c.text, "bad.uai");
    ASSERT_FALSE(net.ok()) << c.text;
    EXPECT_EQ(net.error().describe().rfind(c.error, 0), 0u)
        << "got:  " << net.error().describe() << "\nwant: " << c.error;
  }
}

TEST(BnUai, RowsOffByLessThanTheToleranceAreKeptWithAWarning) {
  std::vector<std::string> warnings;
  auto net = read_uai("BAYES\n1\n2\n1\n1 0\n2\n0.5 0.499999\n", "w.uai", &warnings);
  ASSERT_TRUE(net.ok()) << net.error().describe();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "w.uai:7:1: row 0 of function 0 sums to 0.9999990000000001; values kept as written");
  EXPECT_EQ(net->node(0).probs, (std::vector<double>{0.5, 0.499999}));
}

TEST(BnUai, EvidenceFilesInBothForms) {
  auto net = read_uai("BAYES 2 2 3 2 1 0 2 0 1 2 0.5 0.5 6 0.2 0.3 0.5 1 0 0", "a.uai");
  ASSERT_TRUE(net.ok()) << net.error().describe();
  EXPECT_EQ(net->node(1).name, "X1");
  EXPECT_EQ(net->node(1).values, (std::vector<std::string>{"0", "1", "2"}));
  for (const char* text : {"2 0 1 1 2", "1\n2 0 1 1 2\n"}) {
    auto ev = read_uai_evidence(*net, text, "e.evid");
    ASSERT_TRUE(ev.ok()) << ev.error().describe();
    ASSERT_EQ(ev->size(), 2u);
    EXPECT_EQ((*ev)[1].node, 1);
    EXPECT_EQ((*ev)[1].value, 2);
    auto again = read_uai_evidence(*net, write_uai_evidence(*ev), "again.evid");
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->size(), 2u);
  }
  EXPECT_FALSE(read_uai_evidence(*net, "", "empty.evid").ok());
  EXPECT_TRUE(read_uai_evidence(*net, "0\n", "none.evid")->empty());
  const BadCase bad[] = {
      {"3 0 1", "e.evid:1:1: the evidence names 3 variables but holds 2 numbers after the count"},
      {"1 5 0", "e.evid:1:3: evidence names variable 5; the model has variables 0 to 1"},
      {"1 0 5", "e.evid:1:5: variable 0 has no value 5 (its values: 0 to 1)"},
      {"2 0 1 0 0", "e.evid:1:7: variable 0 is observed twice, as 1 (line 1) and as 0"},
      {"1 x 0", "e.evid:1:3: expected a variable index, found 'x'"},
  };
  for (const BadCase& c : bad) {
    auto ev = read_uai_evidence(*net, c.text, "e.evid");
    ASSERT_FALSE(ev.ok()) << c.text;
    EXPECT_EQ(ev.error().describe().rfind(c.error, 0), 0u)
        << "got:  " << ev.error().describe() << "\nwant: " << c.error;
  }
}

// Deletes, duplicates or replaces a few words.
std::string mutate(const std::string& text, std::mt19937_64& rng) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string w; in >> w;) words.push_back(w);
  static const char* replacements[] = {"0",           "1",        "2",         "-1",    "0.5",
                                       "1e400",       "nan",      "x",         "BAYES", "MARKOV",
                                       "99999999999", "16777217", "4294967296"};
  const int edits = std::uniform_int_distribution<int>(1, 3)(rng);
  for (int e = 0; e < edits && !words.empty(); ++e) {
    const std::size_t at = rng() % words.size();
    switch (rng() % 3) {
      case 0:
        words.erase(words.begin() + static_cast<long>(at));
        break;
      case 1:
        words.insert(words.begin() + static_cast<long>(at), words[at]);
        break;
      default:
        words[at] = replacements[rng() % std::size(replacements)];
    }
  }
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) out += words[i] + (i % 7 == 6 ? "\n" : " ");
  return out;
}

TEST(BnUai, MutatedModelsGiveALocatedErrorOrAWorkingNetwork) {
  std::mt19937_64 rng(99);
  int errors = 0;
  for (int k = 0; k < 400; ++k) {
    const std::string text = mutate(write_uai(random_network(rng)), rng);
    auto net = read_uai(text, "mutated.uai");
    if (!net) {
      ++errors;
      const Error& e = net.error();
      EXPECT_EQ(e.file, "mutated.uai");
      const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
      EXPECT_GE(e.line, 1) << text;
      EXPECT_LE(e.line, lines) << text;
      EXPECT_GE(e.column, 1) << text;
      continue;
    }
    Engine engine(*net);
    for (NodeId n = 0; n < net->size(); ++n) EXPECT_TRUE(engine.posterior(n, {}).ok()) << text;
  }
  EXPECT_GT(errors, 200);
}

// MAR solution: "MAR", the number of variables, then per variable its cardinality and marginal.
std::vector<std::vector<double>> read_mar(const fs::path& path) {
  std::ifstream in(path);
  std::string word;
  std::vector<std::vector<double>> out;
  while (in >> word && word != "MAR") {
  }
  std::size_t n = 0;
  in >> n;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t card = 0;
    in >> card;
    std::vector<double> p(card);
    for (double& x : p) in >> x;
    out.push_back(p);
  }
  return out;
}

TEST(BnUai, CompetitionMarginalsWhenGiven) {
  const char* dir = std::getenv("COPLAN_UAI_DIR");
  if (!dir || !fs::is_directory(dir))
    GTEST_SKIP() << "set COPLAN_UAI_DIR to a folder of NAME.uai, NAME.uai.evid, NAME.uai.MAR";
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".uai") continue;
    const fs::path mar = entry.path().string() + ".MAR";
    if (!fs::exists(mar)) continue;
    auto net = read_uai_file(entry.path().string());
    ASSERT_TRUE(net.ok()) << net.error().describe();
    Evidence ev;
    if (fs::exists(entry.path().string() + ".evid")) {
      auto read = read_uai_evidence_file(*net, entry.path().string() + ".evid");
      ASSERT_TRUE(read.ok()) << read.error().describe();
      ev = *read;
    }
    const auto want = read_mar(mar);
    ASSERT_EQ(want.size(), static_cast<std::size_t>(net->size())) << mar;
    Engine engine(*net);
    for (NodeId n = 0; n < net->size(); ++n) {
      auto got = engine.posterior(n, ev);
      ASSERT_TRUE(got.ok()) << got.error().describe();
      for (std::size_t v = 0; v < got->size(); ++v)
        EXPECT_NEAR((*got)[v], want[static_cast<std::size_t>(n)][v], 1e-5) << mar << " X" << n;
    }
    ++checked;
  }
  EXPECT_GE(checked, 1);
}

}  // namespace
}  // namespace coplan::bn::uai_test
