// Model files: save/load round trip, atomic writes, rejection of corrupt or mismatched files.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "runtime/bn/learning.hpp"
#include "runtime/bn/model_file.hpp"
#include "runtime/bn/paper_models.hpp"

namespace coplan::bn {
namespace {

namespace fs = std::filesystem;

struct BnModelFile : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("coplan_bn_model_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
  }
};

TEST_F(BnModelFile, SavedTablesOverlayAFreshNetwork) {
  Network learned = robot_affordance_model();
  NodeId action = *learned.node_id("Action");
  auto given = make_evidence(learned, {{"ObjectId", "TO"}, {"Effect", "Held"}});
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(feedback(learned, action, *given, 0, 1.0, 0.9).ok());
  ASSERT_TRUE(save_model(learned, path("robot.json")).ok());
  Network fresh = robot_affordance_model();
  ASSERT_TRUE(load_model(fresh, path("robot.json")).ok());
  for (NodeId id = 0; id < fresh.size(); ++id)
    EXPECT_EQ(fresh.node(id).table, learned.node(id).table);
  EXPECT_TRUE(fresh.validated());
  // Only the target file remains: the temporary was renamed into place.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST_F(BnModelFile, OverwritingKeepsAValidFile) {
  Network net = human_affordance_model();
  ASSERT_TRUE(save_model(net, path("m.json")).ok());
  ASSERT_TRUE(save_model(net, path("m.json")).ok());
  Network other = human_affordance_model();
  EXPECT_TRUE(load_model(other, path("m.json")).ok());
  EXPECT_FALSE(save_model(net, path("no/such/dir/m.json")).ok());
}

TEST_F(BnModelFile, CorruptAndMismatchedFilesAreRejectedAndChangeNothing) {
  Network net = human_affordance_model();
  const std::string good = model_to_json(net);
  const std::vector<double> before = net.node(3).table;
  auto reject = [&](const std::string& text, const std::string& expected) {
    write("bad.json", text);
    Network target = human_affordance_model();
    Status s = load_model(target, path("bad.json"));
    ASSERT_FALSE(s.ok()) << "accepted: " << expected;
    EXPECT_NE(s.error().describe().find(expected), std::string::npos) << s.error().describe();
    EXPECT_EQ(target.node(3).table, before);
  };
  reject(good.substr(0, good.size() / 2), "not valid JSON");
  reject("[1, 2]", "not a model file");
  auto edit = [&](auto fn) {
    nlohmann::json doc = nlohmann::json::parse(good);
    fn(doc);
    return doc.dump();
  };
  reject(edit([](auto& d) { d["version"] = 7; }), "unsupported model file version");
  reject(edit([](auto& d) { d["network"] = "robot"; }), "for network \"robot\"");
  reject(edit([](auto& d) { d["nodes"][0]["name"] = "Gripper"; }),
         "node 'Gripper' is not in the network");
  reject(edit([](auto& d) {
           d["nodes"][1]["values"] = {"Workspace", "Shelf"};
         }),
         "different values");
  reject(edit([](auto& d) { d["nodes"][3]["parents"] = {"ObjectId"}; }), "different parents");
  reject(edit([](auto& d) { d["nodes"][3]["counts"].erase(0); }), "has 15 rows, expected 16");
  reject(edit([](auto& d) { d["nodes"][3]["counts"][2][1] = -1; }), "row 2");
  reject(edit([](auto& d) {
           d["nodes"][3]["counts"][4] = {1, 2, 3};
         }),
         "row 4 does not have 2 numbers");
  // A later bad node must not leave earlier nodes overlaid.
  reject(edit([](auto& d) {
           d["nodes"][3]["counts"][0] = {100, 1};
           d["nodes"][2]["values"] = {"x", "y"};
         }),
         "different values");
}

TEST_F(BnModelFile, ProbabilityTablesAreStoredAsProbabilities) {
  Network net("p");
  NodeId a = *net.add_node("A", {"x", "y"});
  ASSERT_TRUE(net.set_probabilities(a, {0.1, 0.9}).ok());
  ASSERT_TRUE(net.validate().ok());
  nlohmann::json doc = nlohmann::json::parse(model_to_json(net));
  EXPECT_EQ(doc["format"], "coplan-bn-model");
  EXPECT_EQ(doc["nodes"][0]["probabilities"], nlohmann::json::parse("[[0.1, 0.9]]"));
  EXPECT_FALSE(doc["nodes"][0].contains("counts"));
}

}  // namespace
}  // namespace coplan::bn
