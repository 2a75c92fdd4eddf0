// The fault campaign of the executor (docs/runtime.md, "Faults and agreement"), shared by the
// unit tests (tests/unit/gtest_executor_faults.cpp) and the benchmark (bench/bench_executor.cpp,
// BM_FaultCampaign): seeded generators of fault scripts for the stool on the scripted and the
// simulator backends, for the test domains (tests/data/domains: the chair, the kitting cell) on
// the scripted backend, and for the process backend, whose program is the including program
// itself started with COPLAN_FAULT_ROBOT=SPEC (fault_robot_main); one run through the session
// with the backend's final world captured; the invariants every run must keep (check); and a
// shrinker of fault scripts (shrink_faults). The including program must define
// COPLAN_SOURCE_DIR and link the simulator.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/backends/scripted.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/planner/replan.hpp"
#include "runtime/session/replanner.hpp"
#include "runtime/session/session.hpp"
#include "runtime/sim/backend.hpp"

namespace coplan::exec::fault_campaign {

using nlohmann::json;

inline const std::string kSource = COPLAN_SOURCE_DIR;

inline const bool kSimRegistered = [] {
  session::register_backend("sim", [](const session::RunConfig& c, std::string& error) {
    return sim::make_sim_backend(c.faults_text, c.seed, error);
  });
  return true;
}();

inline std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// --- the fake robot program of the process backend -------------------------------------------

// This test program is also the process backend's program: started with COPLAN_FAULT_ROBOT=SPEC
// (a JSON file) it speaks the protocol of docs/backends.md on stdin/stdout instead of running
// the tests, and plays a scripted world. SPEC holds the plan file ("plan"), where to write its
// world at shutdown ("world": fact -> value, with "unknown_ops" counting started operators it
// has no effects for, those added by re-planning), and its faults: "failures" and "hangs"
// ({"operator": label or name, "attempts": [..], "reason"}), "presses" (an error button on
// `agent`, naming `op` or not, when `on_start` starts its first attempt, before its answer or,
// with "after": true, after it), and "crash_at" / "garbage_at" (the k-th start message makes it
// exit with status 3 / answer a line that is not JSON). Every operator is answered at once; a
// pass to the person is answered after the executor's release, which its person asks for at
// once (a "force" message). A retraction sets its world to the executor's facts, except what the
// operators still running change.
inline int fault_robot_main(const char* spec_path) {
  json spec = json::parse(file_text(spec_path), nullptr, false);
  if (spec.is_discarded()) return 2;
  std::string error;
  auto plan = load_plan(spec.value("plan", ""), error);
  if (!plan) {
    std::cerr << "fault robot: " << error << "\n";
    return 2;
  }
  std::vector<int> world(plan->facts.size(), plan->false_value());
  for (const Atom& a : plan->initial) world[static_cast<std::size_t>(a.fact)] = a.value;
  int unknown_ops = 0;
  auto say = [](const json& j) { std::cout << j.dump() << "\n" << std::flush; };
  auto listed = [](const json& e, int attempt) {
    if (!e.contains("attempts")) return true;
    for (const json& a : e["attempts"]) {
      if (a == attempt) return true;
    }
    return false;
  };
  auto matches = [](const json& e, const json& m) {
    const std::string want = e.value("operator", e.value("on_start", ""));
    return want == "*" || want == m.value("label", "") || want == m.value("operator", "");
  };
  auto apply = [&](int id) {
    if (id < 0 || id >= static_cast<int>(plan->ops.size())) {
      ++unknown_ops;
      return;
    }
    for (const Atom& a : plan->ops[static_cast<std::size_t>(id)].effects) {
      world[static_cast<std::size_t>(a.fact)] = a.value;
    }
  };
  auto done = [&](int id, int attempt, bool ok, const std::string& reason) {
    json d = {{"type", "done"}, {"op", id}, {"attempt", attempt}, {"ok", ok}};
    if (!ok) d["reason"] = reason;
    if (ok) apply(id);
    say(d);
  };
  auto press = [&](const json& m, bool after) {
    for (const json& e : spec.value("presses", json::array())) {
      if (e.value("after", false) != after || m.value("attempt", 0) != 1 || !matches(e, m)) {
        continue;
      }
      json b = {{"type", "error_button"}, {"agent", e.at("agent")}};
      if (e.contains("op")) b["op"] = e["op"];
      say(b);
    }
  };
  say({{"type", "ready"}, {"protocol", 1}});
  const json failures = spec.value("failures", json::array());
  std::set<std::pair<int, int>> passing;  // (op, attempt) waiting for the release
  int starts = 0;
  for (std::string line; std::getline(std::cin, line);) {
    json m = json::parse(line, nullptr, false);
    if (m.is_discarded() || !m.is_object()) continue;
    const std::string type = m.value("type", "");
    if (type == "shutdown") break;
    if (type == "start") {
      ++starts;
      if (starts == spec.value("crash_at", -1)) std::_Exit(3);
      if (starts == spec.value("garbage_at", -1)) {
        std::cout << "this is not json\n" << std::flush;
        continue;
      }
      const int id = m.value("op", -1), attempt = m.value("attempt", 0);
      press(m, false);
      bool hang = false;
      for (const json& e : spec.value("hangs", json::array())) {
        hang = hang || (matches(e, m) && listed(e, attempt));
      }
      if (hang) continue;
      const json* failure = nullptr;  // into `failures`, which outlives it
      for (const json& e : failures) {
        if (!failure && matches(e, m) && listed(e, attempt)) failure = &e;
      }
      std::vector<std::string> agents = m.value("agents", std::vector<std::string>{});
      bool to_person = m.value("operator", "") == "pass" && agents.size() == 2 &&
                       plan->is_human(plan->find_agent(agents[1]));
      if (failure) {
        done(id, attempt, false, failure->value("reason", "failed"));
      } else if (to_person) {
        passing.insert({id, attempt});
        say({{"type", "force"}, {"agent", agents[0]}, {"pattern", "release"}});
      } else {
        done(id, attempt, true, "");
      }
      press(m, true);
    } else if (type == "release") {
      std::pair<int, int> key{m.value("op", -1), m.value("attempt", 0)};
      if (passing.erase(key)) done(key.first, key.second, true, "");
    } else if (type == "cancel") {
      passing.erase({m.value("op", -1), m.value("attempt", 0)});
    } else if (type == "ask") {
      say({{"type", "answer"}, {"task", m.value("task", "")}, {"value", m.value("chosen", "")}});
    } else if (type == "retract") {
      std::set<std::string> busy;
      for (const json& r : m.value("running", json::array())) {
        int id = r.get<int>();
        if (id < 0 || id >= static_cast<int>(plan->ops.size())) continue;
        for (const Atom& a : plan->ops[static_cast<std::size_t>(id)].effects) {
          busy.insert(plan->facts[static_cast<std::size_t>(a.fact)]);
        }
      }
      const json state = m.value("state", json::object());  // items() of a temporary dangles
      for (const auto& [fact, value] : state.items()) {
        int f = -1;
        for (std::size_t k = 0; k < plan->facts.size() && f < 0; ++k) {
          if (plan->facts[k] == fact) f = static_cast<int>(k);
        }
        if (f < 0 || busy.count(fact) || !value.is_string()) continue;
        for (std::size_t v = 0; v < plan->values.size(); ++v) {
          if (plan->values[v] == value.get<std::string>()) {
            world[static_cast<std::size_t>(f)] = static_cast<int>(v);
          }
        }
      }
    }
  }
  json out = {{"unknown_ops", unknown_ops}, {"facts", json::object()}};
  for (std::size_t f = 0; f < world.size(); ++f) {
    out["facts"][plan->facts[f]] = plan->values[static_cast<std::size_t>(world[f])];
  }
  std::ofstream(spec.value("world", "/dev/null")) << out.dump();
  return 0;
}

inline const bool kFaultRobot = [] {
  if (const char* spec = std::getenv("COPLAN_FAULT_ROBOT")) {
    int status = fault_robot_main(spec);
    std::cout << std::flush;
    std::_Exit(status);
  }
  return false;
}();

// --- one run through the session, with the backend's world captured at its end ---------------

// The backend's final world as fact name -> value, read when the session closes it.
class Capture : public ForwardingBackend {
 public:
  Capture(std::unique_ptr<Backend> inner, std::map<std::string, std::string>& out,
          std::vector<std::string>& facts, std::string world_file, bool& known)
      : ForwardingBackend(std::move(inner)),
        out_(out),
        facts_(facts),
        world_file_(std::move(world_file)),
        known_(known) {}
  void close() override {
    if (auto* s = dynamic_cast<sim::SimBackend*>(&inner())) {
      out_ = s->facts();
    } else if (auto* b = dynamic_cast<backends::ScriptedBackend*>(&inner())) {
      const std::vector<int>& w = b->world();
      for (std::size_t f = 0; f < w.size() && f < facts_.size(); ++f) {
        out_[facts_[f]] = values_[static_cast<std::size_t>(w[f])];
      }
    }
    ForwardingBackend::close();
    if (!world_file_.empty()) {
      // The fake robot wrote its world when it was shut down.
      json w = json::parse(file_text(world_file_), nullptr, false);
      known_ = !w.is_discarded() && w.value("unknown_ops", 1) == 0;
      if (!w.is_discarded()) {
        const json facts = w.value("facts", json::object());  // items() of a temporary dangles
        for (const auto& [fact, value] : facts.items()) {
          if (value.is_string()) out_[fact] = value.get<std::string>();
        }
      }
    }
  }
  void set_names(const Plan& plan) {
    facts_ = plan.facts;
    values_ = plan.values;
  }

