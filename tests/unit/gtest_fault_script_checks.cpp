// Fault scripts and scenes are checked input: unknown keys at every level (with a "did you mean"),
// wrong types and out-of-range values are errors at their line and column; operators, agents and
// ask points a script names are checked against the plan; after a run, every entry either fired
// or is reported as never fired. Seeded, randomized mutations of valid scripts and scenes check
// these rules over many cases.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>

#include "runtime/backends/fault_script.hpp"
#include "runtime/backends/json_input.hpp"
#include "runtime/session/session.hpp"
#include "runtime/executor/file_io.hpp"
#include "runtime/sim/faults.hpp"
#include "runtime/sim/scene.hpp"

namespace coplan::backends {
namespace fault_script_checks_test {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;
const std::string kPlanFile = kSource + "/tests/data/executor/stool_test2_case1.json";

std::string slurp(const std::string& path) {
  std::string error;
  auto text = exec::read_text_file(path, error);
  EXPECT_TRUE(text) << error;
  return text.value_or("");
}

exec::Plan paper_plan() {
  std::string error;
  auto plan = exec::parse_plan(slurp(kPlanFile), error);
  EXPECT_TRUE(plan) << error;
  return plan.value_or(exec::make_empty_plan());
}

std::vector<std::string> errors_of(const std::vector<ScriptIssue>& issues) {
  std::vector<std::string> out;
  for (const ScriptIssue& i : issues) {
    if (i.error) out.push_back(i.where + ": " + i.message);
  }
  return out;
}

// ---- reading ---------------------------------------------------------------------------------

TEST(FaultScriptInput, UnknownKeysAreErrorsWithLineColumnAndASuggestion) {
  std::string error;
  EXPECT_FALSE(parse_fault_script("{\n  \"failure\": []\n}", error, "f.json"));
  EXPECT_EQ(error, "f.json:2:3: error: failure: unknown key 'failure'; did you mean 'failures'?");
  EXPECT_FALSE(parse_fault_script(
      "{\"failures\": [\n {\"operator\": \"get\",\n  \"atempts\": [1]}]}", error, "f.json"));
  EXPECT_EQ(error,
            "f.json:3:3: error: failures[0].atempts: unknown key 'atempts'; did you mean "
            "'attempts'?");
  // Far from every known key: the keys are listed instead.
  EXPECT_FALSE(parse_fault_script(R"J({"hangs": [{"operator": "get", "zzz": 1}]})J", error));
  EXPECT_EQ(error,
            "hangs[0].zzz: unknown key 'zzz' (known keys: comment, operator, variant, attempts)");
}

TEST(FaultScriptInput, WrongTypesAndRangesAreErrors) {
  std::string error;
  auto fails = [&](const std::string& text) {
    EXPECT_FALSE(parse_fault_script(text, error)) << text;
    return error;
  };
  EXPECT_EQ(fails(R"J({"late_errors": [{"on_start": "get", "delay": -1, "agent": "a"}]})J"),
            "late_errors[0].delay: expected a number >= 0, got -1");
  EXPECT_EQ(fails(R"J({"failures": [{"operator": "get", "attempts": [0]}]})J"),
            "failures[0].attempts[0]: expected a whole number from 1 to 1000000, got 0");
  EXPECT_EQ(fails(R"J({"failures": [{"operator": "get", "attempts": [1.5]}]})J"),
            "failures[0].attempts[0]: expected a whole number, got a number 1.5");
  EXPECT_EQ(fails(R"J({"late_errors": [{"on_start": "get", "on_attempt": 0, "agent": "a"}]})J"),
            "late_errors[0].on_attempt: expected a whole number from 1 to 1000000, got 0");
  EXPECT_EQ(fails(R"J({"durations": {"get": "3"}})J"),
            "durations.get: expected seconds (a number >= 0)");
  EXPECT_EQ(fails(R"J({"answers": {"bring(LL)": 1}})J"),
            "answers.bring(LL): expected an outcome (a string)");
  EXPECT_EQ(fails(R"J({"jitter": 2})J"), "jitter: expected a probability 0..1, got 2");
  EXPECT_EQ(fails(R"J({"force": [{"at": 1, "delay": 2, "agent": "a"}]})J"),
            "force[0].delay: only an event with 'on_start' has a delay and an attempt; with "
            "'at', put the time in 'at'");
  EXPECT_EQ(fails(R"J({"late_errors": [{"at": 1, "on_start": "get", "agent": "a"}]})J"),
            "late_errors[0].at: give either 'at' (seconds from the start of the run) or "
            "'on_start' (with 'delay'), not both");
  EXPECT_EQ(fails(R"J({"failures": {"operator": "get"}})J"),
            "failures: expected a list, got an object");
  // 1e999 is not a number a double holds.
  EXPECT_EQ(fails(R"J({"answer_delay": 1e999})J"),
            "fault script: not valid JSON: number overflow parsing '1e999'");
}

TEST(FaultScriptInput, DuplicateKeysAndSyntaxErrorsAreLocated) {
  std::string error;
  EXPECT_FALSE(parse_fault_script("{\"jitter\": 0.1,\n \"jitter\": 0.2}", error, "d.json"));
  EXPECT_EQ(error,
            "d.json:2:2: error: jitter: the key 'jitter' appears twice in this object (first at "
            "line 1, column 2); only one would be read: remove or rename one of them");
  EXPECT_FALSE(
      parse_fault_script("{\"failures\": [\n  {\"operator\": \"get\",}\n]}", error, "s.json"));
  EXPECT_EQ(error.rfind("s.json:2:22: error: fault script: not valid JSON: ", 0), 0u) << error;
}

TEST(FaultScriptInput, LabelsAreWrittenAsThePlanWritesThem) {
  std::string error;
  auto s = parse_fault_script(R"J({"failures": [{"operator": "get( left_arm ,CF)"}]})J", error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->failures[0].op, "get(left_arm, CF)");
  EXPECT_TRUE(check_fault_script(*s, paper_plan(), nullptr).empty());
}

// The error messages, golden: tests/data/fault_scripts/bad/NAME.json is read (as the simulator
// reads it, with the scene and the plan of tests/data/executor/stool_test2_case1.json) and the
// messages must equal NAME.expected. UPDATE_GOLDEN=1 rewrites the expectations.
std::string messages_of(const std::string& dir, const std::string& name) {
  std::string text = slurp(dir + "/" + name);
  std::string error;
  std::string display = "bad/" + name;
  auto faults = sim::parse_sim_faults(text, error, display);
  if (!faults) return error + "\n";
  // A scene the script names is relative to the script's folder, and so are model files.
  std::string scene_name = faults->scene;
  if (scene_name.find('/') != std::string::npos || scene_name.ends_with(".json")) {
    scene_name = dir + "/" + scene_name;
  }
  auto scene = sim::load_scene(sim::resolve_scene(scene_name), error);
  if (!scene) {
    std::string out = error;
    std::size_t at = out.find(dir + "/");
    if (at != std::string::npos) out.replace(at, dir.size() + 1, "bad/");
    return out + "\n";
  }
  if (!faults->human.model.empty()) faults->human.model = dir + "/" + faults->human.model;
  exec::Plan plan = paper_plan();
  auto issues = check_fault_script(faults->script, plan, nullptr);
  auto more = sim::check_sim_faults(*faults, plan, *scene, nullptr);
  issues.insert(issues.end(), more.begin(), more.end());
  std::string out;
  for (const ScriptIssue& i : issues) {
    std::string line = format_issue(display, faults->script.position(i.where), i);
    std::size_t at = line.find(dir + "/");
    if (at != std::string::npos) line.replace(at, dir.size() + 1, "bad/");
    out += line + "\n";
  }
  return out.empty() ? "(no errors)\n" : out;
}

TEST(FaultScriptInput, GoldenErrorMessages) {
  std::string dir = kSource + "/tests/data/fault_scripts/bad";
  bool update = std::getenv("UPDATE_GOLDEN") != nullptr;
  int cases = 0;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string n = e.path().filename().string();
    if (n.ends_with(".json") && !n.starts_with("_")) names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) {
    std::string got = messages_of(dir, n);
    std::string expected_path = dir + "/" + n.substr(0, n.size() - 5) + ".expected";
    if (update) {
      std::ofstream(expected_path, std::ios::binary) << got;
      continue;
    }
    EXPECT_EQ(got, slurp(expected_path)) << n;
    EXPECT_EQ(got.find("(no errors)"), std::string::npos) << n << " is not a bad script";
    ++cases;
  }
  if (update) GTEST_SKIP() << "golden files rewritten";
  EXPECT_GE(cases, 12);
}

// ---- checks against the plan -----------------------------------------------------------------

TEST(FaultScriptPlan, LabelsAgentsAndAnswersMustBeThePlans) {
  std::string error;
  auto s = parse_fault_script(R"J({
    "failures": [{"operator": "get(left_arm, L3)"}, {"operator": "gett"}, {"operator": "99"}],
    "late_errors": [{"on_start": "get(right_arm, LL)", "agent": "middle_arm",
                     "operator": "get(left_arm, CX)"}],
    "answers": {"bring(LL)": "Act"},
    "durations": {"get(left_arm,CF)": 2}})J",
                              error);
  ASSERT_TRUE(s) << error;
  auto errors = errors_of(check_fault_script(*s, paper_plan(), nullptr));
  std::vector<std::string> expected = {
      "failures[0].operator: no operator of the plan is get(left_arm, L3); did you mean "
      "'get(left_arm, CF)'?",
      "failures[1].operator: no operator of the plan is named gett; did you mean 'get'?",
      "failures[2].operator: no operator of the plan has id 99 (ids 0 to 13)",
      "late_errors[0].operator: the operator reported wrong must be one of the plan's operators, "
      "by label or id; no operator is get(left_arm, CX); did you mean 'get(left_arm, CF)'?",
      "late_errors[0].agent: 'middle_arm' is not an agent of the plan (agents: left_arm, "
      "right_arm, human)",
      "answers.bring(LL): the plan has no ask point bring(LL) (it has none)",
  };
  EXPECT_EQ(errors, expected);
}

