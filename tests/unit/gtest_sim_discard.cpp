// Broken parts on the simulator (docs/simulator.md, "Broken parts, the discard bin and spares"):
// the person puts a broken piece into the discard bin, the part's next spare lies on its slot of
// the place the part started at, the retried get fetches it, and a part with no spare left
// cannot be fetched again (the run fails and says so). Scene files declare the spares; bad
// spare entries are errors with their location. DiscardInvariants checks the rules over
// generated cases (problems, broken parts, spare counts, notice delays, seeds);
// COPLAN_DISCARD_CASES=N runs N of them instead of the suite's 200.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/sim/backend.hpp"
#include "runtime/sim/scene.hpp"
#include "runtime/sim/world.hpp"

namespace coplan::sim::discard_tests {
namespace {

using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

exec::Plan plan_of(const std::string& problem, int plans = 1) {
  planner::PlanOptions o;
  o.plans = plans;
  auto r = planner::compile_files({kSource + "/domains/stool/" + problem}, o);
  EXPECT_TRUE(r.graph) << problem;
  std::string error;
  auto plan = exec::parse_plan(r.graph ? ir::write_plan_graph(*r.graph) : "{}", error);
  EXPECT_TRUE(plan) << error;
  return plan ? *plan : exec::Plan{};
}

struct SimRun {
  exec::RunResult result;
  std::string trace;
  World world;
  std::map<std::string, std::string> facts;
};

// The scene as JSON text with `edit` applied, given to the backend as a file path.
std::string scene_file(const std::string& name, const std::function<void(json&)>& edit) {
  json j = json::parse(file_text(kSource + "/stdlib/scenes/" + name + ".json"));
  edit(j);
  std::string path = testing::TempDir() + "/discard_scene_" + name + ".json";
  std::ofstream(path) << j.dump(1);
  return path;
}

SimRun run_sim(const exec::Plan& plan, const json& faults, std::uint64_t seed = 1) {
  std::string error;
  auto backend = make_sim_backend(faults.dump(), seed, error);
  EXPECT_TRUE(backend) << error;
  SimRun out;
  if (!backend) return out;
  auto* sim = static_cast<SimBackend*>(backend.get());
  exec::EventLoop loop(exec::ClockMode::virtual_time);
  EXPECT_EQ(backend->open(loop, plan), "");
  exec::Trace trace;
  exec::Executor executor(plan, *backend, loop, trace, exec::ExecutorOptions{});
  out.result = executor.run();
  out.trace = trace.text();
  out.world = sim->world();
  out.facts = sim->facts();
  backend->close();
  return out;
}

// --- the scene's spares ----------------------------------------------------------------------

TEST(SimDiscardScene, SparesAndTheBinAreRead) {
  std::string error;
  auto s = load_scene(resolve_scene("stool_paper"), error);
  ASSERT_TRUE(s) << error;
  const PartSpec* cf = s->part("CF");
  ASSERT_TRUE(cf);
  ASSERT_EQ(cf->spares.size(), 1u);
  EXPECT_EQ(cf->marker_of(0), 11);
  EXPECT_EQ(cf->marker_of(1), 21);
  // The spare frame has a table slot of its own; its workspace slot is the frame's.
  EXPECT_NE(*cf->slot(1, "table"), *cf->slot(0, "table"));
  EXPECT_EQ(*cf->slot(1, "workspace"), *cf->slot(0, "workspace"));
  EXPECT_EQ(cf->slot(1, "shelf"), nullptr);
  const PartSpec* ll = s->part("LL");
  ASSERT_EQ(ll->spares.size(), 1u);
  EXPECT_EQ(*ll->slot(1, "table"), *ll->slot(0, "table"));  // no slots: where the leg started
  EXPECT_NEAR(s->bin.y(), 0.60, 1e-12);
}

TEST(SimDiscardScene, BadSparesAreErrorsWithTheirLocation) {
  std::string base = file_text(kSource + "/stdlib/scenes/stool_paper.json");
  auto error_of = [&](const std::string& from, const std::string& to) {
    std::string text = base;
    std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at == std::string::npos) return std::string();
    text.replace(at, from.size(), to);
    std::string error;
    EXPECT_FALSE(parse_scene(text, error, "s.json")) << to;
    return error;
  };
  std::string e = error_of(R"("spares": [{"marker": 22}])", R"("spares": [{"marke": 22}])");
  EXPECT_NE(e.find("s.json:"), std::string::npos) << e;
  EXPECT_NE(e.find("parts[1].spares[0].marke: unknown key 'marke'; did you mean 'marker'?"),
            std::string::npos)
      << e;
  e = error_of(R"("spares": [{"marker": 22}])", R"("spares": [{"marker": 11}])");
  EXPECT_NE(e.find("parts[1].spares[0].marker: duplicate marker"), std::string::npos) << e;
  e = error_of(R"("spares": [{"marker": 22}])",
               R"("spares": [{"marker": 22, "slots": {"shelf": [0, 0, 0]}}])");
  EXPECT_NE(e.find("parts[1].spares[0].slots.shelf: the part has no slot 'shelf'"),
            std::string::npos)
      << e;
  e = error_of(R"("spares": [{"marker": 22}])", R"("spares": {"marker": 22})");
  EXPECT_NE(e.find("parts[1].spares: expected a list"), std::string::npos) << e;
  e = error_of(R"("bin": [1.20, 0.60, -0.40])", R"("bin": [1.20, 0.60])");
  EXPECT_NE(e.find("bin: expected [x, y, z]"), std::string::npos) << e;
}

// --- the world's rule ------------------------------------------------------------------------

TEST(SimDiscardWorld, TheNextSpareLiesWhereThePartStartedUntilNoneIsLeft) {
  PartSpec spec;
  spec.id = "CF";
  spec.marker = 11;
  spec.slots["table"] = {0.5, 0.1, -0.15};
  spec.slots["workspace"] = {0.7, 0.0, -0.15};
  spec.spares.push_back({21, {{"table", {0.5, 0.0, -0.15}}}});
  World w;
  PartState p;
  p.id = "CF";
  p.marker = 11;
  p.origin = "table";
  p.holder = Holder::arm;
  p.by = "left_arm";
  p.held = true;
  p.broken = true;
  p.grasp_arm = "left_arm";
  p.grasp_op = 0;
  w.parts["CF"] = p;
  PartState& cf = w.parts["CF"];
  ASSERT_TRUE(w.discard(cf, spec));
  ASSERT_EQ(w.bin.size(), 1u);
  EXPECT_EQ(w.bin[0].marker, 11);
  EXPECT_EQ(w.bin[0].holder, Holder::discarded);
  EXPECT_TRUE(w.bin[0].broken);
  EXPECT_EQ(cf.piece, 1);
  EXPECT_EQ(cf.marker, 21);
  EXPECT_EQ(cf.holder, Holder::slot);
  EXPECT_EQ(cf.place, "table");
  EXPECT_FALSE(cf.broken || cf.held);
  EXPECT_EQ(cf.grasp_op, -1);
  EXPECT_EQ(w.held_by("left_arm"), nullptr);  // the arm no longer holds anything
  // The spare turns out bad as well: none is left.
  cf.broken = true;
  EXPECT_FALSE(w.discard(cf, spec));
  EXPECT_EQ(w.bin.size(), 2u);
  EXPECT_EQ(w.bin[1].marker, 21);
  EXPECT_EQ(cf.holder, Holder::discarded);
}

// --- end to end on the executor --------------------------------------------------------------

json case1_faults() {
  return json::parse(file_text(kSource + "/domains/stool/faults/test2_case1.json"));
}

TEST(SimDiscard, TestTwoCaseOneTheBrokenFrameEndsInTheBinAndTheSpareInTheStool) {
  exec::Plan plan = plan_of("test2_case1.task");
  SimRun r = run_sim(plan, case1_faults());
  ASSERT_EQ(r.result.status, exec::RunStatus::completed) << r.result.report << "\n" << r.trace;
  ASSERT_EQ(r.world.bin.size(), 1u);
  EXPECT_EQ(r.world.bin[0].id, "CF");
  EXPECT_EQ(r.world.bin[0].marker, 11);
  EXPECT_EQ(r.world.bin[0].holder, Holder::discarded);
  const PartState& cf = r.world.parts.at("CF");
  EXPECT_EQ(cf.marker, 21);  // the spare is the stool's frame
  EXPECT_EQ(cf.holder, Holder::slot);
  EXPECT_EQ(cf.place, "workspace");  // released in the workspace with everything on it
  for (const char* p : {"LL", "RL", "TO"}) {
    EXPECT_EQ(r.world.parts.at(p).holder, Holder::mounted) << p;
    EXPECT_EQ(r.world.parts.at(p).piece, 0) << p;
  }
  EXPECT_EQ(r.facts["position(CF)"], "workspace");
  EXPECT_EQ(r.facts["hand_empty(left_arm)"], "true");
  EXPECT_EQ(r.facts["hand_empty(right_arm)"], "true");
  EXPECT_NE(r.trace.find("the person puts the broken CF (marker 11) in the discard bin; its "
                         "spare (marker 21) lies on the table"),
            std::string::npos)
      << r.trace;
}

TEST(SimDiscard, WithoutASpareTheFrameCannotBeFetchedAgainAndTheRunSaysSo) {
  exec::Plan plan = plan_of("test2_case1.task");
  json f = case1_faults();
  f["sim"]["scene"] = scene_file("stool_paper", [](json& s) { s["parts"][0].erase("spares"); });
  SimRun r = run_sim(plan, f);
  EXPECT_EQ(r.result.status, exec::RunStatus::failed) << r.trace;
  EXPECT_NE(r.result.report.find("get(left_arm, CF)"), std::string::npos) << r.result.report;
  EXPECT_NE(r.result.report.find("no-spare"), std::string::npos) << r.result.report;
  ASSERT_EQ(r.world.bin.size(), 1u);
  EXPECT_EQ(r.world.parts.at("CF").holder, Holder::discarded);  // not back on the table
  EXPECT_EQ(r.facts["loose(CF)"], "false");
  EXPECT_EQ(r.facts["mounted(CF)"], "false");
  EXPECT_NE(r.trace.find("no spare of CF is left"), std::string::npos);
}

TEST(SimDiscard, APartThePersonTookThemselvesTheyReplaceThemselves) {
  // Test 1 CASE II: the legs lie in the person's workspace and they take them. A broken left
  // leg goes into the bin and they take its spare, which lies where the leg lay; nobody
  // presses a button, nothing is retracted.
  exec::Plan plan = plan_of("test1_case2.task");
  SimRun r = run_sim(plan, json{{"sim", {{"broken", {"LL"}}}}});
  ASSERT_EQ(r.result.status, exec::RunStatus::completed) << r.result.report << "\n" << r.trace;
  EXPECT_EQ(r.trace.find("\"error_button\""), std::string::npos) << r.trace;
  ASSERT_EQ(r.world.bin.size(), 1u);
  EXPECT_EQ(r.world.bin[0].marker, 12);
  EXPECT_EQ(r.world.parts.at("LL").marker, 22);
  EXPECT_EQ(r.world.parts.at("LL").holder, Holder::mounted);
  EXPECT_NE(r.trace.find("the person takes it and carries on"), std::string::npos);
}

// --- generated cases -------------------------------------------------------------------------

struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    s += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
};