 private:
  std::map<std::string, std::string>& out_;
  std::vector<std::string>& facts_;
  std::vector<std::string> values_;
  std::string world_file_;
  bool& known_;
};

struct FaultRun {
  RunResult result;
  std::string trace;
  std::string error;
  std::map<std::string, std::string> backend_world;   // fact -> value
  std::map<std::string, std::string> executor_world;  // fact -> value
  std::vector<std::string> goal;                      // facts the plan makes true at the end
  bool world_known = true;  // false: the backend's world is not known (process, re-planned)
};

struct Problem {
  std::string file;  // absolute
  std::string plan_text;
  std::string plan_file;  // the plan written out, for the fake robot
};

// A problem by its path under the source tree; a bare file name is one of domains/stool.
inline std::string problem_path(const std::string& name) {
  return kSource + (name.find('/') == std::string::npos ? "/domains/stool/" : "/") + name;
}

inline const Problem& problem(const std::string& name) {
  static std::map<std::string, Problem> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  std::string file = problem_path(name);
  auto r = planner::compile_files({file});
  if (!r.graph) std::cerr << "fault campaign: " << file << " does not compile\n";
  Problem p{file, r.graph ? ir::write_plan_graph(*r.graph) : "{}", ""};
  return cache.emplace(name, std::move(p)).first->second;
}

// A directory of its own for the files of process runs, removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static struct Dir {
    std::filesystem::path path;
    Dir() {
      path = std::filesystem::temp_directory_path() /
             ("coplan-fault-robot-" + std::to_string(::getpid()));
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  } dir;
  return dir.path;
}