TEST(FaultScriptPlan, ALabelARePlanCouldProduceIsAWarningWithItsReason) {
  ReplanDomain d;
  d.objects = {"left_arm", "right_arm", "human", "CF", "LL", "RL", "TO"};
  d.ops.push_back({"get", {"a", "p"}, {{"left_arm", "right_arm"}, {"CF", "LL", "RL", "TO"}}});
  std::string error;
  auto s = parse_fault_script(R"J({"failures": [{"operator": "get(left_arm, LL)"},
                                                {"operator": "get(left_arm, L3)"},
                                                {"operator": "get(human, LL)"}]})J",
                              error);
  ASSERT_TRUE(s) << error;
  auto issues = check_fault_script(*s, paper_plan(), &d);
  ASSERT_EQ(issues.size(), 3u);
  EXPECT_FALSE(issues[0].error);
  EXPECT_EQ(issues[0].message,
            "no operator of the plan is get(left_arm, LL); it can only match if a re-plan adds it "
            "(the domain's get takes these arguments)");
  EXPECT_TRUE(issues[1].error);
  EXPECT_NE(issues[1].message.find("'L3' is not an object of the domain; did you mean 'LL'?"),
            std::string::npos)
      << issues[1].message;
  EXPECT_TRUE(issues[2].error);
  EXPECT_NE(issues[2].message.find("parameter a of get takes left_arm, right_arm, not human"),
            std::string::npos)
      << issues[2].message;
}

