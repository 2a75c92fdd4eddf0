// The simulated person's preferences: the plan's choice points read from the lowered domain,
// the sim.human section of the fault script, sampling at the first operator of a choice and
// preference feedback when the sample is not the plan's outcome; an answer at an ask point and
// the feedback that follows come from the same draw.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/bn/model_file.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/sim/backend.hpp"

namespace coplan::sim {
namespace human_test {

using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;

struct Planned {
  planner::CompileResult compiled;
  HumanModel human;
  exec::Plan plan;
};

Planned plan_case(const std::string& problem) {
  Planned p;
  p.compiled = planner::compile_files({kSource + "/domains/stool/" + problem});
  EXPECT_TRUE(p.compiled.graph);
  if (!p.compiled.graph) return p;
  std::string error;
  std::string text = human_model_text(p.compiled.front, *p.compiled.graph, error);
  EXPECT_NE(text, "") << error;
  auto human = human_from_json(json::parse(text.empty() ? "{}" : text), error);
  EXPECT_TRUE(human) << error;
  if (human) p.human = std::move(*human);
  auto plan = exec::parse_plan(ir::write_plan_graph(*p.compiled.graph), error);
  EXPECT_TRUE(plan) << error;
  if (plan) p.plan = std::move(*plan);
  return p;
}

const HumanChoice* choice(const HumanModel& m, const std::string& task) {
  for (const HumanChoice& c : m.choices) {
    if (c.task == task) return &c;
  }
  return nullptr;
}

std::string given(const HumanChoice& c, const std::string& node) {
  for (const auto& [k, v] : c.given) {
    if (k == node) return v;
  }
  return "";
}

TEST(SimHumanModel, ChoicePointsOfTestOneCaseOne) {
  Planned p = plan_case("test1_case1.task");
  ASSERT_EQ(p.human.choices.size(), 4u);
  for (const char* task : {"orient_central_frame(CF)", "bring(LL)", "bring(RL)", "bring(TO)"}) {
    const HumanChoice* c = choice(p.human, task);
    ASSERT_TRUE(c) << task;
    EXPECT_EQ(c->network, "Human");
    EXPECT_EQ(c->node, "Action");
    EXPECT_EQ(c->planned, "Support") << task;
    EXPECT_EQ(given(*c, "ObjectPosition"), "table") << task;
    // Whether the frame is held up is asked of the Mounted rows; the parts are brought (Got).
    EXPECT_EQ(given(*c, "Effect"),
              std::string(task) == "orient_central_frame(CF)" ? "Mounted" : "Got")
        << task;
  }
  const HumanChoice* ll = choice(p.human, "bring(LL)");
  EXPECT_EQ(given(*ll, "ObjectId"), "LL");
  // The operators of bring(LL): the get and the pass of the left leg, and nothing else.
  ASSERT_FALSE(ll->ops.empty());
  for (int op : ll->ops) {
    const std::string& label = p.plan.ops[static_cast<std::size_t>(op)].label;
    EXPECT_NE(label.find("LL"), std::string::npos) << label;
    EXPECT_EQ(label.find("mount"), std::string::npos) << label;
  }
  std::vector<std::string> names;
  for (const bn::Network& n : p.human.networks) names.push_back(n.name());
  EXPECT_EQ(names, (std::vector<std::string>{"Human", "Robot"}));
}

TEST(SimHumanModel, LegsInTheWorkspaceAreTheHumansToTake) {
  Planned p = plan_case("test1_case2.task");
  const HumanChoice* ll = choice(p.human, "bring(LL)");
  ASSERT_TRUE(ll);
  EXPECT_EQ(ll->planned, "Act");
  EXPECT_EQ(given(*ll, "ObjectPosition"), "workspace");
  ASSERT_EQ(ll->ops.size(), 1u);
  EXPECT_EQ(p.plan.ops[static_cast<std::size_t>(ll->ops[0])].label, "take(human, LL)");
}

TEST(SimHumanModel, AddedToTheFaultScriptWithoutLosingIt) {
  Planned p = plan_case("test1_case1.task");
  std::string error;
  std::string human = human_model_text(p.compiled.front, *p.compiled.graph, error);
  std::string faults =
      add_human_model(R"({"sim": {"broken": ["CF"], "human": {"model": "m.json"}}})", human, error);
  ASSERT_NE(faults, "") << error;
  json j = json::parse(faults);
  EXPECT_EQ(j["sim"]["broken"], json::array({"CF"}));
  EXPECT_EQ(j["sim"]["human"]["model"], "m.json");
  EXPECT_EQ(j["sim"]["human"]["choices"].size(), 4u);
  auto parsed = parse_sim_faults(faults, error);
  ASSERT_TRUE(parsed) << error;
  EXPECT_EQ(parsed->human.choices.size(), 4u);
  EXPECT_EQ(add_human_model("[1]", human, error), "");
  EXPECT_NE(error.find("expected a JSON object"), std::string::npos);
}

TEST(SimHumanModel, BadChoicesAreReportedWithTheirLocation) {
  std::string error;
  EXPECT_FALSE(parse_sim_faults(
      R"({"sim": {"human": {"choices": [{"task": "t", "network": "Human", "node": "Action",
          "planned": "Act", "ops": ["x"]}]}}})",
      error));
  EXPECT_EQ(error, "sim.human.choices[0].ops: expected a list of operator ids");
}

