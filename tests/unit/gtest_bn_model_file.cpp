// Model files: save/load round trip, atomic writes (modes, failures, a writer killed at random
// moments), rejection of corrupt or mismatched files, whole networks from model files.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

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

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

mode_t mode_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) out.push_back(name);
  }
  return out;
}

TEST_F(BnModelFile, ASavedModelHasTheUsualModeAndAReplacedOneKeepsItsOwn) {
  const mode_t old_mask = ::umask(022);
  Network net = human_affordance_model();
  ASSERT_TRUE(save_model(net, path("human.json")).ok());
  EXPECT_EQ(mode_of(path("human.json")), 0644u);  // not mkstemp's 0600
  ASSERT_EQ(::chmod(path("human.json").c_str(), 0660), 0);
  ASSERT_TRUE(save_model(net, path("human.json")).ok());
  EXPECT_EQ(mode_of(path("human.json")), 0660u);
  ::umask(old_mask);
}

TEST_F(BnModelFile, AModelBehindASymbolicLinkIsSavedIntoItsTarget) {
  fs::create_directories(dir / "shared");
  Network net = human_affordance_model();
  ASSERT_TRUE(save_model(net, path("shared/human.json")).ok());
  fs::create_symlink("shared/human.json", dir / "human.json");
  NodeId action = *net.node_id("Action");
  auto given =
      make_evidence(net, {{"ObjectId", "LL"}, {"ObjectPosition", "Table"}, {"Effect", "Got"}});
  ASSERT_TRUE(feedback(net, action, *given, 0, 1.0).ok());
  ASSERT_TRUE(save_model(net, path("human.json")).ok());
  EXPECT_TRUE(fs::is_symlink(dir / "human.json"));
  EXPECT_EQ(slurp(path("shared/human.json")), model_to_json(net));
}

TEST_F(BnModelFile, AFailedSaveNamesThePathAndLeavesNoTemporary) {
  Network net = human_affordance_model();
  fs::create_directories(dir / "robot.json");  // a directory where the file should go
  Status s = save_model(net, path("robot.json"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().describe().find(path("robot.json")), std::string::npos)
      << s.error().describe();
  s = save_model(net, path("missing/robot.json"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().describe().find("No such file or directory"), std::string::npos)
      << s.error().describe();
  EXPECT_TRUE(temporaries(dir).empty());
}

// A process saving a model in a loop is killed (SIGKILL) at seeded random moments. Each time, the
// model file must be one of the complete versions it was writing -- never a part, never missing
// -- and after the next successful save no temporary is left (the killed writer's stale one is
// removed, docs/runtime.md "Files").
TEST_F(BnModelFile, AWriterKilledAtAnyMomentLeavesTheOldOrTheNewModel) {
  std::vector<std::string> versions;
  std::vector<Network> nets;
  Network net = human_affordance_model();
  NodeId action = *net.node_id("Action");
  for (int v = 0; v < 4; ++v) {
    auto given = make_evidence(
        net, {{"ObjectId", v % 2 ? "LL" : "CF"}, {"ObjectPosition", "Table"}, {"Effect", "Got"}});
    ASSERT_TRUE(feedback(net, action, *given, v % 2, 1.0 + v).ok());
    nets.push_back(net);
    versions.push_back(model_to_json(net));
  }
  const std::string target = path("human.json");
  ASSERT_TRUE(save_model(nets[0], target).ok());
  std::mt19937 rng(1217);
  int killed_mid_write = 0;
  for (int round = 0; round < 50; ++round) {
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      for (std::size_t i = 1;; ++i) (void)save_model(nets[i % nets.size()], target);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 20000));
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    const std::string text = slurp(target);
    EXPECT_NE(std::find(versions.begin(), versions.end(), text), versions.end())
        << "round " << round << ": a partial or unknown model (" << text.size() << " bytes)";
    Network check = human_affordance_model();
    EXPECT_TRUE(load_model(check, target).ok()) << "round " << round;
    killed_mid_write += !temporaries(dir).empty();
    ASSERT_TRUE(save_model(nets[0], target).ok());
    EXPECT_TRUE(temporaries(dir).empty()) << "round " << round;
  }
  // Most kills land while a temporary exists, so the clean-up was exercised.
  EXPECT_GT(killed_mid_write, 0);
}

TEST_F(BnModelFile, AWholeNetworkIsReadFromAModelFile) {
  Network net = robot_affordance_model();
  ASSERT_TRUE(save_model(net, path("robot.json")).ok());
  auto read = load_network_from_model(path("robot.json"));
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(model_to_json(*read), model_to_json(net));
  write("bad.json", "{\"format\": \"coplan-bn-model\", \"version\": 1, \"network\": \"x\"");
  auto bad = load_network_from_model(path("bad.json"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().describe().find(path("bad.json") + ": not valid JSON"), std::string::npos)
      << bad.error().describe();
}

// Seeded corruptions of a model file (truncations, replaced, inserted and removed bytes): loading
// either succeeds with a valid network or fails with an error naming the file and leaves the
// network as it was; reading a whole network from the text never crashes either.
TEST_F(BnModelFile, RandomlyCorruptedFilesAreLoadedWhollyOrNotAtAll) {
  const Network original = robot_affordance_model();
  const std::string good = model_to_json(original);
  const std::string junk = "{}[],:\"0123456789.-eE ntrufalse\n\xff";
  std::mt19937 rng(99);
  int rejected = 0;
  for (int round = 0; round < 400; ++round) {
    std::string text = good;
    for (int e = 0, n = 1 + static_cast<int>(rng() % 3); e < n; ++e) {
      const std::size_t at = rng() % (text.size() + 1);
      switch (rng() % 4) {
        case 0:
          text.resize(at);
          break;
        case 1:
          if (at < text.size()) text[at] = junk[rng() % junk.size()];
          break;
        case 2:
          text.insert(at, 1, junk[rng() % junk.size()]);
          break;
        default:
          if (at < text.size()) text.erase(at, 1 + rng() % 8);
      }
    }
    Network net = original;
    Status s = overlay_model(net, text, "robot.json");
    if (!s) {
      ++rejected;
      EXPECT_EQ(s.error().describe().rfind("robot.json: ", 0), 0u) << s.error().describe();
      for (NodeId id = 0; id < net.size(); ++id)
        EXPECT_EQ(net.node(id).table, original.node(id).table);
    } else {
      EXPECT_TRUE(net.validated());
    }
    auto whole = network_from_model(text, "robot.json");
    if (whole) {
      EXPECT_TRUE(whole->validated());
    }
  }
  EXPECT_GT(rejected, 200);
}

}  // namespace
}  // namespace coplan::bn