TEST(FaultScriptPlan, TheShippedTestTwoScriptsMatchTheirPlans) {
  std::string error;
  auto s = load_fault_script(kSource + "/domains/stool/faults/test2_case1_press.json", error);
  ASSERT_TRUE(s) << error;
  EXPECT_TRUE(check_fault_script(*s, paper_plan(), nullptr).empty());
}

// ---- what fired ------------------------------------------------------------------------------

struct Ran {
  std::string trace;
  std::vector<Unfired> unfired;
  int entries = 0;
};

Ran run_scripted(const std::string& plan_text, const std::string& faults_text) {
  session::RunConfig c;
  c.plan_text = plan_text;
  c.faults_text = faults_text;
  session::SessionResult r = session::run_session(c);
  EXPECT_EQ(r.error, "");
  Ran out;
  out.trace = r.trace;
  std::string error;
  auto script = parse_fault_script(faults_text, error);
  EXPECT_TRUE(script) << error;
  if (script) out.unfired = unfired_entries(*script, run_record(r.trace), out.entries);
  return out;
}

TEST(FaultScriptFired, EntriesThatNeverFiredAreNamedWithWhy) {
  std::string faults = R"J({
    "failures": [{"operator": "get(right_arm, LL)", "attempts": [2]},
                 {"operator": "get(right_arm, RL)", "attempts": [1], "reason": "jam"}],
    "late_errors": [{"at": 900, "agent": "left_arm"},
                    {"on_start": "mount(human, TO, CF)", "on_attempt": 2, "agent": "left_arm"}],
    "durations": {"hold": 2, "take": 1}})J";
  Ran r = run_scripted(slurp(kPlanFile), faults);
  EXPECT_EQ(r.entries, 6);
  std::vector<std::string> got;
  for (const Unfired& u : r.unfired) got.push_back(u.where + ": " + u.why);
  std::vector<std::string> expected = {
      "durations.take: take never started",
      "failures[0]: no attempt of get(right_arm, LL) that started matched (attempts listed), or "
      "an earlier entry took it",
      "late_errors[0]: due at 900 s, after the run ended at 44 s",
      "late_errors[1]: attempt 2 of mount(human, TO, CF) never started",
  };
  EXPECT_EQ(got, expected);
  EXPECT_NE(r.trace.find(R"("reason":"jam")"), std::string::npos);
}