// The executable of this test program, which the process backend starts as the fake robot.
inline std::string self_exe() {
  return std::filesystem::read_symlink("/proc/self/exe").string();
}

struct RunSetup {
  std::string problem;
  std::string backend = "scripted";
  bool replan = false;
  json faults = json::object();  // scripted/sim: the fault script; process: the robot's spec
  std::uint64_t seed = 1;
  bool fit = true;  // the replanner checks that a fragment fits the rest of the plan
};

inline FaultRun run_case(const RunSetup& setup) {
  const Problem& pr = problem(setup.problem);
  session::RunConfig config;
  config.plan_text = pr.plan_text;
  config.backend = setup.backend;
  config.seed = setup.seed;
  std::string world_file;
  if (setup.backend == "process") {
    static int runs = 0;
    std::string stem = (scratch_dir() / ("run" + std::to_string(++runs))).string();
    std::ofstream(stem + ".plan.json") << pr.plan_text;
    json spec = setup.faults;
    spec["plan"] = stem + ".plan.json";
    spec["world"] = world_file = stem + ".world.json";
    std::ofstream(stem + ".spec.json") << spec.dump();
    config.process_command = "env COPLAN_FAULT_ROBOT='" + stem + ".spec.json' '" + self_exe() + "'";
    config.clock = ClockMode::real_time;
    // The robot answers at once: timeouts of a tenth of the nominal duration are ample, and
    // a hang costs little wall time.
    config.options.timeout_factor = 0.1;
    config.options.min_timeout = 100'000;
  } else {
    config.faults_text = setup.faults.dump();
  }
  if (setup.replan) {
    config.options.on_exhausted = OnExhausted::replan;
    config.task_files = {pr.file};
  }
  std::unique_ptr<session::PlannerReplanner> replanner;
  if (setup.replan && !setup.fit) {
    auto files = planner::lower_files({pr.file});
    replanner = std::make_unique<session::PlannerReplanner>(std::move(files));
    replanner->set_require_fit(false);
  }
  FaultRun out;
  std::vector<std::string> names;
  Capture* capture = nullptr;
  Executor* executor = nullptr;
  auto wrap = [&](std::unique_ptr<Backend> inner) -> std::unique_ptr<Backend> {
    auto c = std::make_unique<Capture>(std::move(inner), out.backend_world, names, world_file,
                                       out.world_known);
    capture = c.get();
    return c;
  };
  auto on_executor = [&](Executor* e) {
    if (e) {
      executor = e;
      return;
    }
    // After the run, before the backend is closed: the executor's world and its names.
    const Plan& plan = executor->plan();
    for (std::size_t f = 0; f < executor->state().size(); ++f) {
      out.executor_world[plan.facts[f]] =
          plan.values[static_cast<std::size_t>(executor->state()[f])];
    }
    for (const Operator& o : plan.ops) {
      if ((o.name == "mount" || o.name == "fit") && o.params.size() >= 2) {
        out.goal.push_back((o.name == "mount" ? "mounted(" : "fitted(") + o.params[1].second + ")");
      }
    }
    capture->set_names(plan);
  };
  session::SessionResult s = session::run_session(config, replanner.get(), on_executor, wrap);
  out.error = s.error;
  out.result = s.run;
  out.trace = s.trace;
  return out;
}

