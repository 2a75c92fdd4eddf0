// Building and validating networks: every error names what is wrong.
#include <gtest/gtest.h>

#include "runtime/bn/inference.hpp"

namespace coplan::bn {
namespace {

Network two_nodes() {
  Network net("two");
  NodeId a = *net.add_node("A", {"x", "y"});
  NodeId b = *net.add_node("B", {"p", "q", "r"});
  EXPECT_TRUE(net.set_parents(b, std::vector<NodeId>{a}).ok());
  return net;
}

TEST(BnNetwork, RowOrderHasTheLastParentFastest) {
  Network net("order");
  NodeId a = *net.add_node("A", {"a0", "a1"});
  NodeId b = *net.add_node("B", {"b0", "b1", "b2"});
  NodeId c = *net.add_node("C", {"c0", "c1"});
  ASSERT_TRUE(net.set_parents(c, std::vector<NodeId>{a, b}).ok());
  EXPECT_EQ(net.row_count(c), 6);
  std::vector<int> assignment = {1, 2, 0};
  EXPECT_EQ(net.row_of(c, assignment), 1 * 3 + 2);
}

TEST(BnNetwork, RejectsDuplicateNamesAndEmptyDomains) {
  Network net;
  ASSERT_TRUE(net.add_node("A", {"x"}).ok());
  EXPECT_FALSE(net.add_node("A", {"x"}).ok());
  EXPECT_FALSE(net.add_node("B", {}).ok());
  auto dup = net.add_node("C", {"x", "x"});
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(dup.error().node, "C");
}

TEST(BnNetwork, TableOfTheWrongSizeIsRejected) {
  Network net = two_nodes();
  auto s = net.set_probabilities(1, {0.2, 0.8});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("expected 6"), std::string::npos) << s.error().message;
}

TEST(BnNetwork, RowsMustSumToOne) {
  Network net = two_nodes();
  auto s = net.set_probabilities(1, {0.2, 0.3, 0.5, 0.2, 0.3, 0.4});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().node, "B");
  EXPECT_EQ(s.error().row, 1);
  EXPECT_TRUE(net.set_probabilities(1, {0.2, 0.3, 0.5, 0.2, 0.3, 0.5 + 1e-12}).ok());
  std::vector<std::string> warnings;
  EXPECT_TRUE(
      net.set_probabilities(1, {0.2, 0.3, 0.5, 0.2, 0.3, 0.5 - 1e-7}, 1e-5, &warnings).ok());
  EXPECT_EQ(warnings.size(), 1u);
}

TEST(BnNetwork, NegativeCountsAreRejectedAndZeroRowsAreUniform) {
  Network net = two_nodes();
  auto s = net.set_counts(1, {1, 2, 3, 0, -1, 0});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().row, 1);
  ASSERT_TRUE(net.set_counts(1, {1, 2, 1, 0, 0, 0}).ok());
  EXPECT_DOUBLE_EQ(net.probability(1, 0, 1), 0.5);
  EXPECT_DOUBLE_EQ(net.probability(1, 1, 2), 1.0 / 3.0);
}

TEST(BnNetwork, ValidationFindsMissingTablesAndCycles) {
  Network net = two_nodes();
  ASSERT_TRUE(net.set_counts(0, {1, 1}).ok());
  auto missing = net.validate();
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().node, "B");
  ASSERT_TRUE(net.set_counts(1, {1, 1, 1, 1, 1, 1}).ok());
  EXPECT_TRUE(net.validate().ok());
  ASSERT_TRUE(net.set_parents(0, std::vector<std::string>{"B"}).ok());
  ASSERT_TRUE(net.set_counts(0, {1, 1, 1, 1, 1, 1}).ok());
  auto cycle = net.validate();
  ASSERT_FALSE(cycle.ok());
  EXPECT_NE(cycle.error().message.find("cycle"), std::string::npos);
  EXPECT_FALSE(net.validated());
  EXPECT_FALSE(net.set_parents(0, std::vector<std::string>{"Nope"}).ok());
  EXPECT_FALSE(net.set_parents(0, std::vector<NodeId>{0}).ok());
}

TEST(BnNetwork, EvidenceMustNameKnownNodesAndValues) {
  Network net = two_nodes();
  ASSERT_TRUE(net.set_counts(0, {1, 3}).ok());
  ASSERT_TRUE(net.set_counts(1, {1, 1, 2, 1, 1, 1}).ok());
  ASSERT_TRUE(net.validate().ok());
  auto unknown = parse_evidence(net, "Z=x");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("'Z'"), std::string::npos);
  auto bad_value = parse_evidence(net, "A=w");
  ASSERT_FALSE(bad_value.ok());
  EXPECT_NE(bad_value.error().message.find("'w'"), std::string::npos);
  EXPECT_FALSE(parse_evidence(net, "A").ok());
  EXPECT_FALSE(parse_evidence(net, "A=x, A=y").ok());
  auto ok = parse_evidence(net, " A = y , B=r");
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->size(), 2u);
  Engine engine(net);
  EXPECT_FALSE(engine.posterior(0, {{5, 0}}).ok());
  EXPECT_FALSE(engine.posterior(0, {{1, 7}}).ok());
  EXPECT_FALSE(engine.posterior(9, {}).ok());
}

TEST(BnInferenceBasics, ImpossibleEvidenceIsAnErrorAndObservedQueryIsAPointMass) {
  Network net = two_nodes();
  ASSERT_TRUE(net.set_probabilities(0, {1.0, 0.0}).ok());
  ASSERT_TRUE(net.set_probabilities(1, {0.5, 0.5, 0.0, 0.1, 0.1, 0.8}).ok());
  ASSERT_TRUE(net.validate().ok());
  Engine engine(net);
  auto impossible = engine.posterior(0, {{1, 2}});
  ASSERT_FALSE(impossible.ok());
  EXPECT_NE(impossible.error().message.find("probability zero"), std::string::npos);
  auto point = engine.posterior(1, {{1, 1}});
  ASSERT_TRUE(point.ok());
  EXPECT_EQ(*point, (std::vector<double>{0, 1, 0}));
  EXPECT_NEAR(*engine.evidence_probability({{1, 1}}), 0.5, 1e-15);
}

TEST(BnInferenceBasics, PlansAreCachedPerQueryShape) {
  Network net = two_nodes();
  ASSERT_TRUE(net.set_counts(0, {1, 3}).ok());
  ASSERT_TRUE(net.set_counts(1, {1, 1, 2, 1, 1, 1}).ok());
  ASSERT_TRUE(net.validate().ok());
  Engine engine(net);
  ASSERT_TRUE(engine.posterior(0, {{1, 0}}).ok());
  ASSERT_TRUE(engine.posterior(0, {{1, 2}}).ok());
  EXPECT_EQ(engine.cached_plans(), 1u);
  ASSERT_TRUE(engine.posterior(1, {}).ok());
  EXPECT_EQ(engine.cached_plans(), 2u);
  // P(A=x | B=r) = (1/4 * 1/2) / (1/4 * 1/2 + 3/4 * 1/3)
  EXPECT_NEAR((*engine.posterior(0, {{1, 2}}))[0], 0.125 / (0.125 + 0.25), 1e-15);
}

}  // namespace
}  // namespace coplan::bn