TEST(FaultScriptFired, TheShippedTestTwoCaseOneFiresWithThePlannersPlanToo) {
  // The planner's plan of domains/stool/test2_case1.task has no get(right_arm, LL) (the left
  // arm takes the legs); the script fires on the person orienting the frame in both plans.
  std::string faults = slurp(kSource + "/domains/stool/faults/test2_case1_press.json");
  for (const std::string& plan :
       {kPlanFile, kSource + "/tests/data/fault_scripts/planned_test2_case1.json"}) {
    Ran r = run_scripted(slurp(plan), faults);
    EXPECT_EQ(r.entries, 1) << plan;
    EXPECT_TRUE(r.unfired.empty()) << plan << ": " << r.unfired[0].why;
    EXPECT_NE(r.trace.find(R"("event":"error_button","agent":"left_arm","op":0)"),
              std::string::npos)
        << plan;
    EXPECT_NE(r.trace.find(R"("event":"operator_retracted","op":0)"), std::string::npos) << plan;
  }
}

// ---- randomized mutations --------------------------------------------------------------------

// Every member location of a JSON value ("failures[0].attempts"), with the value's parent.
struct Slot {
  std::string where, parent, key;  // key "" for an array element
  json::json_pointer ptr;
};

void slots_of(const json& j, const std::string& at, const json::json_pointer& ptr,
              std::vector<Slot>& out) {
  if (j.is_object()) {
    for (auto& [k, v] : j.items()) {
      std::string w = member(at, k);
      out.push_back({w, at, k, ptr / k});
      slots_of(v, w, ptr / k, out);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string w = element(at, i);
      out.push_back({w, at, "", ptr / i});
      slots_of(j[i], w, ptr / i, out);
    }
  }
}

bool ancestor_or_self(const std::string& where, const std::string& of) {
  if (where == of) return true;
  if (where.empty()) return of.find_first_of(".[") == std::string::npos;
  return of.starts_with(where) && (of[where.size()] == '.' || of[where.size()] == '[');
}

