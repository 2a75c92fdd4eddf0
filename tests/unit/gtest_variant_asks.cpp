// A variant's threshold (`variant ... among { ... } threshold P;`): below it the planner records
// an ask point for the operator, the executor asks the person which way they prefer and the
// answer becomes the operator's variant; answers and confirmations are learned.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/planner/planner.hpp"
#include "tests/support/cli_fixture.hpp"
#include "tests/support/plan_text.hpp"

namespace coplan::variant_asks {
namespace {

namespace fs = std::filesystem;
using testing_plan::action_text;

const fs::path kSource = COPLAN_SOURCE_DIR;
const char* kHandOver = "hand_over(left_arm, right_arm, CF)";

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void replace(std::string& text, const std::string& from, const std::string& to) {
  auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

// The table row of `text` that starts with `row` ("CF, HandedOver") gets the counts `counts`.
void set_counts(std::string& text, const std::string& row, const std::string& counts) {
  auto at = text.find("\n  " + row + ":");
  ASSERT_NE(at, std::string::npos) << row;
  at += 3 + row.size() + 1;
  text.replace(at, text.find(';', at) - at, " " + counts);
}

// The counts of that row as the shipped domain has them.
double shipped(const std::string& row, std::size_t column) {
  std::string text = read(kSource / "domains/stool/stool.task");
  auto at = text.find("\n  " + row + ":");
  EXPECT_NE(at, std::string::npos) << row;
  std::istringstream in(text.substr(at + 3 + row.size() + 1));
  double v = 0;
  for (std::size_t k = 0; k <= column; ++k) {
    in >> v;
    in.ignore(1);
  }
  return v;
}

// A copy of the standard library whose hand-over asks below `threshold`, and of the stool
// domain with the frame's HandedOver row given as `row`; COPLAN_STDLIB points at the copy
// while the fixture lives.
class VariantAsks : public testing_cli::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    fs::copy(kSource / "stdlib", dir_ / "stdlib", fs::copy_options::recursive);
    setenv("COPLAN_STDLIB", (dir_ / "stdlib").c_str(), 1);
    fs::create_directories(dir_ / "stool");
    for (const char* f : {"test1_case1.task", "test2_case1.task"})
      fs::copy_file(kSource / "domains/stool" / f, dir_ / "stool" / f);
    set_threshold("0.7");
    set_row("1, 1, 1, 5, 4, 1, 1");  // PassLeft 5/9 = 0.56 among the two ways
  }
  void TearDown() override {
    unsetenv("COPLAN_STDLIB");
    CliTest::TearDown();
  }

  void set_threshold(const std::string& p) {
    std::string lib = read(kSource / "stdlib/assembly.task");
    const std::string clause = "Effect = HandedOver among { PassLeft, PassRight }";
    replace(lib, clause + ";", clause + (p.empty() ? "" : " threshold " + p) + ";");
    testing_cli::spit(dir_ / "stdlib/assembly.task", lib);
  }
  void set_row(const std::string& row, const std::string& human_row = "LL, table, Got: 2, 45;") {
    std::string domain = read(kSource / "domains/stool/stool.task");
    replace(domain, "CF, HandedOver: 1, 2, 2, 20, 8, 1, 2;", "CF, HandedOver: " + row + ";");
    replace(domain, "LL, table, Got: 2, 45;", human_row);
    testing_cli::spit(dir_ / "stool/stool.task", domain);
  }
  std::string problem() const { return (dir_ / "stool/test1_case1.task").string(); }

  std::optional<ir::PlanGraph> plan(planner::Ambiguity a = planner::Ambiguity::ask,
                                    std::string* code = nullptr) {
    planner::PlanOptions o;
    o.ambiguity = a;
    auto r = planner::compile_files({problem()}, o);
    if (code && !r.front.diagnostics.diagnostics().empty())
      *code = r.front.diagnostics.diagnostics()[0].code;
    return r.graph;
  }