inline FaultRun run_case(const std::string& file, const std::string& backend, bool replan,
                         const std::string& faults, std::uint64_t seed) {
  return run_case(RunSetup{file, backend, replan, json::parse(faults), seed});
}

// --- the invariants -----------------------------------------------------------------------------

// The reasons the case's faults can produce for an operator, and whether it loses the backend.
struct Injected {
  std::set<std::string> reasons{"timeout", "human-error"};
  bool lost = false;
};

// Returns "" when the run keeps every invariant, else what is wrong.
inline std::string check(const FaultRun& run, const Injected& injected,
                         const std::string& backend) {
  if (!run.error.empty()) return "did not start: " + run.error;
  const std::string& report = run.result.report;
  if (run.result.status == RunStatus::failed) {
    if (report.starts_with("blocked") || report.starts_with("nothing can run")) {
      return "blocked: " + report;
    }
    if (report.starts_with("backend lost (")) {
      return injected.lost ? "" : "lost a backend no fault broke: " + report;
    }
    auto open = report.find(" attempts (");
    if (open == std::string::npos || report.back() != ')') return "unexpected report: " + report;
    std::string reasons = report.substr(open + 11, report.size() - open - 12);
    std::stringstream in(reasons);
    for (std::string r; std::getline(in, r, ',');) {
      if (r.starts_with(" ")) r.erase(0, 1);
      if (!injected.reasons.count(r))
        return "failed on a reason no fault gave (" + r + "): " + report;
    }
    return "";
  }
  if (run.result.status != RunStatus::completed) return "status " + to_string(run.result.status);
  if (injected.lost && run.trace.find("\"backend_lost\"") != std::string::npos) {
    return "completed after the backend was lost";
  }
  auto in_hand = [](const std::string& fact) {
    return fact.starts_with("holding(") || fact.starts_with("has(") || fact.starts_with("carries(");
  };
  auto value_in = [](const std::map<std::string, std::string>& world, const std::string& fact) {
    auto it = world.find(fact);
    return it == world.end() ? std::string("false") : it->second;
  };
  for (const std::string& g : run.goal) {
    if (value_in(run.executor_world, g) != "true") return "completed but the executor has not " + g;
  }
  for (const auto& [fact, v] : run.executor_world) {
    if (in_hand(fact) && v == "true") return "completed but the executor still has " + fact;
  }
  if (!run.world_known) return "";
  const auto& world = run.backend_world;
  for (const std::string& g : run.goal) {
    if (value_in(world, g) != "true") return "completed but " + g + " is not true";
  }
  for (const auto& [fact, v] : world) {
    if (in_hand(fact) && v == "true") {
      auto it = run.executor_world.find(fact);
      return "completed but " + fact + " in the " + backend +
             " world (executor: " + (it == run.executor_world.end() ? "-" : it->second) + ")";
    }
  }
  for (const auto& [fact, v] : world) {
    auto it = run.executor_world.find(fact);
    std::string mine = it == run.executor_world.end() ? "false" : it->second;
    if (backend == "sim" && fact.starts_with("position(")) {
      if (mine != v) return "position differs: " + fact + " executor " + mine + ", sim " + v;
      continue;
    }
    if (mine != v) return "worlds differ: " + fact + " executor " + mine + ", backend " + v;
  }
  return "";
}

