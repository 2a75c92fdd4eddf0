#include "runtime/backends/fault_script.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include <sstream>
#include <stdexcept>
#include "runtime/executor/file_io.hpp"

namespace coplan::backends {

using nlohmann::json;

namespace {

struct ScriptError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& at, const std::string& message) {
  throw ScriptError(at + ": " + message);
}

double seconds(const json& j, const char* key, const std::string& at, double fallback) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_number() || j[key].get<double>() < 0) {
    fail(at + "." + key, "expected a number >= 0");
  }
  return j[key].get<double>();
}

std::string text(const json& j, const char* key, const std::string& at, bool required = true) {
  if (!j.contains(key)) {
    if (required) fail(at, std::string("missing '") + key + "'");
    return "";
  }
  if (!j[key].is_string()) fail(at + "." + key, "expected a string");
  return j[key].get<std::string>();
}

const json& list(const json& j, const char* key) {
  static const json empty = json::array();
  if (!j.contains(key)) return empty;
  if (!j[key].is_array()) fail(key, "expected an array");
  return j[key];
}

ScriptedFailure read_failure(const json& j, const std::string& at, bool hang) {
  ScriptedFailure f;
  f.op = text(j, "operator", at);
  f.variant = text(j, "variant", at, false);
  f.hang = hang;
  if (j.contains("attempts")) {
    if (!j["attempts"].is_array()) fail(at + ".attempts", "expected an array of numbers");
    for (const json& a : j["attempts"]) {
      if (!a.is_number_integer() || a.get<int>() < 1) fail(at + ".attempts", "expected >= 1");
      f.attempts.push_back(a.get<int>());
    }
  }
  if (!hang) f.reason = j.contains("reason") ? text(j, "reason", at) : "failed";
  f.after = seconds(j, "after", at, -1);
  return f;
}

void read_when(ScriptedEvent& e, const json& j, const std::string& at) {
  e.at = seconds(j, "at", at, -1);
  e.on_start = text(j, "on_start", at, false);
  e.delay = seconds(j, "delay", at, 0);
  if (j.contains("on_attempt")) e.on_attempt = j["on_attempt"].get<int>();
  if (e.at < 0 && e.on_start.empty()) fail(at, "needs 'at' or 'on_start'");
}

ScriptedEvent read_error(const json& j, const std::string& at) {
  ScriptedEvent e;
  read_when(e, j, at);
  e.event.kind = exec::WorldKind::error_button;
  e.event.agent = text(j, "agent", at, false);
  e.op = text(j, "operator", at, false);
  if (e.event.agent.empty() && e.op.empty()) fail(at, "needs 'agent' or 'operator'");
  return e;
}

ScriptedEvent read_feedback(const json& j, const std::string& at) {
  ScriptedEvent e;
  read_when(e, j, at);
  e.event.kind = exec::WorldKind::preference;
  e.event.network = text(j, "network", at);
  e.event.node = text(j, "node", at);
  e.event.value = text(j, "preferred", at);
  if (j.contains("given")) {
    if (!j["given"].is_object()) fail(at + ".given", "expected an object");
    for (auto& [k, v] : j["given"].items()) {
      if (!v.is_string()) fail(at + ".given." + k, "expected a string");
      e.event.given.emplace_back(k, v.get<std::string>());
    }
  }
  return e;
}

ScriptedEvent read_force(const json& j, const std::string& at) {
  ScriptedEvent e;
  read_when(e, j, at);
  e.event.kind = exec::WorldKind::force;
  e.event.agent = text(j, "agent", at);
  e.event.value = text(j, "pattern", at, false);
  return e;
}

template <typename Fn>
void each(const json& j, const char* key, Fn fn) {
  const json& a = list(j, key);
  for (std::size_t i = 0; i < a.size(); ++i)
    fn(a[i], std::string(key) + "[" + std::to_string(i) + "]");
}

FaultScript read_script(const json& j) {
  if (!j.is_object()) fail("fault script", "expected an object");
  FaultScript s;
  s.jitter = seconds(j, "jitter", "fault script", 0);
  s.answer_delay = seconds(j, "answer_delay", "fault script", 1.0);
  if (j.contains("durations")) {
    for (auto& [k, v] : j["durations"].items()) {
      if (!v.is_number() || v.get<double>() < 0) fail("durations." + k, "expected a number >= 0");
      s.durations[k] = v.get<double>();
    }
  }
  each(j, "failures", [&](const json& x, const std::string& at) {
    s.failures.push_back(read_failure(x, at, false));
  });
  each(j, "hangs", [&](const json& x, const std::string& at) {
    s.failures.push_back(read_failure(x, at, true));
  });
  each(j, "late_errors",
       [&](const json& x, const std::string& at) { s.events.push_back(read_error(x, at)); });
  each(j, "feedback",
       [&](const json& x, const std::string& at) { s.events.push_back(read_feedback(x, at)); });
  each(j, "force",
       [&](const json& x, const std::string& at) { s.events.push_back(read_force(x, at)); });
  if (j.contains("answers")) {
    for (auto& [k, v] : j["answers"].items()) s.answers[k] = v.get<std::string>();
  }
  return s;
}

}  // namespace

std::optional<FaultScript> parse_fault_script(std::string_view text, std::string& error) {
  json j = json::parse(text, nullptr, false, true);
  if (j.is_discarded()) {
    error = "fault script: not valid JSON";
    return std::nullopt;
  }
  try {
    return read_script(j);
  } catch (const std::exception& e) {
    error = e.what();
    return std::nullopt;
  }
}

std::optional<FaultScript> load_fault_script(const std::string& path, std::string& error) {
  auto text = exec::read_text_file(path, error);
  if (!text) return std::nullopt;
  auto script = parse_fault_script(*text, error);
  if (!script) error = path + ": " + error;
  return script;
}

}  // namespace coplan::backends