  // The trace's lines of one event.
  static std::vector<nlohmann::json> lines(const std::string& trace, const std::string& event) {
    std::vector<nlohmann::json> out;
    std::istringstream in(trace);
    for (std::string l; std::getline(in, l);) {
      auto j = nlohmann::json::parse(l, nullptr, false);
      if (j.is_object() && j.value("event", "") == event) out.push_back(j);
    }
    return out;
  }

  // Count of `value` in the row of network.json whose parents are `row`.
  double count(const fs::path& models, const std::string& network, const std::string& node,
               const std::vector<std::string>& row, const std::string& value) {
    auto j = nlohmann::json::parse(read(models / (network + ".json")), nullptr, false);
    EXPECT_TRUE(j.is_object()) << network;
    if (!j.is_object()) return -1;
    for (const auto& n : j["nodes"]) {
      if (n["name"] != node) continue;
      // Rows in the order of the parents' values (the first parent slowest).
      std::size_t index = 0;
      for (std::size_t p = 0; p < n["parents"].size(); ++p) {
        std::string parent = n["parents"][p];
        for (const auto& m : j["nodes"]) {
          if (m["name"] != parent) continue;
          const auto& values = m["values"];
          std::size_t v = 0;
          while (v < values.size() && values[v] != row[p]) ++v;
          index = index * values.size() + v;
        }
      }
      const auto& values = n["values"];
      std::size_t v = 0;
      while (v < values.size() && values[v] != value) ++v;
      return n["counts"][index][v].get<double>();
    }
    ADD_FAILURE() << "no node " << node;
    return -1;
  }
};

TEST_F(VariantAsks, BelowTheThresholdTheHandOverIsAnAskPoint) {
  auto g = plan();
  ASSERT_TRUE(g);
  ASSERT_EQ(g->ask_points.size(), 1u);
  const ir::AskPoint& a = g->ask_points[0];
  EXPECT_EQ(a.task, kHandOver);
  ASSERT_GE(a.action, 0);
  EXPECT_EQ(action_text(g->nodes[static_cast<std::size_t>(a.action)]),
            "hand_over(left_arm,right_arm,CF)");
  EXPECT_EQ(a.network, "Robot");
  EXPECT_EQ(a.node, "Action");
  EXPECT_EQ(a.chosen, "PassLeft");
  EXPECT_DOUBLE_EQ(a.threshold, 0.7);
  // Over the allowed ways only, normalised among them.
  ASSERT_EQ(a.candidates.size(), 2u);
  EXPECT_NEAR(a.candidates.at("PassLeft"), 5.0 / 9.0, 1e-9);
  EXPECT_NEAR(a.candidates.at("PassRight"), 4.0 / 9.0, 1e-9);
  EXPECT_EQ(a.given,
            (std::map<std::string, std::string>{{"Effect", "HandedOver"}, {"ObjectId", "CF"}}));
  // The plan file keeps it.
  std::string error;
  auto back = ir::read_plan_graph(ir::to_json(*g).dump(), error);
  ASSERT_TRUE(back) << error;
  ASSERT_EQ(back->ask_points.size(), 1u);
  EXPECT_EQ(back->ask_points[0].action, a.action);
  EXPECT_EQ(back->ask_points[0].given, a.given);
}

TEST_F(VariantAsks, AtOrAboveTheThresholdNothingIsAsked) {
  set_row("1, 2, 2, 20, 8, 1, 2");  // 0.75
  auto g = plan();
  ASSERT_TRUE(g);
  EXPECT_TRUE(g->ask_points.empty());
  set_row("1, 1, 1, 5, 4, 1, 1");
  set_threshold("");  // without a threshold a variant is never asked
  g = plan();
  ASSERT_TRUE(g);
  EXPECT_TRUE(g->ask_points.empty());
}

TEST_F(VariantAsks, AmbiguityBestGoesOnAndFailIsE0604) {
  auto best = plan(planner::Ambiguity::best);
  ASSERT_TRUE(best);
  EXPECT_TRUE(best->ask_points.empty());
  std::string code;
  EXPECT_FALSE(plan(planner::Ambiguity::fail, &code));
  EXPECT_EQ(code, "E0604");
}

TEST_F(VariantAsks, TheAnswerPicksTheVariantOnTheSimulator) {
  file("answers.json",
       R"json({"answers": {"hand_over(left_arm, right_arm, CF)": "PassRight"}})json");
  auto r = coplan("run " + problem() + " --backend sim --quiet --faults " +
                  (dir_ / "answers.json").string() + " --trace " + (dir_ / "t.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const std::string trace = testing_cli::slurp(dir_ / "t.jsonl");
  auto asks = lines(trace, "ask");
  ASSERT_EQ(asks.size(), 1u) << trace;
  EXPECT_EQ(asks[0]["task"], kHandOver);
  auto answers = lines(trace, "answer");
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0]["value"], "PassRight");
  EXPECT_EQ(answers[0]["as_planned"], false);
  bool started = false;
  for (const auto& s : lines(trace, "operator_started")) {
    if (s.value("label", "") != kHandOver) continue;
    started = true;
    EXPECT_EQ(s.value("variant", ""), "PassRight") << s.dump();
    EXPECT_GT(s["t"].get<double>(), asks[0]["t"].get<double>());
  }
  EXPECT_TRUE(started) << trace;
}

TEST_F(VariantAsks, TheSimulatedPersonAnswersFromTheirOwnNetwork) {
  // Without a scripted answer the person draws their way from their network, among the two.
  auto r = coplan("run " + problem() + " --backend sim --quiet --seed 7 --trace " +
                  (dir_ / "t.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const std::string trace = testing_cli::slurp(dir_ / "t.jsonl");
  auto answers = lines(trace, "answer");
  ASSERT_EQ(answers.size(), 1u) << trace;
  const std::string value = answers[0]["value"];
  EXPECT_TRUE(value == "PassLeft" || value == "PassRight") << value;
  for (const auto& s : lines(trace, "operator_started")) {
    if (s.value("label", "") == kHandOver) {
      EXPECT_EQ(s.value("variant", ""), value);
    }
  }
}

TEST_F(VariantAsks, AnswersAreLearnedAndTheNextRunStartsFromThem) {
  fs::create_directories(dir_ / "models");
  file("answers.json",
       R"json({"answers": {"hand_over(left_arm, right_arm, CF)": "PassRight"}})json");
  const std::string run = "run " + problem() + " --backend sim --quiet --faults " +
                          (dir_ / "answers.json").string() + " --models " +
                          (dir_ / "models").string();
  auto first = coplan(run);
  ASSERT_EQ(first.status, 0) << first.out << first.err;
  // The answer adds its weight (1) to the row; the asked operator is not confirmed as well.
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"CF", "HandedOver"}, "PassRight"),
                   5.0);
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"CF", "HandedOver"}, "PassLeft"),
                   5.0);
  // The second run learns from the first: 4 + 2 answers.
  auto second = coplan(run);
  ASSERT_EQ(second.status, 0) << second.out << second.err;
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"CF", "HandedOver"}, "PassRight"),
                   6.0);
  // Now the person's way is the most probable: the plan follows it (6/11 < 0.7: still asked).
  auto p = coplan("plan " + problem() + " --format json --models " + (dir_ / "models").string());
  ASSERT_EQ(p.status, 0) << p.err;
  auto g = nlohmann::json::parse(p.out);
  for (const auto& n : g["nodes"]) {
    if (n["op"] == "hand_over") {
      EXPECT_EQ(n["variant"]["value"], "PassRight");
    }
  }
}