// What must hold whatever breaks: every discarded piece is in the bin and nowhere else; markers
// stay unique; a piece in the bin was broken; a completed run has every part's piece good, the
// legs and the top mounted and nothing left in a gripper or the person's hands; a failed run
// names the part none of whose pieces is left.
std::string check_invariants(const SimRun& r, const std::set<std::string>& broken,
                             const std::map<std::string, int>& spares) {
  std::set<int> markers;
  for (const PartState& b : r.world.bin) {
    if (b.holder != Holder::discarded) return "a piece in the bin is not discarded";
    if (!b.broken) return "a good piece of " + b.id + " was discarded";
    if (!broken.count(b.id)) return b.id + " was discarded but not broken";
    if (!markers.insert(b.marker).second) return "marker " + std::to_string(b.marker) + " twice";
  }
  for (const auto& [id, p] : r.world.parts) {
    if (p.holder != Holder::discarded && !markers.insert(p.marker).second) {
      return "the piece of " + id + " is also in the bin";
    }
    int thrown = 0;
    for (const PartState& b : r.world.bin) thrown += b.id == id;
    if (thrown > spares.at(id) + 1) return id + ": more pieces discarded than it had";
    if (p.holder == Holder::discarded && thrown != spares.at(id) + 1) {
      return id + " is gone with spares left";
    }
  }
  if (r.result.status == exec::RunStatus::completed) {
    for (const auto& [id, p] : r.world.parts) {
      if (p.broken && p.holder == Holder::mounted) return "a broken " + id + " is in the stool";
      if (p.holder == Holder::discarded) return "completed without any " + id;
      if (p.holder == Holder::arm || p.holder == Holder::human) {
        return "completed with " + id + " still held";
      }
      if (id != "CF" && p.holder != Holder::mounted) return "completed but " + id + " not mounted";
    }
  } else {
    bool gone = false;
    for (const auto& [id, p] : r.world.parts) gone = gone || p.holder == Holder::discarded;
    if (!gone) return "failed with every part at hand: " + r.result.report;
    if (r.result.report.find("no-spare") == std::string::npos) {
      return "the report does not say why: " + r.result.report;
    }
  }
  return "";
}

