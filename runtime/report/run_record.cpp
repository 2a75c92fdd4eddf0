#include "runtime/report/run_record.hpp"

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string_view>

#include "compiler/support/json_text.hpp"
#include "runtime/session/session.hpp"

namespace coplan::report {

using nlohmann::json;

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::succeeded:
      return "succeeded";
    case Outcome::failed:
      return "failed";
    case Outcome::cancelled:
      return "cancelled";
    case Outcome::unfinished:
      return "unfinished";
  }
  return "?";
}

const char* to_string(MarkKind k) {
  switch (k) {
    case MarkKind::failure:
      return "failure";
    case MarkKind::timeout:
      return "timeout";
    case MarkKind::retraction:
      return "retraction";
    case MarkKind::error_button:
      return "error-button";
    case MarkKind::ask:
      return "ask";
    case MarkKind::answer:
      return "answer";
    case MarkKind::replan:
      return "replan";
    case MarkKind::force:
      return "force";
    case MarkKind::backend_lost:
      return "backend-lost";
    case MarkKind::plan_failed:
      return "plan-failed";
  }
  return "?";
}

namespace {

// A problem of one trace line; read_run adds the file and line.
struct LineError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const json& need(const json& j, const char* key, const std::string& event) {
  auto it = j.find(key);
  if (it == j.end()) throw LineError(event + ": missing field '" + key + "'");
  return *it;
}

std::string text(const json& j, const char* key, const std::string& event) {
  const json& v = need(j, key, event);
  if (!v.is_string()) throw LineError(event + ": '" + key + "' must be a string");
  return v.get<std::string>();
}

std::string text_or(const json& j, const char* key, const std::string& event,
                    const std::string& fallback = "") {
  return j.contains(key) ? text(j, key, event) : fallback;
}

long long whole(const json& j, const char* key, const std::string& event) {
  const json& v = need(j, key, event);
  if (!v.is_number_integer()) throw LineError(event + ": '" + key + "' must be a whole number");
  return v.get<long long>();
}

long long whole_or(const json& j, const char* key, const std::string& event, long long fallback) {
  return j.contains(key) ? whole(j, key, event) : fallback;
}

double number(const json& j, const char* key, const std::string& event) {
  const json& v = need(j, key, event);
  if (!v.is_number()) throw LineError(event + ": '" + key + "' must be a number");
  return v.get<double>();
}

std::vector<std::string> strings(const json& j, const char* key, const std::string& event) {
  const json& v = need(j, key, event);
  if (!v.is_array()) throw LineError(event + ": '" + key + "' must be a list of names");
  std::vector<std::string> out;
  for (const json& s : v) {
    if (!s.is_string()) throw LineError(event + ": '" + key + "' must be a list of names");
    out.push_back(s.get<std::string>());
  }
  return out;
}

class Reader {
 public:
  explicit Reader(Run& run) : run_(run) {}

  void header(const std::string& line) {
    std::string error;
    auto config = session::config_from_line(line, error);
    if (!config) {
      throw LineError(error + " (is this a trace written by `coplan run --trace`?)");
    }
    run_.backend = config->backend;
    run_.seed = config->seed;
    run_.clock = config->clock == exec::ClockMode::real_time ? "real" : "virtual";
    run_.models_dir = config->models_dir;
    std::string plan_error;
    run_.plan = ir::read_plan_graph(config->plan_text, plan_error);
    if (!run_.plan) throw LineError("run: the plan in the header is invalid: " + plan_error);
    for (const ir::AgentInfo& a : run_.plan->agents) {
      Lane lane{a.name, a.kind, a.kind == "human" || a.kind == "Person" || a.kind == "person", {}};
      run_.lanes.push_back(std::move(lane));
    }
  }

