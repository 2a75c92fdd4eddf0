// `coplan run --models DIR` as a user runs it: the networks a run learns into are the ones its
// plan was made with, for every backend and for plan files, so that `coplan plan --models DIR`
// can use what the run saved; a model file there that cannot be read stops the run before it
// starts and is never overwritten; saved models get the usual file mode and leave no
// temporaries. Also a seeded randomized check over corrupted model files.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <map>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "tests/support/cli_fixture.hpp"

namespace run_models_test {

namespace fs = std::filesystem;
using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;
using coplan::testing_cli::spit;
using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;
const std::string kTask = kSource + "/domains/stool/test1_case1.task";

// Feedback on the domain's Robot network (stdlib/assembly.task): hold the frame at its centre.
const json kFeedback = {{"at", 1},
                        {"network", "Robot"},
                        {"node", "Action"},
                        {"given", {{"ObjectId", "CF"}, {"Effect", "Held"}}},
                        {"preferred", "HoldCenter"}};

// A process backend that finishes every operator at once and, at the first start, sends the
// feedback above.
const char* const kRobotScript = R"sh(#!/usr/bin/env bash
echo '{"type":"ready","protocol":1}'
sent=0
while IFS= read -r line; do
  case "$line" in
    *'"type":"shutdown"'*) exit 0 ;;
    *'"type":"release"'*)
      op=$(sed -E 's/.*"op":([0-9]+).*/\1/' <<<"$line")
      attempt=$(sed -E 's/.*"attempt":([0-9]+).*/\1/' <<<"$line")
      echo "{\"type\":\"done\",\"op\":$op,\"attempt\":$attempt,\"ok\":true}" ;;
    *'"type":"start"'*)
      op=$(sed -E 's/.*"op":([0-9]+).*/\1/' <<<"$line")
      attempt=$(sed -E 's/.*"attempt":([0-9]+).*/\1/' <<<"$line")
      if [ $sent = 0 ]; then
        sent=1
        echo '{"type":"feedback","network":"Robot","node":"Action","given":{"ObjectId":"CF","Effect":"Held"},"preferred":"HoldCenter"}'
      fi
      case "$line" in
        *'"operator":"pass"'*)  # the person pulls at once; done follows the release
          arm=$(sed -E 's/.*"agents":\["([^"]+)".*/\1/' <<<"$line")
          echo "{\"type\":\"force\",\"agent\":\"$arm\",\"pattern\":\"release\"}" ;;
        *) echo "{\"type\":\"done\",\"op\":$op,\"attempt\":$attempt,\"ok\":true}" ;;
      esac ;;
  esac
done
)sh";

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) out.push_back(name);
  }
  return out;
}

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
  return st.st_mode & 07777;
}

mode_t current_umask() {
  const mode_t m = ::umask(022);
  ::umask(m);
  return m;
}

class RunModels : public coplan::testing_cli::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    models = dir_ / "models";
    fs::create_directories(models);
    faults = file("feedback.json", json{{"feedback", {kFeedback}}}.dump()).string();
    robot = models / "robot.json";
  }

  // The run's bn_update lines from its trace.
  std::vector<json> updates(const fs::path& trace) {
    std::vector<json> out;
    std::istringstream in(slurp(trace));
    for (std::string line; std::getline(in, line);) {
      json j = json::parse(line, nullptr, false);
      if (j.is_object() && j.value("event", "") == "bn_update" &&
          j.value("from", "") != "confirmation")
        out.push_back(j);
    }
    return out;
  }

  // After a run that learned: the saved Robot model is the domain's network, so planning with
  // the models directory works; the file has the usual mode and nothing else was left there.
  void expect_plannable(const std::string& what) {
    SCOPED_TRACE(what);
    ASSERT_TRUE(fs::exists(robot));
    json saved = json::parse(slurp(robot));
    EXPECT_EQ(saved["network"], "Robot");
    EXPECT_EQ(mode_of(robot), 0666 & ~current_umask());
    Result plan = coplan("plan " + kTask + " --models " + models.string());
    EXPECT_EQ(plan.status, 0) << plan.err;
    EXPECT_EQ(plan.err.find("E0607"), std::string::npos) << plan.err;
    EXPECT_TRUE(temporaries(models).empty());
  }

  void expect_saved(const fs::path& trace) {
    auto u = updates(trace);
    ASSERT_EQ(u.size(), 1u) << slurp(trace);
    EXPECT_TRUE(u[0].value("saved", false)) << u[0].dump();
    EXPECT_FALSE(u[0].contains("error")) << u[0].dump();
  }

  fs::path models, robot;
  std::string faults;
};