// "FILE:LINE:COL: error: WHERE: ..." -> {line, col, where}.
struct Located {
  int line = 0, col = 0;
  std::string where;
};
std::optional<Located> located(const std::string& error, const std::string& file) {
  static const std::regex re(R"(^([^:]+):(\d+):(\d+): error: ([^:]+(?:\([^)]*\))?): .+)");
  std::smatch m;
  if (!std::regex_match(error, m, re) || m[1] != file) return std::nullopt;
  return Located{std::stoi(m[2]), std::stoi(m[3]), m[4]};
}

std::string text_at(const std::string& text, int line, int col) {
  std::size_t at = 0;
  for (int l = 1; l < line && at != std::string::npos; ++l) {
    at = text.find('\n', at);
    if (at != std::string::npos) ++at;
  }
  if (at == std::string::npos) return "";
  return text.substr(at + static_cast<std::size_t>(col - 1), 40);
}

std::string typo(const std::string& key, std::mt19937_64& rng) {
  std::string k = key;
  switch (rng() % 3) {
    case 0:
      k.insert(k.begin() + static_cast<long>(rng() % (k.size() + 1)), 'x');
      break;
    case 1:
      if (k.size() > 2) {
        k.erase(k.begin() + static_cast<long>(rng() % k.size()));
        break;
      }
      [[fallthrough]];
    default:
      k += "_zq";
  }
  return k == key ? key + "q" : k;
}

json other_type(const json& v, std::mt19937_64& rng) {
  if (v.is_string()) return rng() % 2 ? json(7) : json::array();
  if (v.is_number()) return rng() % 2 ? json("7") : json(true);
  if (v.is_boolean()) return json(1);
  if (v.is_array()) return json("list");
  return json(3);
}

// A valid script for the paper's plan that uses every kind of entry.
json valid_script() {
  return json::parse(R"J({
    "comment": "every kind of entry",
    "jitter": 0.05,
    "durations": {"get": 3, "pass(right_arm, human, LL)": 2.5},
    "failures": [{"operator": "get(right_arm, RL)", "attempts": [1], "reason": "grasp-lost",
                  "after": 1.5}],
    "hangs": [{"operator": "hold", "attempts": [2]}],
    "late_errors": [{"on_start": "get(right_arm, LL)", "delay": 1, "agent": "left_arm",
                     "operator": "get(left_arm, CF)"},
                    {"at": 30, "agent": "right_arm"}],
    "feedback": [{"at": 5, "network": "robot", "node": "Action",
                  "given": {"ObjectId": "CF"}, "preferred": "HoldCenter"}],
    "force": [{"at": 7, "agent": "right_arm", "pattern": "release"}],
    "answer_delay": 1,
    "sim": {"broken": ["CF"], "notice_delay": 3,
            "vacuum_open": [{"arm": "left_arm", "on_start": "get(left_arm, CF)", "delay": 1,
                             "attempts": [1], "detected": false}],
            "kill": {"at": 500}, "failure_probability": 0.01, "grasp_miss": 0.02}})J");
}