TEST_F(VariantAsks, AFinishedRunConfirmsTheChoicesItMade) {
  set_threshold("");
  set_row("1, 2, 2, 20, 8, 1, 2");
  fs::create_directories(dir_ / "models");
  auto r = coplan("run " + problem() + " --backend scripted --quiet --models " +
                  (dir_ / "models").string());
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  // Every way the robot used, with no error press and no disagreement, gains 0.25 ...
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"CF", "Got"}, "GrabCenter"),
                   shipped("CF, Got", 2) + 0.25);
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"CF", "HandedOver"}, "PassLeft"),
                   20.25);  // the row set above
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"CF", "Held"}, "HoldSide"),
                   shipped("CF, Held", 5) + 0.25);
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"LL", "Got"}, "GrabLeft"),
                   shipped("LL, Got", 0) + 0.25);
  // ... and so does every task the human model chose.
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "human", "Action", {"CF", "table", "Mounted"}, "Support"),
                   shipped("CF, table, Mounted", 1) + 0.25);
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "human", "Action", {"LL", "table", "Got"}, "Support"),
                   shipped("LL, table, Got", 1) + 0.25);
  // Ways and outcomes not used are left alone.
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"CF", "Got"}, "GrabLeft"),
                   shipped("CF, Got", 0));
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "human", "Action", {"CF", "table", "Got"}, "Support"),
                   shipped("CF, table, Got", 1));
}