TEST_F(RunModels, TheScriptedBackendSavesTheDomainsNetworks) {
  Result r = coplan("run " + kTask + " --quiet --faults " + faults + " --models " +
                    models.string() + " --trace " + (dir_ / "t.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  expect_saved(dir_ / "t.jsonl");
  expect_plannable("scripted");
}

TEST_F(RunModels, TheSimulatorSavesTheDomainsNetworks) {
  Result r = coplan("run " + kTask + " --backend sim --quiet --faults " + faults + " --models " +
                    models.string() + " --trace " + (dir_ / "t.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  expect_saved(dir_ / "t.jsonl");
  expect_plannable("sim");
}

TEST_F(RunModels, TheProcessBackendSavesTheDomainsNetworks) {
  fs::path script = file("robot.sh", kRobotScript);
  fs::permissions(script, fs::perms::owner_all);
  Result r =
      coplan("run " + kTask + " --backend process --process " + script.string() +
             " --quiet --models " + models.string() + " --trace " + (dir_ / "t.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  expect_saved(dir_ / "t.jsonl");
  expect_plannable("process");
}

// A plan file does not hold the networks' declarations: the run learns into the ones whose
// model files DIR holds (a run from the task files wrote them), whole networks read from there.
TEST_F(RunModels, APlanFileRunLearnsIntoTheSavedNetworksOfItsPlan) {
  Result compiled = coplan("compile " + kTask + " -o " + (dir_ / "plan.json").string());
  ASSERT_EQ(compiled.status, 0) << compiled.err;
  Result first =
      coplan("run " + kTask + " --quiet --faults " + faults + " --models " + models.string());
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string after_first = slurp(robot);
  Result r = coplan("run " + (dir_ / "plan.json").string() + " --quiet --faults " + faults +
                    " --models " + models.string() + " --trace " + (dir_ / "t.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  expect_saved(dir_ / "t.jsonl");
  EXPECT_NE(slurp(robot), after_first);  // learned further
  expect_plannable("plan file");
}

// Without a saved model the plan file's networks are not known: the feedback is traced with an
// error naming the network, and nothing is written that planning could not use.
TEST_F(RunModels, APlanFileRunWithoutSavedModelsWritesNothing) {
  Result compiled = coplan("compile " + kTask + " -o " + (dir_ / "plan.json").string());
  ASSERT_EQ(compiled.status, 0) << compiled.err;
  Result r = coplan("run " + (dir_ / "plan.json").string() + " --quiet --faults " + faults +
                    " --models " + models.string() + " --trace " + (dir_ / "t.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  auto u = updates(dir_ / "t.jsonl");
  ASSERT_EQ(u.size(), 1u);
  EXPECT_FALSE(u[0].value("saved", true));
  EXPECT_NE(u[0].value("error", "").find("Robot"), std::string::npos) << u[0].dump();
  EXPECT_TRUE(fs::is_empty(models));
  Result plan = coplan("plan " + kTask + " --models " + models.string());
  EXPECT_EQ(plan.status, 0) << plan.err;
}

// The model file of a network the run learns into cannot be read: the run does not start, says
// which file, what is wrong and what to do, and the file keeps its bytes.
TEST_F(RunModels, AnUnreadableModelStopsThePlanFileRunAndIsKept) {
  Result compiled = coplan("compile " + kTask + " -o " + (dir_ / "plan.json").string());
  ASSERT_EQ(compiled.status, 0) << compiled.err;
  Result first =
      coplan("run " + kTask + " --quiet --faults " + faults + " --models " + models.string());
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string good = slurp(robot);
  json wrong_version = json::parse(good);
  wrong_version["version"] = 7;
  const std::pair<std::string, std::string> cases[] = {
      {good.substr(0, good.size() / 2), "not valid JSON"},
      {wrong_version.dump(), "unsupported model file version"},
  };
  for (const auto& [text, reason] : cases) {
    SCOPED_TRACE(reason);
    spit(robot, text);
    Result r = coplan("run " + (dir_ / "plan.json").string() + " --quiet --faults " + faults +
                      " --models " + models.string() + " --trace " + (dir_ / "t.jsonl").string());
    EXPECT_EQ(r.status, 2) << r.err << r.out;
    EXPECT_NE(r.err.find(robot.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("Move the file aside"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("status:"), std::string::npos) << "the run started: " << r.out;
    EXPECT_EQ(slurp(robot), text);
    EXPECT_FALSE(fs::exists(dir_ / "t.jsonl"));
  }
}

TEST_F(RunModels, AnUnreadableModelStopsTheTaskFileRunAndIsKept) {
  const std::string text = R"({"format": "coplan-bn-model", "version": 2, "network": "Robot"})";
  spit(robot, text);
  for (const char* backend : {"scripted", "sim"}) {
    SCOPED_TRACE(backend);
    Result r = coplan("run " + kTask + " --backend " + backend + " --quiet --faults " + faults +
                      " --models " + models.string());
    EXPECT_NE(r.status, 0) << r.out;
    EXPECT_NE(r.err.find(robot.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("unsupported model file version"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("status:"), std::string::npos) << "the run started: " << r.out;
    EXPECT_EQ(slurp(robot), text);
  }
}

// A replay re-runs a recorded run, feedback included: it learns into a scratch copy of the models
// directory, so the models are not learned into twice, and the trace still agrees. (The replay
// starts, as the run did, from the models as they were before the run.)
TEST_F(RunModels, ReplayingALearningRunLeavesTheModelsAsTheyAre) {
  Result seed =
      coplan("run " + kTask + " --quiet --faults " + faults + " --models " + models.string());
  ASSERT_EQ(seed.status, 0) << seed.err << seed.out;
  // Every model file of the directory (the run's confirmations also teach the human network).
  std::map<fs::path, std::string> before;
  for (const auto& e : fs::directory_iterator(models)) before[e.path()] = slurp(e.path());
  Result r = coplan("run " + kTask + " --quiet --faults " + faults + " --models " +
                    models.string() + " --trace " + (dir_ / "t.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  ASSERT_NE(slurp(robot), before[robot]);
  for (const auto& [path, text] : before) spit(path, text);  // the models as the run found them
  Result replay = coplan("replay " + (dir_ / "t.jsonl").string());
  EXPECT_EQ(replay.status, 0) << replay.err << replay.out;
  for (const auto& [path, text] : before) EXPECT_EQ(slurp(path), text) << path;
  EXPECT_TRUE(temporaries(models).empty());
}

TEST_F(RunModels, ModelsMustBeADirectory) {
  Result r = coplan("run " + kTask + " --quiet --models " + (dir_ / "nowhere").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is not a directory"), std::string::npos) << r.err;
}

TEST_F(RunModels, ATraceThatCannotBeWrittenIsRefusedBeforeTheRun) {
  Result r = coplan("run " + kTask + " --quiet --trace " + (dir_ / "no" / "t.jsonl").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("status:"), std::string::npos) << r.out;
}

// Seeded corruptions of a saved model (truncations, flipped and inserted bytes, edited fields):
// whatever the file holds, `coplan run PLAN.json --models DIR` either starts from it (it is a
// valid model of the network) or stops with exit 2 naming the file, and a file it could not read
// keeps its bytes; it never crashes or hangs.
TEST_F(RunModels, RandomlyCorruptedModelsAreUsedOrRefusedNeverOverwritten) {
  Result compiled = coplan("compile " + kTask + " -o " + (dir_ / "plan.json").string());
  ASSERT_EQ(compiled.status, 0) << compiled.err;
  Result first =
      coplan("run " + kTask + " --quiet --faults " + faults + " --models " + models.string());
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string good = slurp(robot);
  std::mt19937 rng(4711);
  const std::string junk = "{}[],:\"0123456789.-eE ntrufalse\n\xff";
  int refused = 0, used = 0;
  for (int round = 0; round < 40; ++round) {
    std::string text = good;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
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
        case 3:
          if (at < text.size()) text.erase(at, 1 + rng() % 8);
          break;
      }
    }
    spit(robot, text);
    Result r = coplan("run " + (dir_ / "plan.json").string() + " --quiet --faults " + faults +
                      " --models " + models.string());
    SCOPED_TRACE("round " + std::to_string(round));
    ASSERT_TRUE(r.status == 0 || r.status == 2) << r.status << r.err;
    if (r.status == 2) {
      ++refused;
      EXPECT_NE(r.err.find(robot.string()), std::string::npos) << r.err;
      EXPECT_EQ(slurp(robot), text);
    } else {
      ++used;
      json saved = json::parse(slurp(robot), nullptr, false);
      EXPECT_FALSE(saved.is_discarded());
    }
    EXPECT_TRUE(temporaries(models).empty());
  }
  EXPECT_GT(refused, 0);
}

}  // namespace run_models_test