// --- generated fault scripts ----------------------------------------------------------------

struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
  }
  bool chance(double p) { return uniform(0, 1) < p; }
};

struct Case {
  std::string problem;
  std::string backend;
  bool replan = false;
  std::uint64_t seed = 1;
  json faults;
};

inline const std::vector<std::string> kProblems = {"test1_case1.task", "test1_case2.task",
                                                   "test2_case1.task", "test2_case2.task"};

inline Case generate(std::uint64_t seed) {
  Rng rng{seed * 0xA24BAED4963EE407ULL + 1};
  Case c;
  c.seed = seed;
  c.problem = kProblems[static_cast<std::size_t>(rng.below(4))];
  c.backend = rng.chance(0.5) ? "sim" : "scripted";
  c.replan = rng.chance(0.5);
  std::string error;
  auto plan = parse_plan(problem(c.problem).plan_text, error);
  std::vector<std::string> labels, robot_labels;
  for (const Operator& o : plan->ops) {
    labels.push_back(o.label);
    if (!plan->is_human(o.agents.front())) robot_labels.push_back(o.label);
  }
  auto pick = [&](const std::vector<std::string>& from) {
    return from[static_cast<std::size_t>(rng.below(static_cast<int>(from.size())))];
  };
  auto attempts = [&] {
    json a = json::array();
    for (int k = 1; k <= 3; ++k) {
      if (rng.chance(0.5)) a.push_back(k);
    }
    if (a.empty()) a.push_back(1 + rng.below(3));
    return a;
  };
  const char* reasons[] = {"grasp-lost", "ik-failed", "grasp-missed"};
  json f = json::object();
  int failures = rng.below(3);
  for (int i = 0; i < failures; ++i) {
    json e = {{"operator", pick(robot_labels)}, {"reason", reasons[rng.below(3)]}};
    if (rng.chance(0.8)) e["attempts"] = attempts();
    if (rng.chance(0.3)) e["after"] = rng.uniform(0.2, 2.0);
    f["failures"].push_back(e);
  }
  if (rng.chance(0.3)) {
    json a = json::array({1});
    if (rng.chance(0.3)) a.push_back(2);
    f["hangs"].push_back({{"operator", pick(labels)}, {"attempts", a}});
  }
  int presses = rng.below(3);
  const char* arms[] = {"left_arm", "right_arm"};
  for (int i = 0; i < presses; ++i) {
    json e = {{"agent", arms[rng.below(2)]}};
    if (rng.chance(0.6)) {
      e["on_start"] = pick(labels);
      e["delay"] = rng.uniform(0.0, 8.0);
    } else {
      e["at"] = rng.uniform(0.0, 60.0);
    }
    if (rng.chance(0.5)) e["operator"] = pick(robot_labels);
    f["late_errors"].push_back(e);
  }
  if (c.backend == "sim" && rng.chance(0.3)) {
    const char* parts[] = {"CF", "LL", "RL", "TO"};
    f["sim"]["broken"].push_back(parts[rng.below(4)]);
  }
  // The vacuum gripper (the left arm's) opens while an operator of it runs: noticed, it fails
  // that operator with grasp-lost; unnoticed, the person presses the button.
  if (c.backend == "sim" && rng.chance(0.25)) {
    std::vector<std::string> left;
    for (const Operator& o : plan->ops) {
      if (plan->agents[static_cast<std::size_t>(o.agents.front())] == "left_arm") {
        left.push_back(o.label);
      }
    }
    if (!left.empty()) {
      f["sim"]["vacuum_open"].push_back({{"arm", "left_arm"},
                                         {"on_start", pick(left)},
                                         {"delay", rng.uniform(0.0, 6.0)},
                                         {"detected", rng.chance(0.6)}});
    }
  }
  c.faults = f;
  return c;
}