// A person who would rather take the legs themselves (Act), whatever the position.
std::string legs_by_hand(const bn::Network& human) {
  bn::Network net = human;
  auto action = *net.node_id("Action");
  std::vector<double> probs;
  const auto& object = net.node(*net.node_id("ObjectId")).values;
  int rows = net.row_count(action);
  for (int r = 0; r < rows; ++r) {
    bool leg = object[static_cast<std::size_t>(r / (rows / 4))] == "LL" ||
               object[static_cast<std::size_t>(r / (rows / 4))] == "RL";
    probs.insert(probs.end(), leg ? std::initializer_list<double>{0.99, 0.01}
                                  : std::initializer_list<double>{0.01, 0.99});
  }
  EXPECT_TRUE(net.set_probabilities(action, probs).ok());
  return bn::model_to_json(net);
}

std::vector<exec::WorldEvent> feedback_of(const Planned& p, const std::string& model,
                                          std::uint64_t seed) {
  std::string error;
  auto scene = load_scene(resolve_scene("stool"), error);
  EXPECT_TRUE(scene) << error;
  SimFaults f;
  f.human = p.human;
  std::string path = testing::TempDir() + "/legs_by_hand.json";
  {
    std::ofstream out(path);
    out << model;
  }
  f.human.model = model.empty() ? "" : path;
  SimBackend sim(*scene, f, seed);
  exec::EventLoop loop(exec::ClockMode::virtual_time);
  EXPECT_EQ(sim.open(loop, p.plan), "");
  for (const exec::Operator& op : p.plan.ops) sim.start(op, 1);
  std::vector<exec::WorldEvent> out;
  while (auto e = loop.next()) {
    if (e->kind == exec::EventKind::world && e->world.kind == exec::WorldKind::preference) {
      out.push_back(e->world);
    }
  }
  return out;
}

TEST(SimHumanModel, APersonWhoPrefersToActSaysSoForTheLegs) {
  Planned p = plan_case("test1_case1.task");
  std::vector<exec::WorldEvent> fb = feedback_of(p, legs_by_hand(p.human.networks[0]), 1);
  ASSERT_EQ(fb.size(), 2u);
  std::set<std::string> parts;
  for (const exec::WorldEvent& w : fb) {
    EXPECT_EQ(w.network, "Human");
    EXPECT_EQ(w.node, "Action");
    EXPECT_EQ(w.value, "Act");
    for (const auto& [k, v] : w.given) {
      if (k == "ObjectId") parts.insert(v);
    }
  }
  EXPECT_EQ(parts, (std::set<std::string>{"LL", "RL"}));
}

TEST(SimHumanModel, TheDomainsOwnPreferencesMostlyAgreeWithThePlan) {
  Planned p = plan_case("test1_case1.task");
  int disagreements = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    disagreements += static_cast<int>(feedback_of(p, "", seed).size());
  }
  // Support has probability 0.9 to 0.95 at each of the four choice points: about 14 of 200.
  EXPECT_GT(disagreements, 0);
  EXPECT_LT(disagreements, 40);
}

TEST(SimHumanModel, SameSeedSameChoices) {
  Planned p = plan_case("test1_case1.task");
  auto values = [&](std::uint64_t seed) {
    std::vector<std::string> out;
    for (const auto& w : feedback_of(p, "", seed)) out.push_back(w.given.front().second);
    return out;
  };
  for (std::uint64_t seed = 1; seed <= 10; ++seed) EXPECT_EQ(values(seed), values(seed));
}

TEST(SimHumanModel, UnreadableModelFileIsAnError) {
  Planned p = plan_case("test1_case1.task");
  std::string error;
  auto scene = load_scene(resolve_scene("stool"), error);
  ASSERT_TRUE(scene) << error;
  SimFaults f;
  f.human = p.human;
  f.human.model = testing::TempDir() + "/no_such_model.json";
  SimBackend sim(*scene, f, 1);
  exec::EventLoop loop(exec::ClockMode::virtual_time);
  EXPECT_NE(sim.open(loop, p.plan).find("not a readable model file"), std::string::npos);
}

// Asks the person at every choice point of the plan (as the executor does before the choice's
// first operator), then starts every operator: their answers and their feedback, by task.
struct Said {
  std::map<std::string, std::string> answers, preferred;
};