  void event(const json& j, std::size_t line) {
    if (!j.is_object()) throw LineError("expected a JSON object (an event)");
    const std::string event = text(j, "event", "event");
    const double t = number(j, "t", event);
    if (!(t >= 0)) throw LineError(event + ": 't' must be 0 or more seconds");
    if (summary_seen_) throw LineError(event + " after the summary, which is the last line");
    last_t_ = std::max(last_t_, t);
    if (event == "operator_started") {
      Attempt a;
      a.op = static_cast<int>(whole(j, "op", event));
      a.attempt = static_cast<int>(whole(j, "attempt", event));
      a.label = text(j, "label", event);
      a.variant = text_or(j, "variant", event);
      for (const std::string& agent : strings(j, "agents", event)) a.lanes.push_back(lane(agent));
      a.start = a.end = t;
      a.line = line;
      open_[a.op] = run_.attempts.size();
      run_.attempts.push_back(std::move(a));
    } else if (event == "operator_succeeded" || event == "operator_failed" ||
               event == "operator_cancelled") {
      const int op = static_cast<int>(whole(j, "op", event));
      const std::string label = text(j, "label", event);
      Attempt* a = close(op, t, line);
      if (event == "operator_succeeded") {
        if (a)
          a->outcome = Outcome::succeeded;
        else
          mark(t, MarkKind::failure, lanes_of(op), label + ": succeeded without a start", line);
        return;
      }
      const bool failed = event == "operator_failed";
      const std::string reason = failed ? text(j, "reason", event) : text(j, "why", event);
      if (a) {
        a->outcome = failed ? Outcome::failed : Outcome::cancelled;
        a->reason = reason;
      }
      if (failed) {
        const MarkKind kind = reason == "timeout" ? MarkKind::timeout : MarkKind::failure;
        std::string what = label + ": " + reason;
        if (j.contains("failures")) {
          what += " (" + std::to_string(whole(j, "failures", event)) + " of " +
                  std::to_string(whole_or(j, "max_attempts", event, 0)) + " attempts)";
        }
        mark(t, kind, lanes_of(op), what, line);
      }
    } else if (event == "operator_retracted") {
      const int op = static_cast<int>(whole(j, "op", event));
      const std::string label = text(j, "label", event);
      for (auto it = run_.attempts.rbegin(); it != run_.attempts.rend(); ++it) {
        if (it->op == op && it->outcome == Outcome::succeeded) {
          it->retracted = true;
          break;
        }
      }
      mark(t, MarkKind::retraction, lanes_of(op), label + " retracted: " + text(j, "why", event),
           line);
    } else if (event == "agent_busy") {
      const int l = lane(text(j, "agent", event));
      busy_since_[l] = t;
    } else if (event == "agent_free") {
      const int l = lane(text(j, "agent", event));
      auto it = busy_since_.find(l);
      if (it != busy_since_.end()) {
        run_.lanes[static_cast<std::size_t>(l)].busy.emplace_back(it->second, t);
        busy_since_.erase(it);
      }
    } else if (event == "error_button") {
      const std::string agent = text(j, "agent", event);
      const long long op = whole_or(j, "op", event, -1);
      mark(t, MarkKind::error_button, {lane(agent)},
           "error button of " + agent + (op >= 0 ? " on operator " + std::to_string(op) : ""),
           line);
    } else if (event == "force") {
      const std::string agent = text(j, "agent", event);
      std::string what = "force on " + agent + ": " + text(j, "pattern", event);
      if (j.contains("ignored")) what += " (ignored: " + text(j, "ignored", event) + ")";
      mark(t, MarkKind::force, {lane(agent)}, what, line);
    } else if (event == "ask") {
      const long long op = whole_or(j, "op", event, -1);
      const std::string task = text(j, "task", event);
      mark(t, MarkKind::ask, op >= 0 ? lanes_of(static_cast<int>(op)) : human_lanes(),
           "ask: " + task + " (" + text_or(j, "network", event) + "." + text_or(j, "node", event) +
               ", planned " + text_or(j, "chosen", event) + ")",
           line);
      asked_[task] = {text_or(j, "network", event), text_or(j, "node", event),
                      text_or(j, "chosen", event)};
    } else if (event == "answer") {
      Answer a;
      a.task = text(j, "task", event);
      a.value = text(j, "value", event);
      a.as_planned = j.contains("as_planned") && j["as_planned"].is_boolean()
                         ? j["as_planned"].get<bool>()
                         : true;
      auto asked = asked_.find(a.task);
      if (asked != asked_.end()) {
        a.network = asked->second[0], a.node = asked->second[1], a.chosen = asked->second[2];
      }
      a.line = line;
      mark(t, MarkKind::answer, human_lanes(),
           "answer: " + a.task + " = " + a.value + (a.as_planned ? " (as planned)" : " (re-plans)"),
           line);
      run_.answers.push_back(std::move(a));
    } else if (event == "replanned") {
      mark(t, MarkKind::replan, {},
           "re-planned " + text(j, "task", event) + " (" + text(j, "reason", event) +
               "): " + std::to_string(whole(j, "dropped", event)) + " dropped, " +
               std::to_string(whole(j, "added", event)) + " added",
           line);
    } else if (event == "replan_failed") {
      mark(t, MarkKind::replan, {}, "re-planning failed for " + text(j, "label", event), line);
    } else if (event == "backend_lost") {
      mark(t, MarkKind::backend_lost, {}, "backend lost: " + text(j, "message", event), line);
    } else if (event == "plan_failed") {
      mark(t, MarkKind::plan_failed, {}, "plan failed: " + text(j, "report", event), line);
    } else if (event == "bn_update") {
      ModelUpdate u;
      u.network = text(j, "network", event);
      u.node = text(j, "node", event);
      u.row = static_cast<int>(whole_or(j, "row", event, -1));
      u.saved = j.contains("saved") && j["saved"].is_boolean() && j["saved"].get<bool>();
      u.from = text_or(j, "from", event, "feedback");
      u.value = text_or(j, "value", event);
      u.error = text_or(j, "error", event);
      u.line = line;
      run_.updates.push_back(std::move(u));
    } else if (event == "feedback") {
      run_.feedback.push_back({text(j, "network", event), text(j, "node", event),
                               text_or(j, "given", event), text_or(j, "preferred", event), line});
    } else if (event == "summary") {
      summary(j, event);
      summary_seen_ = true;
    } else if (event == "run") {
      throw LineError("a second run header; a trace holds one run");
    } else {
      ++run_.undrawn[event];
    }
  }