// The test domains: the chair's two problems and the kitting cell, on the scripted backend.
inline const std::vector<std::string> kDomainProblems = {
    "tests/data/domains/chair/all_on_table.task", "tests/data/domains/chair/mixed.task",
    "tests/data/domains/kitting/shelves.task"};

struct PlanNames {
  std::vector<std::string> labels, robot_labels, robots;
  std::map<std::string, int> ids;
};

inline PlanNames names_of(const std::string& name) {
  std::string error;
  auto plan = parse_plan(problem(name).plan_text, error);
  PlanNames n;
  for (const Operator& o : plan->ops) {
    n.labels.push_back(o.label);
    n.ids[o.label] = o.id;
    if (!plan->is_human(o.agents.front())) n.robot_labels.push_back(o.label);
  }
  for (std::size_t a = 0; a < plan->agents.size(); ++a) {
    if (!plan->is_human(static_cast<int>(a))) n.robots.push_back(plan->agents[a]);
  }
  return n;
}

template <typename T>
const T& pick_from(Rng& rng, const std::vector<T>& from) {
  return from[static_cast<std::size_t>(rng.below(static_cast<int>(from.size())))];
}

inline json attempts_of(Rng& rng) {
  json a = json::array();
  for (int k = 1; k <= 3; ++k) {
    if (rng.chance(0.5)) a.push_back(k);
  }
  if (a.empty()) a.push_back(1 + rng.below(3));
  return a;
}

inline const char* const kReasons[] = {"grasp-lost", "ik-failed", "grasp-missed"};

inline Case generate_domain(std::uint64_t seed) {
  Rng rng{seed * 0x9FB21C651E98DF25ULL + 7};
  Case c;
  c.seed = seed;
  c.problem = pick_from(rng, kDomainProblems);
  c.backend = "scripted";
  c.replan = rng.chance(0.5);
  PlanNames n = names_of(c.problem);
  json f = json::object();
  for (int i = 0, k = rng.below(3); i < k; ++i) {
    json e = {{"operator", pick_from(rng, n.robot_labels)}, {"reason", kReasons[rng.below(3)]}};
    if (rng.chance(0.8)) e["attempts"] = attempts_of(rng);
    if (rng.chance(0.3)) e["after"] = rng.uniform(0.2, 2.0);
    f["failures"].push_back(e);
  }
  if (rng.chance(0.3)) {
    json a = json::array({1});
    if (rng.chance(0.3)) a.push_back(2);
    f["hangs"].push_back({{"operator", pick_from(rng, n.labels)}, {"attempts", a}});
  }
  for (int i = 0, k = rng.below(3); i < k; ++i) {
    json e = {{"agent", pick_from(rng, n.robots)}};
    if (rng.chance(0.6)) {
      e["on_start"] = pick_from(rng, n.labels);
      e["delay"] = rng.uniform(0.0, 8.0);
    } else {
      e["at"] = rng.uniform(0.0, 60.0);
    }
    if (rng.chance(0.5)) e["operator"] = pick_from(rng, n.robot_labels);
    f["late_errors"].push_back(e);
  }
  c.faults = f;
  return c;
}