Said ask_then_run(const Planned& p, const std::string& model, std::uint64_t seed) {
  std::string error;
  auto scene = load_scene(resolve_scene("stool"), error);
  EXPECT_TRUE(scene) << error;
  SimFaults f;
  f.human = p.human;
  std::string path = testing::TempDir() + "/ask_model_" + std::to_string(seed) + ".json";
  if (!model.empty()) std::ofstream(path) << model;
  f.human.model = model.empty() ? "" : path;
  SimBackend sim(*scene, f, seed);
  exec::EventLoop loop(exec::ClockMode::virtual_time);
  EXPECT_EQ(sim.open(loop, p.plan), "");
  for (const HumanChoice& c : p.human.choices) {
    exec::AskPoint ask;
    ask.task = c.task;
    ask.network = c.network;
    ask.node = c.node;
    ask.chosen = c.planned;
    sim.ask(ask);
  }
  for (const exec::Operator& op : p.plan.ops) sim.start(op, 1);
  Said said;
  while (auto e = loop.next()) {
    if (e->kind != exec::EventKind::world) continue;
    if (e->world.kind == exec::WorldKind::answer) said.answers[e->world.task] = e->world.value;
    if (e->world.kind == exec::WorldKind::preference) {
      for (const HumanChoice& c : p.human.choices) {
        if (c.given == e->world.given) said.preferred[c.task] = e->world.value;
      }
    }
  }
  return said;
}

TEST(SimHumanModel, TheAnswerAtAnAskPointIsThePersonsOwnOutcome) {
  Planned p = plan_case("test1_case1.task");
  // A person who would rather take the legs: asked about bringing a leg, they say Act, and the
  // feedback they give when the plan brings it anyway says Act as well.
  Said said = ask_then_run(p, legs_by_hand(p.human.networks[0]), 1);
  ASSERT_TRUE(said.answers.count("bring(LL)"));
  EXPECT_EQ(said.answers.at("bring(LL)"), "Act");
  EXPECT_EQ(said.preferred.at("bring(LL)"), "Act");
}

TEST(SimHumanModel, AnswersAndFeedbackAgreeOverManySeeds) {
  Planned p = plan_case("test1_case1.task");
  ASSERT_FALSE(p.human.choices.empty());
  int disagreements = 0;
  for (std::uint64_t seed = 1; seed <= 120; ++seed) {
    Said said = ask_then_run(p, "", seed);
    for (const HumanChoice& c : p.human.choices) {
      ASSERT_TRUE(said.answers.count(c.task)) << c.task;
      const std::string& answer = said.answers.at(c.task);
      // Feedback exactly when the answer was not the plan's outcome, and then the same value.
      auto fb = said.preferred.find(c.task);
      if (answer == c.planned) {
        EXPECT_EQ(fb, said.preferred.end()) << "seed " << seed << " " << c.task;
      } else {
        ++disagreements;
        ASSERT_NE(fb, said.preferred.end()) << "seed " << seed << " " << c.task;
        EXPECT_EQ(fb->second, answer) << "seed " << seed << " " << c.task;
      }
    }
  }
  EXPECT_GT(disagreements, 0);  // the person does disagree now and then
}

TEST(SimHumanModel, AScriptedAnswerIsWhatThePersonKeepsTo) {
  Planned p = plan_case("test1_case1.task");
  std::string error;
  auto scene = load_scene(resolve_scene("stool"), error);
  ASSERT_TRUE(scene) << error;
  const HumanChoice* c = choice(p.human, "bring(LL)");
  ASSERT_TRUE(c);
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SimFaults f;
    f.human = p.human;
    f.script.answers["bring(LL)"] = c->planned;
    SimBackend sim(*scene, f, seed);
    exec::EventLoop loop(exec::ClockMode::virtual_time);
    ASSERT_EQ(sim.open(loop, p.plan), "");
    exec::AskPoint ask;
    ask.task = c->task;
    ask.network = c->network;
    ask.node = c->node;
    ask.chosen = c->planned;
    sim.ask(ask);
    for (const exec::Operator& op : p.plan.ops) sim.start(op, 1);
    while (auto e = loop.next()) {
      if (e->kind == exec::EventKind::world && e->world.kind == exec::WorldKind::preference) {
        EXPECT_NE(e->world.given, c->given) << "seed " << seed;
      }
    }
  }
}

TEST(SimHumanModel, ModelFilesAreCheckedInput) {
  Planned p = plan_case("test1_case1.task");
  std::string path = testing::TempDir() + "/typo_model.json";
  std::ofstream(path) << "{\"format\": \"coplan-bn-model\", \"version\": 1, \"network\": "
                         "\"Human\",\n \"nodes\": [{\"name\": \"Action\", \"probabilites\": []}]}";
  std::string error;
  EXPECT_FALSE(check_model_file(path, error));
  EXPECT_EQ(error, path +
                       ":2:31: error: nodes[0].probabilites: unknown key 'probabilites'; did "
                       "you mean 'probabilities'?");
}

}  // namespace human_test
}  // namespace coplan::sim