TEST(SimDiscard, DiscardInvariants) {
  int cases = 200;
  if (const char* n = std::getenv("COPLAN_DISCARD_CASES")) cases = std::max(1, std::atoi(n));
  const std::vector<std::pair<std::string, int>> problems = {{"test1_case1.task", 1},
                                                             {"test1_case2.task", 1},
                                                             {"test2_case1.task", 1},
                                                             {"test2_case2.task", 1}};
  std::vector<exec::Plan> plans;
  for (const auto& [problem, n] : problems) plans.push_back(plan_of(problem, n));
  const std::vector<std::string> parts = {"CF", "LL", "RL", "TO"};
  std::map<std::string, std::string> scenes;
  std::map<std::string, int> completed;
  Rng rng{20261217};
  for (int c = 0; c < cases; ++c) {
    std::size_t pi = static_cast<std::size_t>(rng.below(4));
    std::string scene = pi == 2 ? "stool_paper" : "stool";
    std::set<std::string> broken;
    for (const std::string& p : parts) {
      if (rng.below(3) == 0) broken.insert(p);
    }
    std::map<std::string, int> spares;
    for (const std::string& p : parts) spares[p] = rng.below(3);  // 0, 1 or 2 spares
    double notice = 0.1 * rng.below(60);
    std::uint64_t seed = rng.next() % 1000;
    std::string path = scene_file(scene, [&](json& s) {
      for (json& part : s["parts"]) {
        std::string id = part["id"].get<std::string>();
        json list = json::array();
        for (int k = 1; k <= spares[id]; ++k) {
          list.push_back({{"marker", part["marker"].get<int>() + 10 * k}});
        }
        part["spares"] = list;
      }
    });
    json f = {{"sim",
               {{"scene", path},
                {"broken", json(std::vector<std::string>(broken.begin(), broken.end()))},
                {"notice_delay", notice}}}};
    SimRun r = run_sim(plans[pi], f, seed);
    std::string why = check_invariants(r, broken, spares);
    ASSERT_EQ(why, "") << "case " << c << ": " << problems[pi].first << " " << f.dump() << " seed "
                       << seed << "\n"
                       << r.trace;
    completed[problems[pi].first] += r.result.status == exec::RunStatus::completed;
  }
  // The cases are not all failures: broken parts with spares complete on every problem.
  for (const auto& [problem, n] : problems) EXPECT_GT(completed[problem], 0) << problem;
}

}  // namespace
}  // namespace coplan::sim::discard_tests