TEST(FaultScriptRandomized, MutatedScriptsGiveALocatedErrorOrAnAccountedRun) {
  std::mt19937_64 rng(20261217);
  exec::Plan plan = paper_plan();
  std::string plan_text = slurp(kPlanFile);
  std::string error;
  auto scene = sim::load_scene(sim::resolve_scene("stool_paper"), error);
  ASSERT_TRUE(scene) << error;
  int located_errors = 0, plan_errors = 0, runs = 0;
  for (int n = 0; n < 300; ++n) {
    json j = valid_script();
    std::vector<Slot> slots;
    slots_of(j, "", json::json_pointer(), slots);
    std::erase_if(slots, [](const Slot& s) { return s.key == "comment"; });
    const Slot& s = slots[rng() % slots.size()];
    int kind = static_cast<int>(rng() % 5);
    std::string expect_where;  // the location the error must name ("" = the run must work)
    bool label_error = false;
    json& parent = s.parent.empty() ? j : j.at(s.ptr.parent_pointer());
    bool free_key = s.parent == "durations" || s.parent == "sim.broken" ||
                    s.parent.ends_with(".given");    // keys that are names, not schema
    if (kind == 0 && !s.key.empty() && !free_key) {  // rename a key
      std::string k = typo(s.key, rng);
      json v = parent[s.key];
      parent.erase(s.key);
      parent[k] = v;
      expect_where = member(s.parent, k);
    } else if (kind == 1) {  // change a value's type
      j[s.ptr] = other_type(j[s.ptr], rng);
      expect_where = s.where;
    } else if (kind == 2) {  // drop a list entry or an optional key: still valid
      if (s.key.empty()) {
        parent.erase(static_cast<std::size_t>(std::stoul(s.ptr.back())));
      } else if (parent.is_object()) {
        static const std::set<std::string> required = {"operator", "agent",     "network",
                                                       "node",     "preferred", "arm"};
        if (required.count(s.key) || s.key == "at" || s.key == "on_start") {
          parent.erase(s.key);
          expect_where = s.parent;  // missing what it needs
          bool other = (s.key == "agent" && parent.contains("operator")) ||
                       (s.key == "operator" && parent.contains("agent") &&
                        s.parent.starts_with("late_errors"));
          if (other) expect_where.clear();  // a late error needs one of the two
        } else {
          parent.erase(s.key);
        }
      }
    } else if (kind == 3) {  // an operator no entry of the plan has
      j["failures"].push_back({{"operator", "get(left_arm, Q" + std::to_string(n) + ")"}});
      label_error = true;
    } else {  // more entries naming the plan's operators, at random times and attempts
      const exec::Operator& op = plan.ops[rng() % plan.ops.size()];
      j["late_errors"].push_back({{"on_start", op.label},
                                  {"on_attempt", 1 + static_cast<int>(rng() % 2)},
                                  {"delay", static_cast<double>(rng() % 20)},
                                  {"agent", plan.agents[rng() % 2]}});
      j["failures"].push_back({{"operator", plan.ops[rng() % plan.ops.size()].label},
                               {"attempts", {1 + static_cast<int>(rng() % 3)}},
                               {"reason", "r" + std::to_string(n)}});
    }
    std::string text = j.dump(rng() % 2 ? 2 : -1);
    auto faults = sim::parse_sim_faults(text, error, "m.json");
    SCOPED_TRACE("case " + std::to_string(n) + ": " + text);
    if (!faults) {
      auto l = located(error, "m.json");
      ASSERT_TRUE(l) << error;
      ++located_errors;
      if (!expect_where.empty()) {
        EXPECT_TRUE(ancestor_or_self(l->where, expect_where))
            << error << " (expected " << expect_where << ")";
      }
      if (kind == 0 && l->where == expect_where) {
        // The position is the renamed key's.
        std::string k = expect_where.substr(expect_where.find_last_of('.') + 1);
        EXPECT_EQ(text_at(text, l->line, l->col).rfind("\"" + k + "\"", 0), 0u) << error;
        EXPECT_NE(error.find("unknown key"), std::string::npos) << error;
      }
      continue;
    }
    EXPECT_TRUE(expect_where.empty()) << "no error for a mutation at " << expect_where;
    auto issues = check_fault_script(faults->script, plan, nullptr);
    auto more = sim::check_sim_faults(*faults, plan, *scene, nullptr);
    issues.insert(issues.end(), more.begin(), more.end());
    if (!errors_of(issues).empty()) {
      EXPECT_TRUE(label_error) << errors_of(issues)[0];
      ++plan_errors;
      for (const ScriptIssue& i : issues) {
        std::string line = format_issue("m.json", faults->script.position(i.where), i);
        EXPECT_TRUE(std::regex_match(line, std::regex(R"(^m\.json:\d+:\d+: error: .+)"))) << line;
      }
      continue;
    }
    EXPECT_FALSE(label_error);
    // A run on the scripted backend: every entry fired or is reported with a reason.
    j.erase("sim");
    std::string script_text = j.dump();
    Ran r = run_scripted(plan_text, script_text);
    ++runs;
    auto again = parse_fault_script(script_text, error);
    ASSERT_TRUE(again) << error;
    EXPECT_EQ(r.entries, static_cast<int>(again->durations.size() + again->failures.size() +
                                          again->events.size() + again->answers.size()));
    std::set<std::string> unfired;
    for (const Unfired& u : r.unfired) {
      EXPECT_FALSE(u.why.empty());
      EXPECT_TRUE(again->positions.count(u.where)) << u.where;
      unfired.insert(u.where);
    }
    // What is reported as fired did happen.
    for (const ScriptedFailure& f : again->failures) {
      if (unfired.count(f.where) || f.hang) continue;
      EXPECT_NE(r.trace.find("\"reason\":\"" + f.reason + "\""), std::string::npos) << f.where;
    }
    for (const ScriptedEvent& e : again->events) {
      if (unfired.count(e.where) || e.event.kind != exec::WorldKind::error_button) continue;
      EXPECT_NE(r.trace.find("\"event\":\"error_button\""), std::string::npos) << e.where;
    }
  }
  // The mutations reach every outcome.
  EXPECT_GT(located_errors, 60);
  EXPECT_GT(plan_errors, 30);
  EXPECT_GT(runs, 60);
}

