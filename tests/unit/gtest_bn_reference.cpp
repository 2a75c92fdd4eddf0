// Import + inference reproduces the reference posteriors shipped with the bnlearn networks.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/inference.hpp"

namespace coplan::bn {
namespace {

namespace fs = std::filesystem;

fs::path reference_dir() {
  return fs::path(COPLAN_SOURCE_DIR "/../shared/data/bif");
}

void expect_distribution(const Network& net, NodeId id, const std::vector<double>& got,
                         const nlohmann::json& want, const std::string& what) {
  ASSERT_EQ(want.size(), got.size()) << what;
  for (auto& [value, p] : want.items()) {
    auto v = net.value_index(id, value);
    ASSERT_TRUE(v.ok()) << what;
    EXPECT_NEAR(got[static_cast<std::size_t>(*v)], p.get<double>(), 1e-6) << what << " = " << value;
  }
}

void check_network(const fs::path& bif, const fs::path& reference) {
  std::vector<std::string> warnings;
  auto net = read_bif_file(bif.string(), &warnings);
  ASSERT_TRUE(net.ok()) << net.error().describe();
  nlohmann::json ref = nlohmann::json::parse(std::ifstream(reference));
  if (ref.value("max_cpt_row_sum_deviation", 0.0) > 1e-9) {
    EXPECT_FALSE(warnings.empty()) << bif;
  }
  Engine engine(*net);
  for (auto& [node, want] : ref["marginals"].items()) {
    NodeId id = *net->node_id(node);
    auto got = engine.posterior(id, {});
    ASSERT_TRUE(got.ok()) << got.error().describe();
    expect_distribution(*net, id, *got, want, bif.stem().string() + " marginal " + node);
  }
  int queries = 0;
  for (const auto& q : ref["queries"]) {
    std::vector<std::pair<std::string, std::string>> pairs;
    for (auto& [k, v] : q["evidence"].items()) pairs.emplace_back(k, v.get<std::string>());
    auto ev = make_evidence(*net, pairs);
    ASSERT_TRUE(ev.ok()) << ev.error().describe();
    NodeId id = *net->node_id(q["target"].get<std::string>());
    auto got = engine.posterior(id, *ev);
    ASSERT_TRUE(got.ok()) << got.error().describe();
    expect_distribution(*net, id, *got, q["posterior"], bif.stem().string() + " query " + q.dump());
    auto pe = engine.evidence_probability(*ev);
    ASSERT_TRUE(pe.ok());
    EXPECT_NEAR(*pe, q["p_evidence"].get<double>(),
                1e-6 * std::max(1.0, q["p_evidence"].get<double>()));
    EXPECT_NEAR(*pe / q["p_evidence"].get<double>(), 1.0, 1e-6);
    ++queries;
  }
  EXPECT_GT(queries, 0) << bif;
}

TEST(BnReference, ImportAndInferenceReproduceReferencePosteriors) {
  if (!fs::is_directory(reference_dir())) GTEST_SKIP() << reference_dir() << " is absent";
  int networks = 0;
  for (const auto& entry : fs::directory_iterator(reference_dir())) {
    if (entry.path().extension() != ".bif") continue;
    fs::path reference = entry.path();
    reference.replace_extension(".reference.json");
    if (!fs::exists(reference)) continue;
    SCOPED_TRACE(entry.path().string());
    check_network(entry.path(), reference);
    ++networks;
  }
  EXPECT_GE(networks, 1);
}

TEST(BnReference, BifRoundTripKeepsEveryProbability) {
  if (!fs::is_directory(reference_dir())) GTEST_SKIP() << reference_dir() << " is absent";
  for (const auto& entry : fs::directory_iterator(reference_dir())) {
    if (entry.path().extension() != ".bif") continue;
    auto net = read_bif_file(entry.path().string());
    ASSERT_TRUE(net.ok()) << net.error().describe();
    auto again = read_bif(write_bif(*net), "roundtrip.bif");
    ASSERT_TRUE(again.ok()) << again.error().describe();
    ASSERT_EQ(again->size(), net->size());
    for (NodeId id = 0; id < net->size(); ++id) {
      EXPECT_EQ(again->node(id).parents, net->node(id).parents);
      EXPECT_EQ(again->node(id).probs, net->node(id).probs) << net->node(id).name;
    }
  }
}

}  // namespace
}  // namespace coplan::bn