// The process backend: every problem, the fake robot's spec (fault_robot_main) as the faults.
inline Case generate_process(std::uint64_t seed) {
  Rng rng{seed * 0xD1B54A32D192ED03ULL + 3};
  Case c;
  c.seed = seed;
  std::vector<std::string> all = kProblems;
  all.insert(all.end(), kDomainProblems.begin(), kDomainProblems.end());
  c.problem = pick_from(rng, all);
  c.backend = "process";
  c.replan = rng.chance(0.5);
  PlanNames n = names_of(c.problem);
  json f = json::object();
  for (int i = 0, k = rng.below(3); i < k; ++i) {
    json e = {{"operator", pick_from(rng, n.robot_labels)}, {"reason", kReasons[rng.below(3)]}};
    if (rng.chance(0.8)) e["attempts"] = attempts_of(rng);
    f["failures"].push_back(e);
  }
  if (rng.chance(0.2)) {
    f["hangs"].push_back({{"operator", pick_from(rng, n.labels)}, {"attempts", json::array({1})}});
  }
  for (int i = 0, k = rng.below(3); i < k; ++i) {
    json e = {{"agent", pick_from(rng, n.robots)},
              {"on_start", pick_from(rng, n.labels)},
              {"after", rng.chance(0.5)}};
    if (rng.chance(0.5)) e["op"] = n.ids[pick_from(rng, n.robot_labels)];
    f["presses"].push_back(e);
  }
  int starts = static_cast<int>(n.labels.size()) + 3;
  if (rng.chance(0.2)) f["crash_at"] = 1 + rng.below(starts);
  if (rng.chance(0.2)) f["garbage_at"] = 1 + rng.below(starts);
  c.faults = f;
  return c;
}

inline Injected injected_of(const Case& c) {
  Injected in;
  for (const json& e : c.faults.value("failures", json::array())) {
    in.reasons.insert(e.value("reason", ""));
  }
  // The simulator's vacuum opening, noticed, fails the operator that holds the part; unnoticed,
  // the arm carries on empty and its next operator with the part finds it not holding; before
  // the person's pull, it leaves nothing to take.
  if (c.faults.contains("sim") && c.faults["sim"].contains("vacuum_open")) {
    in.reasons.insert({"grasp-lost", "not-taken"});
    for (const json& v : c.faults["sim"]["vacuum_open"]) {
      if (!v.value("detected", true)) in.reasons.insert("not-holding");
    }
  }
  in.lost = c.faults.contains("crash_at") || c.faults.contains("garbage_at") ||
            (c.faults.contains("sim") && c.faults["sim"].contains("kill"));
  return in;
}

inline std::string describe(const Case& c) {
  json j = {{"problem", c.problem},
            {"backend", c.backend},
            {"replan", c.replan},
            {"seed", c.seed},
            {"faults", c.faults}};
  return j.dump();
}

inline RunSetup setup_of(const Case& c, bool fit = true) {
  return RunSetup{c.problem, c.backend, c.replan, c.faults, c.seed, fit};
}

inline std::string outcome_of(const FaultRun& run) {
  if (run.result.status == RunStatus::completed) return "completed";
  const std::string& r = run.result.report;
  if (r.starts_with("operator")) return "failed: attempts exhausted";
  if (r.starts_with("backend lost")) return "failed: backend lost";
  return "failed: " + r.substr(0, 20);
}

inline std::string run_and_check(const Case& c, bool twice, std::string* outcome = nullptr,
                                 bool fit = true) {
  FaultRun run = run_case(setup_of(c, fit));
  std::string why = check(run, injected_of(c), c.backend);
  if (outcome) *outcome = outcome_of(run);
  // Traces replay byte for byte on the virtual clock; the process backend runs on the real one.
  if (why.empty() && twice && c.backend != "process") {
    FaultRun again = run_case(setup_of(c, fit));
    if (again.trace != run.trace) why = "the same seed gave another trace";
  }
  return why;
}

