#include "runtime/sim/faults.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "runtime/executor/trace.hpp"
#include "runtime/sim/input_error.hpp"

namespace coplan::sim {

using backends::array_value;
using backends::attempt_list;
using backends::bool_value;
using backends::check_keys;
using backends::element;
using backends::fraction;
using backends::member;
using backends::non_negative;
using backends::string_value;
using nlohmann::json;

namespace {

VacuumOpen read_vacuum(const json& j, const std::string& at) {
  check_keys(j, at, {"comment", "arm", "at", "on_start", "delay", "attempts", "detected"});
  VacuumOpen v;
  v.where = at;
  v.arm = string_value(j, "arm", at);
  v.at = non_negative(j, "at", at, -1);
  v.delay = non_negative(j, "delay", at, 0);
  v.on_start = backends::canonical_label(string_value(j, "on_start", at, ""));
  v.attempts = attempt_list(j, "attempts", at);
  v.detected = bool_value(j, "detected", at, true);
  bool has_at = j.contains("at"), has_start = j.contains("on_start");
  if (!has_at && !has_start) throw InputError(at, "needs 'at' or 'on_start'");
  if (has_at && has_start) {
    throw InputError(member(at, "at"), "give either 'at' or 'on_start' (with 'delay'), not both");
  }
  if (has_at && (j.contains("delay") || j.contains("attempts"))) {
    throw InputError(member(at, j.contains("delay") ? "delay" : "attempts"),
                     "only an opening with 'on_start' has a delay and attempts");
  }
  return v;
}

void read_sim(const json& j, SimFaults& f) {
  check_keys(j, "sim",
             {"comment", "scene", "broken", "vacuum_open", "kill", "failure_probability",
              "grasp_miss", "notice_delay", "human"});
  f.scene = string_value(j, "scene", "sim", "stool");
  f.scene_given = j.contains("scene");
  if (f.scene.empty()) throw InputError("sim.scene", "expected a scene name or a path");
  const json& vacuum = array_value(j, "vacuum_open", "sim");
  for (std::size_t i = 0; i < vacuum.size(); ++i) {
    f.vacuum.push_back(read_vacuum(vacuum[i], element("sim.vacuum_open", i)));
  }
  const json& broken = array_value(j, "broken", "sim");
  for (std::size_t i = 0; i < broken.size(); ++i) {
    if (!broken[i].is_string()) {
      throw InputError(element("sim.broken", i), "expected a part id (a string)");
    }
    if (!f.broken.insert(broken[i].get<std::string>()).second) {
      throw InputError(element("sim.broken", i), "part listed twice");
    }
    f.broken_list.push_back(broken[i].get<std::string>());
  }
  if (j.contains("kill")) {
    check_keys(j["kill"], "sim.kill", {"comment", "at"});
    if (!j["kill"].contains("at")) throw InputError("sim.kill", "missing 'at'");
    f.kill_at = non_negative(j["kill"], "at", "sim.kill", -1);
  }
  f.failure_probability = fraction(j, "failure_probability", "sim", 0);
  if (j.contains("grasp_miss")) f.grasp_miss = fraction(j, "grasp_miss", "sim", 0);
  if (j.contains("notice_delay")) f.notice_delay = non_negative(j, "notice_delay", "sim", 0);
  if (j.contains("human")) f.human = read_human_model(j["human"], "sim.human");
}

}  // namespace

std::optional<SimFaults> parse_sim_faults(std::string_view text, std::string& error,
                                          const std::string& file) {
  SimFaults f;
  if (text.empty()) return f;
  bool ok = backends::read_json_input(
      text, file, "fault script",
      [&](const backends::JsonInput& in) {
        f.script = backends::read_fault_script(in.root(), in);
        if (in.root().contains("sim")) read_sim(in.root()["sim"], f);
      },
      error);
  if (!ok) return std::nullopt;
  return f;
}

std::vector<backends::ScriptIssue> check_sim_faults(const SimFaults& f, const exec::Plan& plan,
                                                    const Scene& scene,
                                                    const backends::ReplanDomain* replan) {
  std::vector<backends::ScriptIssue> out;
  auto add = [&](std::vector<backends::ScriptIssue> v) {
    out.insert(out.end(), v.begin(), v.end());
  };
  std::vector<std::string> arms, parts;
  for (const ArmSpec& a : scene.arms) arms.push_back(a.agent);
  for (const PartSpec& p : scene.parts) parts.push_back(p.id);
  for (const VacuumOpen& v : f.vacuum) {
    std::string at = member(v.where, "arm");
    const ArmSpec* arm = scene.arm(v.arm);
    if (!arm) {
      out.push_back(
          {true, at,
           "'" + v.arm + "' is not an arm of the scene" + backends::did_you_mean(v.arm, arms)});
    } else if (arm->gripper.type != GripperType::vacuum) {
      out.push_back({true, at,
                     v.arm + " has an electric gripper in the scene; a vacuum opening would do "
                             "nothing (give a vacuum arm)"});
    } else {
      add(backends::check_agent(v.arm, at, plan));
    }
    add(backends::check_operator(v.on_start, member(v.where, "on_start"), plan, replan));
  }
  std::size_t i = 0;
  for (const std::string& p : f.broken_list) {
    if (!scene.part(p)) {
      out.push_back({true, element("sim.broken", i),
                     "'" + p + "' is not a part of the scene" + backends::did_you_mean(p, parts) +
                         " (parts: " +
                         [&] {
                           std::string l;
                           for (const std::string& q : parts) l += (l.empty() ? "" : ", ") + q;
                           return l;
                         }() +
                         ")"});
    }
    ++i;
  }
  if (!f.human.model.empty()) {
    std::string error;
    if (!check_model_file(f.human.model, error)) out.push_back({true, "sim.human.model", error});
  }
  return out;
}

std::vector<backends::Unfired> unfired_sim_entries(const SimFaults& f,
                                                   const backends::RunRecord& run, int& entries) {
  std::vector<backends::Unfired> out;
  entries += static_cast<int>(f.vacuum.size() + f.broken.size() + (f.kill_at >= 0 ? 1 : 0));
  auto secs = [](double s) { return exec::format_seconds(static_cast<exec::Micros>(s * 1e6)); };
  for (const VacuumOpen& v : f.vacuum) {
    if (v.on_start.empty()) {
      if (v.at > run.end) {
        out.push_back({v.where, "due at " + secs(v.at) + " s, after the run ended at " +
                                    secs(run.end) + " s"});
      }
      continue;
    }
    bool fired = std::any_of(run.starts.begin(), run.starts.end(), [&](const auto& st) {
      bool listed = v.attempts.empty() ||
                    std::find(v.attempts.begin(), v.attempts.end(), st.attempt) != v.attempts.end();
      return listed && backends::matches(v.on_start, st.op) && st.t + v.delay <= run.end;
    });
    if (!fired) out.push_back({v.where, v.on_start + " never started on a listed attempt"});
  }
  std::size_t i = 0;
  for (const std::string& p : f.broken_list) {
    bool touched = std::any_of(run.starts.begin(), run.starts.end(), [&](const auto& st) {
      bool human = st.op.name == "take" || st.op.name == "orient" || st.op.name == "mount";
      return human && std::find(st.args.begin(), st.args.end(), p) != st.args.end();
    });
    if (!touched) {
      out.push_back({element("sim.broken", i), "the person never took, oriented or mounted " + p});
    }
    ++i;
  }
  if (f.kill_at >= 0 && f.kill_at > run.end) {
    out.push_back({"sim.kill", "due at " + secs(f.kill_at) + " s, after the run ended at " +
                                   secs(run.end) + " s"});
  }
  return out;
}

}  // namespace coplan::sim
