// Learning tables from CSV: counts, priors, log-likelihood, bad rows.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/learning.hpp"

namespace coplan::bn {
namespace {

const std::string kLearnData = COPLAN_SOURCE_DIR "/tests/data/bn/";

Network sprinkler() {
  auto net = read_bif_file(kLearnData + "sprinkler.bif");
  EXPECT_TRUE(net.ok());
  return std::move(*net);
}

TEST(BnLearning, MaximumLikelihoodCountsAndLogLikelihood) {
  Network net = sprinkler();
  auto report = learn_from_csv_file(net, kLearnData + "sprinkler.csv", {});
  ASSERT_TRUE(report.ok()) << report.error().describe();
  EXPECT_EQ(report->rows_used, 6);
  EXPECT_EQ(report->learned.size(), 3u);
  NodeId rain = *net.node_id("Rain");
  EXPECT_EQ(net.node(rain).kind, TableKind::counts);
  EXPECT_EQ(net.node(rain).table, (std::vector<double>{2, 4}));
  EXPECT_DOUBLE_EQ(net.probability(rain, 0, 0), 1.0 / 3.0);
  // Sprinkler | Rain: yes -> off twice; no -> on twice, off twice.
  EXPECT_EQ(net.node(*net.node_id("Sprinkler")).table, (std::vector<double>{0, 2, 2, 2}));
  // Grass rows: (on,yes) none -> uniform; (on,no) wet 2; (off,yes) wet 2; (off,no) dry 2.
  EXPECT_EQ(net.node(*net.node_id("Grass")).table, (std::vector<double>{0, 0, 2, 0, 2, 0, 0, 2}));
  EXPECT_DOUBLE_EQ(net.probability(*net.node_id("Grass"), 0, 0), 0.5);
  const double ll = 2 * std::log(1.0 / 3) + 4 * std::log(2.0 / 3) + 4 * std::log(0.5);
  EXPECT_NEAR(report->log_likelihood, ll, 1e-12);
}

TEST(BnLearning, PriorAddsTheNetworkCounts) {
  Network net = sprinkler();
  ASSERT_TRUE(net.to_counts(*net.node_id("Rain"), 10).ok());
  auto report = learn_from_csv_file(net, kLearnData + "sprinkler.csv", {.use_prior = true});
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(net.node(*net.node_id("Rain")).table, (std::vector<double>{2 + 2, 8 + 4}));
}

TEST(BnLearning, BadRowsAreRejectedWithTheirLineAndNothingChanges) {
  Network net = sprinkler();
  const std::vector<double> before = net.node(0).probs;
  auto report = learn_from_csv_file(net, kLearnData + "sprinkler_bad.csv", {});
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.error().describe(),
            kLearnData + "sprinkler_bad.csv:3:7: 'soggy' is not a value of node 'Grass'");
  EXPECT_EQ(net.node(0).probs, before);
  EXPECT_EQ(net.node(0).kind, TableKind::probabilities);
}

TEST(BnLearning, SkipBadSkipsAndReportsEveryBadRow) {
  Network net = sprinkler();
  auto report = learn_from_csv_file(net, kLearnData + "sprinkler_bad.csv", {.skip_bad = true});
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->rows_used, 3);
  EXPECT_EQ(report->rows_skipped, 2);
  ASSERT_EQ(report->bad_rows.size(), 2u);
  EXPECT_EQ(report->bad_rows[0].line, 3);
  EXPECT_EQ(report->bad_rows[1].line, 5);
  EXPECT_NE(report->bad_rows[1].message.find("expected 3 fields, found 2"), std::string::npos);
  EXPECT_EQ(net.node(0).table, (std::vector<double>{2, 1}));
}

TEST(BnLearning, HeaderProblems) {
  Network net = sprinkler();
  auto unknown = learn_from_csv(net, "Rain,Wind\nyes,no\n", {});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().describe(), "data.csv:1:6: column 'Wind' is not a node of the network");
  EXPECT_FALSE(learn_from_csv(net, "Rain,Rain\nyes,yes\n", {}).ok());
  EXPECT_FALSE(learn_from_csv(net, "", {}).ok());
  // Only Rain is covered with its (empty) parent set; Grass lacks its parents.
  auto partial = learn_from_csv(net, "Grass,Rain\r\nwet,yes\r\n\r\n dry , no\r\n", {});
  ASSERT_TRUE(partial.ok()) << partial.error().describe();
  EXPECT_EQ(partial->learned, (std::vector<NodeId>{0}));
  EXPECT_EQ(partial->rows_used, 2);
  EXPECT_EQ(net.node(2).kind, TableKind::probabilities);
}

}  // namespace
}  // namespace coplan::bn