TEST(SceneInputRandomized, MutatedScenesGiveALocatedError) {
  std::mt19937_64 rng(1217);
  std::string path = sim::resolve_scene("stool");
  json base = json::parse(slurp(path));
  int errors = 0;
  for (int n = 0; n < 300; ++n) {
    json j = base;
    std::vector<Slot> slots;
    slots_of(j, "", json::json_pointer(), slots);
    const Slot& s = slots[rng() % slots.size()];
    json& parent = s.parent.empty() ? j : j.at(s.ptr.parent_pointer());
    bool free_key = s.parent == "poses" || s.parent.ends_with(".slots");
    std::string expect_where;
    if (rng() % 2 && !s.key.empty() && !free_key) {
      std::string k = typo(s.key, rng);
      json v = parent[s.key];
      parent.erase(s.key);
      parent[k] = v;
      expect_where = member(s.parent, k);
    } else {
      j[s.ptr] = other_type(j[s.ptr], rng);
      expect_where = s.where;
    }
    std::string text = j.dump(2);
    std::string error;
    SCOPED_TRACE("case " + std::to_string(n) + ": " + expect_where);
    auto scene = sim::parse_scene(text, error, "scene.json");
    ASSERT_FALSE(scene) << "no error for a mutation at " << expect_where;
    auto l = located(error, "scene.json");
    ASSERT_TRUE(l) << error;
    EXPECT_TRUE(ancestor_or_self(l->where == "scene" ? "" : l->where, expect_where))
        << error << " (expected " << expect_where << ")";
    if (l->where == expect_where && error.find("unknown key") != std::string::npos) {
      std::string k = expect_where.substr(expect_where.find_last_of('.') + 1);
      EXPECT_EQ(text_at(text, l->line, l->col).rfind("\"" + k + "\"", 0), 0u) << error;
    }
    ++errors;
  }
  EXPECT_EQ(errors, 300);
}

TEST(SceneInput, UnknownKeysInAShippedLayoutAreNamed) {
  std::string error;
  std::string text = slurp(sim::resolve_scene("stool"));
  std::size_t at = text.find("\"gripper\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 9, "\"griper\"");
  EXPECT_FALSE(sim::parse_scene(text, error, "s.json"));
  backends::TextPos pos = text_position(text, at);
  EXPECT_EQ(error, "s.json:" + std::to_string(pos.line) + ":" + std::to_string(pos.col) +
                       ": error: arms[0].griper: unknown key 'griper'; did you mean 'gripper'?");
}

}  // namespace fault_script_checks_test
}  // namespace coplan::backends