TEST_F(VariantAsks, AnOperatorThePersonPressedOnIsNotConfirmed) {
  set_threshold("");
  fs::create_directories(dir_ / "models");
  // As in Test 2 CASE I: while orienting the frame the person presses the error button on its
  // grasp, which runs again.
  file("press.json", R"json({"late_errors": [{"on_start": "orient(human, CF)", "delay": 1,
    "agent": "left_arm", "operator": "get(left_arm, CF)"}]})json");
  auto r = coplan("run " + problem() + " --backend scripted --quiet --faults " +
                  (dir_ / "press.json").string() + " --models " + (dir_ / "models").string());
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"CF", "Got"}, "GrabCenter"),
                   shipped("CF, Got", 2));
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "robot", "Action", {"LL", "Got"}, "GrabLeft"),
                   shipped("LL, Got", 0) + 0.25);
  // The task above the pressed grasp is not confirmed either; the others are.
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "human", "Action", {"CF", "table", "Mounted"}, "Support"),
                   shipped("CF, table, Mounted", 1));
  EXPECT_DOUBLE_EQ(count(dir_ / "models", "human", "Action", {"LL", "table", "Got"}, "Support"),
                   shipped("LL, table, Got", 1) + 0.25);
}

TEST_F(VariantAsks, AChooseAnsweredAsPlannedIsLearnedToo) {
  set_threshold("");
  set_row("1, 2, 2, 20, 8, 1, 2", "LL, table, Got: 9, 10;");  // bring(LL) is asked
  fs::create_directories(dir_ / "models");
  file("answers.json", R"json({"answers": {"bring(LL)": "Support"}})json");
  const std::string run = "run " + problem() + " --backend scripted --quiet --faults " +
                          (dir_ / "answers.json").string() + " --models " +
                          (dir_ / "models").string();
  // N runs with the same answer: the row moves toward it by the answer's weight each time.
  for (int n = 1; n <= 4; ++n) {
    auto r = coplan(run);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_DOUBLE_EQ(count(dir_ / "models", "human", "Action", {"LL", "table", "Got"}, "Support"),
                     10.0 + n);
    EXPECT_DOUBLE_EQ(count(dir_ / "models", "human", "Action", {"LL", "table", "Got"}, "Act"), 9.0);
  }
  // 14/23 = 0.61: above the threshold (0.6), nothing is asked any more.
  auto p = coplan("plan " + problem() + " --format json --models " + (dir_ / "models").string());
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_TRUE(nlohmann::json::parse(p.out)["ask_points"].empty()) << p.out;
}

}  // namespace
}  // namespace coplan::variant_asks