  void finish(std::size_t lines) {
    if (!summary_seen_) {
      throw LineError(
          "the trace ends without its summary line (the file was cut short; "
          "`coplan run --trace` always writes one, also when interrupted)");
    }
    for (Attempt& a : run_.attempts) {
      if (a.outcome == Outcome::unfinished && a.end_line == 0) a.end = run_.summary.makespan;
    }
    for (auto& [l, since] : busy_since_) {
      run_.lanes[static_cast<std::size_t>(l)].busy.emplace_back(since, run_.summary.makespan);
    }
    run_.lines = lines;
  }

 private:
  int lane(const std::string& agent) {
    for (std::size_t i = 0; i < run_.lanes.size(); ++i) {
      if (run_.lanes[i].agent == agent) return static_cast<int>(i);
    }
    // An agent the plan does not declare (a re-planned fragment's): a lane of its own.
    run_.lanes.push_back({agent, "", false, {}});
    return static_cast<int>(run_.lanes.size() - 1);
  }

  std::vector<int> lanes_of(int op) const {
    for (auto it = run_.attempts.rbegin(); it != run_.attempts.rend(); ++it) {
      if (it->op == op) return it->lanes;
    }
    return {};
  }

  std::vector<int> human_lanes() const {
    std::vector<int> out;
    for (std::size_t i = 0; i < run_.lanes.size(); ++i) {
      if (run_.lanes[i].human) out.push_back(static_cast<int>(i));
    }
    return out;
  }

  Attempt* close(int op, double t, std::size_t line) {
    auto it = open_.find(op);
    if (it == open_.end()) return nullptr;
    Attempt& a = run_.attempts[it->second];
    open_.erase(it);
    a.end = t;
    a.end_line = line;
    return &a;
  }

  void mark(double t, MarkKind kind, const std::vector<int>& lanes, const std::string& what,
            std::size_t line) {
    if (lanes.empty()) {
      run_.marks.push_back({t, kind, -1, what, line});
      return;
    }
    for (int l : lanes) run_.marks.push_back({t, kind, l, what, line});
  }

  void summary(const json& j, const std::string& event) {
    RunSummary& s = run_.summary;
    s.status = text(j, "status", event);
    s.makespan = number(j, "makespan", event);
    s.human_idle = j.contains("human_idle") ? number(j, "human_idle", event) : 0;
    const json& u = need(j, "utilisation", event);
    if (!u.is_object()) throw LineError(event + ": 'utilisation' must map agents to fractions");
    for (const auto& [agent, f] : u.items()) {
      if (!f.is_number()) throw LineError(event + ": 'utilisation' must map agents to fractions");
      s.utilisation[agent] = f.get<double>();
    }
    s.operators_done = whole(j, "operators_done", event);
    s.attempts = whole(j, "attempts", event);
    s.failures = whole(j, "failures", event);
    s.retractions = whole(j, "retractions", event);
    s.replans = whole(j, "replans", event);
  }

  Run& run_;
  std::map<int, std::size_t> open_;  // op -> its running attempt
  std::map<int, double> busy_since_;
  std::map<std::string, std::array<std::string, 3>> asked_;  // task -> network, node, chosen
  double last_t_ = 0;
  bool summary_seen_ = false;
};

}  // namespace

std::optional<Run> read_run(const std::string& text, const std::string& file, std::string& error) {
  Run run;
  run.file = file;
  Reader reader(run);
  std::size_t line = 0;
  auto fail = [&](std::size_t at, const std::string& what) {
    error = file + ":" + std::to_string(at) + ": " + what;
    return std::nullopt;
  };
  if (std::size_t nul = json_nul_offset(text); nul != std::string::npos) {
    return fail(text_position(text, nul).line, json_nul_message());
  }
  if (text.empty()) return fail(1, "empty file, not a trace (write one with `coplan run --trace`)");
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    const bool last = end == std::string::npos;
    if (last) end = text.size();
    std::string_view content(text.data() + begin, end - begin);
    ++line;
    try {
      if (line == 1) {
        if (last && !json::accept(content)) {
          throw LineError("the only line is cut short (not complete JSON): the file was truncated");
        }
        reader.header(std::string(content));
      } else {
        json j = json::parse(content, nullptr, false);
        if (j.is_discarded()) {
          throw LineError(last ? "the last line is cut short (not complete JSON): the file was "
                                 "truncated"
                               : "not a JSON event line");
        }
        reader.event(j, line);
      }
    } catch (const LineError& e) {
      return fail(line, e.what());
    } catch (const json::exception& e) {
      return fail(line, e.what());
    }
    begin = end + 1;
  }
  try {
    reader.finish(line);
  } catch (const LineError& e) {
    return fail(line, e.what());
  }
  return run;
}

}  // namespace coplan::report
