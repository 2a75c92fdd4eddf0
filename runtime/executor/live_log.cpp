#include "runtime/executor/live_log.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

namespace coplan::exec {

using nlohmann::json;

namespace {

std::string str(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) return "";
  if (it->is_string()) return it->get<std::string>();
  if (it->is_array()) {
    std::string out;
    for (const auto& v : *it)
      out += (out.empty() ? "" : "+") + (v.is_string() ? v.get<std::string>() : v.dump());
    return out;
  }
  return it->dump();
}

long long num(const json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_number_integer() ? it->get<long long>() : -1;
}

std::string stamp(const json& j) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "[%9.3f] ", j.value("t", 0.0));
  return buf;
}

std::string column(const std::string& s, std::size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

}  // namespace

void LiveLog::add(std::string_view trace_line) {
  std::string text = format(trace_line);
  if (!text.empty()) out_ << text << "\n" << std::flush;
}

std::string LiveLog::format(std::string_view trace_line) {
  json j = json::parse(trace_line, nullptr, false);
  if (!j.is_object()) return "";
  const std::string event = str(j, "event");
  const long long op = num(j, "op");
  OpInfo& info = ops_[op];
  auto operation = [&] {
    std::string s = column(info.agents, 20) + str(j, "label");
    if (!info.variant.empty()) s += " [" + info.variant + "]";
    return s;
  };
  std::string out = stamp(j);
  if (event == "operator_started") {
    info = {str(j, "agents"), str(j, "variant")};
    return out + operation() + ": started, attempt " + str(j, "attempt");
  }
  if (event == "operator_succeeded") return out + operation() + ": done";
  if (event == "operator_failed") {
    return out + operation() + ": FAILED (" + str(j, "reason") + "), " + str(j, "failures") +
           " of " + str(j, "max_attempts") + " attempts";
  }
  if (event == "operator_retracted") {
    return out + operation() + ": retracted (" + str(j, "why") + ")";
  }
  if (event == "operator_cancelled")
    return out + operation() + ": cancelled (" + str(j, "why") + ")";
  if (event == "operator_dropped") return out + operation() + ": dropped by re-planning";
  if (event == "operator_added") {
    info = {str(j, "agents"), str(j, "variant")};
    return out + operation() + ": added by re-planning";
  }
  if (event == "replanned") {
    return out + column("planner", 20) + "re-planned " + str(j, "task") + " (" + str(j, "reason") +
           "): " + str(j, "dropped") + " dropped, " + str(j, "added") + " added";
  }
  if (event == "replan_failed") {
    std::string why = str(j, "why");
    return out + column("planner", 20) + "no other way to do " + str(j, "label") +
           (why.empty() ? "" : ": " + why);
  }
  if (event == "ask") {
    return out + column("human", 20) + "ask: " + str(j, "task") + "? (" + str(j, "network") + "." +
           str(j, "node") + ", planned " + str(j, "chosen") + ")";
  }
  if (event == "answer") {
    return out + column("human", 20) + "answer: " + str(j, "task") + " = " + str(j, "value") +
           (str(j, "as_planned") == "true" ? " (as planned)" : " (differs from the plan)");
  }
  if (event == "error_button") {
    return out + column(str(j, "agent"), 20) + "error button" +
           (op >= 0 ? " (operator " + std::to_string(op) + ")" : "");
  }
  if (event == "feedback") {
    return out + column("human", 20) + "feedback: " + str(j, "network") + "." + str(j, "node") +
           " prefers " + str(j, "preferred") + " given " + str(j, "given");
  }
  if (event == "force") {
    std::string ignored = str(j, "ignored");
    return out + column(str(j, "agent"), 20) + "force: " + str(j, "pattern") +
           (ignored.empty() ? "" : " (ignored: " + ignored + ")");
  }
  if (event == "note") return out + column("", 20) + str(j, "text");
  if (event == "backend_lost") return out + column("backend", 20) + "lost: " + str(j, "message");
  if (event == "stop_requested") return out + column("", 20) + "interrupted";
  if (event == "plan_failed") return out + column("", 20) + "plan failed: " + str(j, "report");
  if (event == "summary") return out + column("", 20) + "run " + str(j, "status");
  return "";
}

}  // namespace coplan::exec
