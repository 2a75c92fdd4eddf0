#include "runtime/sim/faults.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "runtime/sim/input_error.hpp"

namespace coplan::sim {

using nlohmann::json;

namespace {

double fault_number(const json& j, const char* key, const std::string& at, double fallback) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_number()) throw InputError(at + "." + key, "expected a number");
  return j[key].get<double>();
}

VacuumOpen read_vacuum(const json& j, const std::string& at) {
  if (!j.is_object()) throw InputError(at, "expected an object");
  VacuumOpen v;
  if (!j.contains("arm") || !j["arm"].is_string()) throw InputError(at, "needs 'arm'");
  v.arm = j["arm"].get<std::string>();
  v.at = fault_number(j, "at", at, -1);
  v.delay = fault_number(j, "delay", at, 0);
  if (j.contains("on_start")) v.on_start = j["on_start"].get<std::string>();
  if (j.contains("attempts")) v.attempts = j["attempts"].get<std::vector<int>>();
  if (j.contains("detected")) v.detected = j["detected"].get<bool>();
  if (v.at < 0 && v.on_start.empty()) throw InputError(at, "needs 'at' or 'on_start'");
  return v;
}

void read_sim(const json& j, SimFaults& f) {
  if (!j.is_object()) throw InputError("sim", "expected an object");
  if (j.contains("vacuum_open")) {
    const json& a = j["vacuum_open"];
    if (!a.is_array()) throw InputError("sim.vacuum_open", "expected a list");
    for (std::size_t i = 0; i < a.size(); ++i) {
      f.vacuum.push_back(read_vacuum(a[i], "sim.vacuum_open[" + std::to_string(i) + "]"));
    }
  }
  if (j.contains("broken")) {
    if (!j["broken"].is_array()) throw InputError("sim.broken", "expected a list of part ids");
    for (const json& p : j["broken"]) f.broken.insert(p.get<std::string>());
  }
  if (j.contains("kill")) f.kill_at = fault_number(j["kill"], "at", "sim.kill", -1);
  f.failure_probability = fault_number(j, "failure_probability", "sim", 0);
  if (f.failure_probability < 0 || f.failure_probability > 1) {
    throw InputError("sim.failure_probability", "expected 0..1");
  }
  if (j.contains("grasp_miss")) f.grasp_miss = fault_number(j, "grasp_miss", "sim", 0);
  if (j.contains("notice_delay")) {
    f.notice_delay = fault_number(j, "notice_delay", "sim", 0);
    if (*f.notice_delay < 0) throw InputError("sim.notice_delay", "expected seconds >= 0");
  }
  if (j.contains("human")) {
    std::string error;
    auto human = human_from_json(j["human"], error);
    if (!human) throw std::runtime_error(error);
    f.human = std::move(*human);
  }
}

}  // namespace

std::optional<SimFaults> parse_sim_faults(std::string_view text, std::string& error) {
  SimFaults f;
  if (text.empty()) return f;
  auto script = backends::parse_fault_script(text, error);
  if (!script) return std::nullopt;
  f.script = std::move(*script);
  json j = json::parse(text, nullptr, false, true);
  try {
    if (j.contains("sim")) read_sim(j["sim"], f);
  } catch (const std::exception& e) {
    error = std::string("fault script: ") + e.what();
    return std::nullopt;
  }
  return f;
}

}  // namespace coplan::sim