// --- shrinking -----------------------------------------------------------------------------

// Shrinks a fault script to a minimal one for which `fails` still holds: removes whole keys and
// entries, then fields of entries and elements of their arrays (outermost first), then rounds
// times to a tenth of a second, again and again until no such step keeps the failure.
inline json shrink_faults(json faults, const std::function<bool(const json&)>& fails) {
  std::function<void(const json&, const json::json_pointer&, std::vector<json::json_pointer>&)>
      paths =
          [&](const json& j, const json::json_pointer& at, std::vector<json::json_pointer>& out) {
            if (j.is_object()) {
              for (const auto& [k, v] : j.items()) out.push_back(at / k);
              for (const auto& [k, v] : j.items()) paths(v, at / k, out);
            } else if (j.is_array()) {
              for (std::size_t i = j.size(); i-- > 0;) out.push_back(at / i);
              for (std::size_t i = 0; i < j.size(); ++i) paths(j[i], at / i, out);
            }
          };
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<json::json_pointer> all;
    paths(faults, json::json_pointer(), all);
    for (const auto& p : all) {
      json t = faults;
      json& parent = t.at(p.parent_pointer());
      if (parent.is_object()) {
        parent.erase(p.back());
      } else {
        parent.erase(static_cast<std::size_t>(std::stoul(p.back())));
      }
      if (fails(t)) {
        faults = std::move(t);
        changed = true;
        break;
      }
    }
    if (changed) continue;
    for (const auto& p : all) {
      const json& v = faults.at(p);
      if (!v.is_number_float()) continue;
      double r = std::round(v.get<double>() * 10) / 10;
      if (r == v.get<double>()) continue;
      json t = faults;
      t.at(p) = r;
      if (fails(t)) {
        faults = std::move(t);
        changed = true;
        break;
      }
    }
  }
  return faults;
}

// What a kept case shows: the operators retracted and why, the presses' targets, the
// re-plannings, and the end. A shrunk script must still show all of it.
inline std::set<std::string> signature(const FaultRun& run) {
  std::set<std::string> out;
  std::istringstream in(run.trace);
  for (std::string l; std::getline(in, l);) {
    json j = json::parse(l, nullptr, false);
    std::string e = j.value("event", "");
    if (e == "operator_retracted")
      out.insert("retracted " + j.value("label", "") + ": " + j.value("why", ""));
    if (e == "error_button") out.insert("press on " + std::to_string(j.value("op", -1)));
    if (e == "replanned") out.insert("replanned " + j.value("task", ""));
  }
  out.insert("status " + to_string(run.result.status));
  return out;
}

inline Case case_of(const json& j) {
  Case c;
  c.problem = j.at("problem");
  c.backend = j.at("backend");
  c.replan = j.value("replan", false);
  c.seed = j.value("seed", 1);
  c.faults = j.at("faults");
  return c;
}

// Runs cases first .. first + n - 1 of a generator and counts the outcomes per backend (and
// domain), and the violations with the first few described.
struct Tally {
  int cases = 0;
  int violations = 0;
  std::map<std::string, int> outcomes;
  std::vector<std::string> first_violations;
  std::map<int, std::string> violating;  // case -> what broke
};

inline void run_cases(Case (*gen)(std::uint64_t), int first, int n, Tally& t) {
  for (int i = first; i < first + n; ++i) {
    Case c = gen(static_cast<std::uint64_t>(i) + 1);
    std::string outcome;
    std::string why = run_and_check(c, i % 8 == 0, &outcome);
    std::string where = c.backend + (c.replan ? "+replan " : " ");
    if (!c.problem.starts_with("test")) {
      where = std::filesystem::path(c.problem).stem().string() + " " + where;
    }
    ++t.cases;
    ++t.outcomes[where + outcome];
    if (!why.empty()) {
      ++t.violations;
      t.violating[i] = why;
      if (t.first_violations.size() < 5) {
        t.first_violations.push_back(why + "\n  case " + std::to_string(i) + " " + describe(c));
      }
    }
  }
}

}  // namespace coplan::exec::fault_campaign
