#include "runtime/backends/fault_script.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "runtime/backends/scripted.hpp"
#include "runtime/executor/file_io.hpp"
#include "runtime/executor/trace.hpp"
#include "runtime/planner/domain.hpp"

namespace coplan::backends {

using nlohmann::json;

namespace {

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

// "get(left_arm, CF)" -> {"get", {"left_arm", "CF"}}; no parenthesis: {pattern, {}}.
std::pair<std::string, std::vector<std::string>> split_label(std::string_view label) {
  auto open = label.find('(');
  if (open == std::string_view::npos || label.back() != ')') return {trim(label), {}};
  std::vector<std::string> args;
  std::string_view inner = label.substr(open + 1, label.size() - open - 2);
  if (!trim(inner).empty()) {
    std::size_t at = 0;
    for (;;) {
      std::size_t comma = inner.find(',', at);
      args.push_back(
          trim(inner.substr(at, comma == std::string_view::npos ? inner.npos : comma - at)));
      if (comma == std::string_view::npos) break;
      at = comma + 1;
    }
  }
  return {trim(label.substr(0, open)), args};
}

std::string operator_pattern(const json& j, const char* key, const std::string& at, bool required) {
  std::string p =
      string_value(j, key, at, required ? std::nullopt : std::optional<std::string>(""));
  if (required && trim(p).empty()) {
    throw InputError(member(at, key), "expected an operator (a label, a name, an id or \"*\")");
  }
  return canonical_label(p);
}

ScriptedFailure read_failure(const json& j, const std::string& at, bool hang) {
  if (hang) {
    check_keys(j, at, {"comment", "operator", "variant", "attempts"});
  } else {
    check_keys(j, at, {"comment", "operator", "variant", "attempts", "reason", "after"});
  }
  ScriptedFailure f;
  f.where = at;
  f.op = operator_pattern(j, "operator", at, true);
  f.variant = string_value(j, "variant", at, "");
  f.hang = hang;
  f.attempts = attempt_list(j, "attempts", at);
  if (!hang) {
    f.reason = string_value(j, "reason", at, "failed");
    if (f.reason.empty()) throw InputError(member(at, "reason"), "expected a failure reason");
    f.after = non_negative(j, "after", at, -1);
  }
  return f;
}

// When an event fires: at `at` seconds, or `delay` seconds after attempt `on_attempt` of
// `on_start` starts.
void read_when(ScriptedEvent& e, const json& j, const std::string& at) {
  e.where = at;
  e.at = non_negative(j, "at", at, -1);
  e.on_start = operator_pattern(j, "on_start", at, false);
  e.delay = non_negative(j, "delay", at, 0);
  e.on_attempt = whole_number(j, "on_attempt", at, 1, 1);
  bool has_at = j.contains("at"), has_start = j.contains("on_start");
  if (!has_at && !has_start) {
    throw InputError(at, "needs 'at' or 'on_start'");
  }
  if (has_at && has_start) {
    throw InputError(member(at, "at"),
                     "give either 'at' (seconds from the start of the run) or 'on_start' (with "
                     "'delay'), not both");
  }
  if (has_at && (j.contains("delay") || j.contains("on_attempt"))) {
    throw InputError(member(at, j.contains("delay") ? "delay" : "on_attempt"),
                     "only an event with 'on_start' has a delay and an attempt; with 'at', put "
                     "the time in 'at'");
  }
}

ScriptedEvent read_error(const json& j, const std::string& at) {
  check_keys(j, at, {"comment", "at", "on_start", "on_attempt", "delay", "agent", "operator"});
  ScriptedEvent e;
  read_when(e, j, at);
  e.event.kind = exec::WorldKind::error_button;
  e.event.agent = string_value(j, "agent", at, "");
  e.op = operator_pattern(j, "operator", at, false);
  if (e.event.agent.empty() && e.op.empty()) throw InputError(at, "needs 'agent' or 'operator'");
  return e;
}

ScriptedEvent read_feedback(const json& j, const std::string& at) {
  check_keys(j, at,
             {"comment", "at", "on_start", "on_attempt", "delay", "network", "node", "given",
              "preferred"});
  ScriptedEvent e;
  read_when(e, j, at);
  e.event.kind = exec::WorldKind::preference;
  e.event.network = string_value(j, "network", at);
  e.event.node = string_value(j, "node", at);
  e.event.value = string_value(j, "preferred", at);
  if (j.contains("given")) {
    const json& g = j["given"];
    if (!g.is_object()) throw InputError(member(at, "given"), "expected {node: value}");
    for (auto& [k, v] : g.items()) {
      if (!v.is_string()) throw InputError(member(member(at, "given"), k), "expected a string");
      e.event.given.emplace_back(k, v.get<std::string>());
    }
  }
  return e;
}

// A force pattern on an arm. On the start of a pass (a joint operation of an arm and the
// person) it is the person's pull for that attempt, on the pass's arm unless `agent` says
// otherwise, instead of the backend's own person; `never` says they do not take the part.
ScriptedEvent read_force(const json& j, const std::string& at) {
  check_keys(j, at,
             {"comment", "at", "on_start", "on_attempt", "delay", "agent", "pattern", "never"});
  ScriptedEvent e;
  read_when(e, j, at);
  e.event.kind = exec::WorldKind::force;
  e.event.agent = string_value(j, "agent", at,
                               e.on_start.empty() ? std::nullopt : std::optional<std::string>(""));
  e.event.value = string_value(j, "pattern", at, exec::kReleasePattern);
  if (e.event.value.empty()) {
    throw InputError(member(at, "pattern"), "expected a force pattern such as \"release\"");
  }
  if (j.contains("never")) {
    if (!j["never"].is_boolean()) {
      throw InputError(member(at, "never"), "expected true or false");
    }
    e.never = j["never"].get<bool>();
  }
  if (e.never && e.on_start.empty()) {
    throw InputError(member(at, "never"),
                     "'never' says the person does not take the part of a pass: give the pass "
                     "in 'on_start' instead of 'at'");
  }
  if (e.never && j.contains("delay")) {
    throw InputError(member(at, "delay"), "a pull that never comes has no delay; drop 'delay'");
  }
  if (e.never && e.event.value != exec::kReleasePattern) {
    throw InputError(member(at, "pattern"), "'never' goes with the pattern \"release\"");
  }
  return e;
}

template <typename Fn>
void each(const json& j, const char* key, Fn fn) {
  const json& a = array_value(j, key, "");
  for (std::size_t i = 0; i < a.size(); ++i) fn(a[i], element(key, i));
}

}  // namespace

std::string canonical_label(std::string_view pattern) {
  auto [name, args] = split_label(pattern);
  if (pattern.find('(') == std::string_view::npos || pattern.back() != ')') return trim(pattern);
  std::string out = name + "(";
  for (std::size_t i = 0; i < args.size(); ++i) out += (i ? ", " : "") + args[i];
  return out + ")";
}

TextPos FaultScript::position(const std::string& where) const {
  for (std::string w = where;;) {
    if (auto it = positions.find(w); it != positions.end()) return it->second;
    std::size_t cut = w.find_last_of(".[");
    if (cut == std::string::npos) return {};
    w = w.substr(0, cut);
  }
}

FaultScript read_fault_script(const json& j, const JsonInput& input) {
  check_keys(j, "",
             {"comment", "jitter", "durations", "failures", "hangs", "late_errors", "feedback",
              "force", "answers", "answer_delay", "sim"});
  FaultScript s;
  s.jitter = fraction(j, "jitter", "", 0);
  s.answer_delay = non_negative(j, "answer_delay", "", 1.0);
  if (j.contains("durations")) {
    if (!j["durations"].is_object()) {
      throw InputError("durations", "expected {operator: seconds}");
    }
    for (auto& [k, v] : j["durations"].items()) {
      std::string at = member("durations", k);
      if (!v.is_number()) throw InputError(at, "expected seconds (a number >= 0)");
      double d = v.get<double>();
      if (!std::isfinite(d) || d < 0) throw InputError(at, "expected seconds (a number >= 0)");
      s.durations[canonical_label(k)] = d;
      // Entries are named by their canonical label; the position is that of the key as written.
      s.positions[member("durations", canonical_label(k))] = input.locate(at);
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
    if (!j["answers"].is_object()) throw InputError("answers", "expected {task: outcome}");
    for (auto& [k, v] : j["answers"].items()) {
      std::string at = member("answers", k);
      if (!v.is_string()) throw InputError(at, "expected an outcome (a string)");
      s.answers[canonical_label(k)] = v.get<std::string>();
      s.positions[member("answers", canonical_label(k))] = input.locate(at);
    }
  }
  s.has_sim = j.contains("sim");
  for (auto& [where, pos] : input.positions()) s.positions.emplace(where, pos);
  return s;
}

std::optional<FaultScript> parse_fault_script(std::string_view text, std::string& error,
                                              const std::string& file) {
  std::optional<FaultScript> out;
  if (!read_json_input(
          text, file, "fault script",
          [&](const JsonInput& in) { out = read_fault_script(in.root(), in); }, error)) {
    return std::nullopt;
  }
  return out;
}

std::optional<FaultScript> load_fault_script(const std::string& path, std::string& error) {
  auto text = exec::read_text_file(path, error);
  if (!text) return std::nullopt;
  return parse_fault_script(*text, error, path);
}

// --- checks against the plan ---------------------------------------------------------------

ReplanDomain replan_domain(const planner::Domain& d) {
  ReplanDomain r;
  for (const planner::Object& o : d.objects) r.objects.push_back(o.name);
  for (std::size_t i = 0; i < d.operators.size(); ++i) {
    const planner::Operator& op = d.operators[i];
    ReplanDomain::Op out;
    out.name = op.name;
    out.params = op.param_names;
    for (std::size_t p = 0; p < op.param_types.size(); ++p) {
      std::vector<std::string> objects;
      int type = op.param_types[p];
      bool performer = std::find(op.performers.begin(), op.performers.end(), static_cast<int>(p)) !=
                       op.performers.end();
      if (type >= 0 && static_cast<std::size_t>(type) < d.types.size()) {
        for (int o : d.types[static_cast<std::size_t>(type)].objects) {
          const planner::Object& obj = d.objects[static_cast<std::size_t>(o)];
          bool can = obj.can_all || std::find(obj.can.begin(), obj.can.end(),
                                              static_cast<int>(i)) != obj.can.end();
          if (!performer || can) objects.push_back(obj.name);
        }
      }
      out.objects.push_back(std::move(objects));
    }
    r.ops.push_back(std::move(out));
  }
  return r;
}

namespace {

std::string list_of(const std::vector<std::string>& names, std::size_t max = 6) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > max) out += ", ...";
  return out;
}

ScriptIssue issue(bool error, const std::string& where, std::string message) {
  return ScriptIssue{error, where, std::move(message)};
}

// Why a re-plan cannot produce `label`, or "" when it can.
std::string replan_obstacle(const std::string& name, const std::vector<std::string>& args,
                            const ReplanDomain& r) {
  const ReplanDomain::Op* op = nullptr;
  for (const ReplanDomain::Op& o : r.ops) {
    if (o.name == name) op = &o;
  }
  if (!op) return "the domain has no operator '" + name + "'";
  if (args.size() != op->params.size()) {
    return name + " takes " + std::to_string(op->params.size()) + " arguments (" +
           list_of(op->params) + "), not " + std::to_string(args.size());
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto& ok = op->objects[i];
    if (std::find(ok.begin(), ok.end(), args[i]) != ok.end()) continue;
    bool known = std::find(r.objects.begin(), r.objects.end(), args[i]) != r.objects.end();
    if (!known) {
      return "'" + args[i] + "' is not an object of the domain" + did_you_mean(args[i], ok);
    }
    return "parameter " + op->params[i] + " of " + name + " takes " + list_of(ok) + ", not " +
           args[i];
  }
  return "";
}

// The plan's labels of the same operator with one argument different: those that give the same
// work to another agent first ("get(left_arm, LL)": the plan's get(right_arm, LL)), else the
// closest; else the closest label of all.
std::string label_hint(const std::string& name, const std::vector<std::string>& args,
                       const exec::Plan& plan) {
  std::vector<std::string> swaps, near, labels;
  for (const exec::Operator& op : plan.ops) {
    labels.push_back(op.label);
    auto [n, a] = split_label(op.label);
    if (n != name || a.size() != args.size()) continue;
    std::size_t diff = 0, at = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i] != args[i]) {
        ++diff;
        at = i;
      }
    }
    if (diff != 1) continue;
    bool agents = plan.find_agent(a[at]) >= 0 && plan.find_agent(args[at]) >= 0;
    if (std::find(swaps.begin(), swaps.end(), op.label) != swaps.end()) continue;
    (agents ? swaps : near).push_back(op.label);
  }
  std::string pattern = canonical_label(name + "(" + [&] {
    std::string j;
    for (std::size_t i = 0; i < args.size(); ++i) j += (i ? ", " : "") + args[i];
    return j;
  }() + ")");
  if (!swaps.empty()) {
    std::string out = "; did you mean '" + swaps[0] + "'";
    for (std::size_t i = 1; i < swaps.size() && i < 3; ++i) out += " or '" + swaps[i] + "'";
    return out + "? (the plan gives it to another agent)";
  }
  if (!near.empty()) {
    std::string c = closest(pattern, near);
    return "; did you mean '" + (c.empty() ? near[0] : c) + "'?";
  }
  return did_you_mean(pattern, labels);
}

}  // namespace

std::vector<ScriptIssue> check_operator(const std::string& pattern, const std::string& where,
                                        const exec::Plan& plan, const ReplanDomain* replan) {
  if (pattern.empty() || pattern == "*") return {};
  std::vector<std::string> labels, names;
  for (const exec::Operator& op : plan.ops) {
    if (pattern == op.label || pattern == op.name) return {};
    labels.push_back(op.label);
    if (std::find(names.begin(), names.end(), op.name) == names.end()) names.push_back(op.name);
  }
  if (!pattern.empty() && std::all_of(pattern.begin(), pattern.end(),
                                      [](unsigned char c) { return std::isdigit(c) != 0; })) {
    return {issue(true, where,
                  "no operator of the plan has id " + pattern + " (ids 0 to " +
                      std::to_string(plan.ops.size()) + ")")};
  }
  bool is_label = pattern.find('(') != std::string::npos;
  auto [name, args] = split_label(pattern);
  std::string obstacle;
  if (replan) {
    obstacle = is_label ? replan_obstacle(name, args, *replan) : "";
    if (!is_label) {
      const std::string& op_name = name;  // clang 14 cannot capture a structured binding
      bool known = std::any_of(replan->ops.begin(), replan->ops.end(),
                               [&](const ReplanDomain::Op& o) { return o.name == op_name; });
      if (!known) obstacle = "the domain has no operator '" + name + "'";
    }
    if (obstacle.empty()) {
      return {issue(false, where,
                    "no operator of the plan is " + pattern +
                        "; it can only match if a re-plan adds it (the domain's " + name +
                        (is_label ? " takes these arguments" : " operator") + ")")};
    }
  }
  std::string hint = is_label ? label_hint(name, args, plan) : did_you_mean(pattern, names);
  if (hint.empty() && is_label) {
    // The same operator with other arguments, e.g. the arm the plan uses for it.
    std::vector<std::string> same;
    for (const std::string& l : labels) {
      if (split_label(l).first == name) same.push_back(l);
    }
    if (!same.empty()) hint = " (the plan's " + name + ": " + list_of(same, 4) + ")";
  }
  std::string why = obstacle.empty() ? "" : "; " + obstacle;
  return {issue(true, where,
                "no operator of the plan is " + std::string(is_label ? "" : "named ") + pattern +
                    hint + why)};
}

std::vector<ScriptIssue> check_agent(const std::string& agent, const std::string& where,
                                     const exec::Plan& plan) {
  if (agent.empty() || plan.find_agent(agent) >= 0) return {};
  return {issue(true, where,
                "'" + agent + "' is not an agent of the plan" + did_you_mean(agent, plan.agents) +
                    " (agents: " + list_of(plan.agents) + ")")};
}

std::vector<ScriptIssue> check_fault_script(const FaultScript& s, const exec::Plan& plan,
                                            const ReplanDomain* replan) {
  std::vector<ScriptIssue> out;
  auto add = [&](std::vector<ScriptIssue> v) { out.insert(out.end(), v.begin(), v.end()); };
  for (const auto& [op, seconds] : s.durations) {
    (void)seconds;
    add(check_operator(op, member("durations", op), plan, replan));
  }
  for (const ScriptedFailure& f : s.failures) {
    std::size_t before = out.size();
    add(check_operator(f.op, member(f.where, "operator"), plan, replan));
    if (f.variant.empty() || out.size() != before) continue;
    bool runs = std::any_of(plan.ops.begin(), plan.ops.end(), [&](const exec::Operator& op) {
      return matches(f.op, op) && op.variant == f.variant;
    });
    if (!runs) {
      std::vector<std::string> variants;
      for (const exec::Operator& op : plan.ops) {
        if (matches(f.op, op) && !op.variant.empty()) variants.push_back(op.variant);
      }
      std::string planned = variants.empty() ? "no variant" : "variant " + list_of(variants);
      out.push_back(issue(!replan, member(f.where, "variant"),
                          "no operator " + f.op + " of the plan runs in variant " + f.variant +
                              " (the plan's: " + planned + ")" +
                              (replan ? "; it can only match after a re-plan" : "")));
    }
  }
  for (const ScriptedEvent& e : s.events) {
    add(check_operator(e.on_start, member(e.where, "on_start"), plan, replan));
    if (!e.op.empty()) {
      if (plan.find_op(e.op) < 0) {
        std::vector<std::string> labels;
        for (const exec::Operator& op : plan.ops) labels.push_back(op.label);
        out.push_back(issue(true, member(e.where, "operator"),
                            "the operator reported wrong must be one of the plan's operators, "
                            "by label or id; no operator is " +
                                e.op + did_you_mean(e.op, labels)));
      }
    }
    add(check_agent(e.event.agent, member(e.where, "agent"), plan));
    // A pull without an agent, or one that never comes, is the person's in a pass.
    if (e.event.kind == exec::WorldKind::force && !e.on_start.empty() &&
        (e.never || e.event.agent.empty())) {
      bool named = false, joint = false;
      for (const exec::Operator& op : plan.ops) {
        if (!matches(e.on_start, op)) continue;
        named = true;
        joint = joint || exec::completes_on_release(plan, op);
      }
      if (named && !joint) {
        out.push_back(issue(true, member(e.where, "on_start"),
                            "the person takes a part only in a pass (a joint operation of an arm "
                            "and the person), and " +
                                e.on_start + " is not one" +
                                (e.never ? "" : "; name the arm in 'agent' for a force on it")));
      }
    }
  }
  for (const auto& [task, value] : s.answers) {
    std::string at = member("answers", task);
    const exec::AskPoint* ask = nullptr;
    std::vector<std::string> tasks;
    for (const exec::AskPoint& a : plan.asks) {
      tasks.push_back(a.task);
      if (a.task == task) ask = &a;
    }
    if (!ask) {
      out.push_back(
          issue(!replan, at,
                "the plan has no ask point " + task + did_you_mean(task, tasks) +
                    (tasks.empty() ? " (it has none)" : " (ask points: " + list_of(tasks) + ")") +
                    (replan ? "; it can only be asked after a re-plan" : "")));
      continue;
    }
    if (!ask->candidates.empty() && !ask->candidates.count(value)) {
      std::vector<std::string> outcomes;
      for (const auto& [o, p] : ask->candidates) outcomes.push_back(o);
      out.push_back(issue(true, at,
                          "'" + value + "' is not an outcome of " + task +
                              did_you_mean(value, outcomes) + " (outcomes: " + list_of(outcomes) +
                              ")"));
    }
  }
  return out;
}

std::string format_issue(const std::string& file, TextPos pos, const ScriptIssue& i) {
  std::string head =
      file.empty() ? std::string()
                   : file + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.col) + ": ";
  return head + (i.error ? "error: " : "warning: ") + i.where + ": " + i.message;
}

// --- what fired ----------------------------------------------------------------------------

RunRecord run_record(std::string_view trace) {
  RunRecord r;
  std::istringstream in{std::string(trace)};
  for (std::string line; std::getline(in, line);) {
    json j = json::parse(line, nullptr, false);
    if (!j.is_object()) continue;
    std::string event = j.value("event", "");
    double t = j.contains("t") && j["t"].is_number() ? j["t"].get<double>() : 0;
    r.end = std::max(r.end, t);
    if (event == "operator_started") {
      RunRecord::Start s;
      s.t = t;
      s.op.id = j.value("op", -1);
      s.op.label = j.value("label", "");
      s.op.variant = j.value("variant", "");
      auto [name, args] = split_label(s.op.label);
      s.op.name = name;
      s.args = args;
      s.attempt = j.value("attempt", 1);
      r.starts.push_back(std::move(s));
    } else if (event == "operator_failed") {
      r.failed.push_back({j.value("op", -1), j.value("attempt", 1), j.value("reason", "")});
    } else if (event == "ask") {
      r.asked.push_back(j.value("task", ""));
    }
  }
  return r;
}

std::vector<Unfired> unfired_entries(const FaultScript& s, const RunRecord& run, int& entries) {
  std::vector<Unfired> out;
  entries =
      static_cast<int>(s.durations.size() + s.failures.size() + s.events.size() + s.answers.size());
  for (const auto& entry : s.durations) {
    const std::string& key = entry.first;
    bool used = std::any_of(run.starts.begin(), run.starts.end(), [&](const RunRecord::Start& st) {
      return st.op.label == key || (st.op.name == key && !s.durations.count(st.op.label));
    });
    if (!used) out.push_back({member("durations", key), key + " never started"});
  }
  // A failure fired when an attempt it applies to failed with its reason (a hang: when the
  // attempt started); an attempt cancelled or timed out first does not count.
  std::set<const ScriptedFailure*> struck, matched;
  for (const RunRecord::Start& st : run.starts) {
    const ScriptedFailure* f = find_failure(s, st.op, st.attempt);
    if (!f) continue;
    matched.insert(f);
    bool failed = std::any_of(run.failed.begin(), run.failed.end(), [&](const auto& x) {
      return x.op == st.op.id && x.attempt == st.attempt && x.reason == f->reason;
    });
    if (f->hang || failed) struck.insert(f);
  }
  for (const ScriptedFailure& f : s.failures) {
    if (struck.count(&f)) continue;
    if (matched.count(&f)) {
      out.push_back({f.where, "the attempt of " + f.op +
                                  " it applied to ended before it failed (cancelled, or timed "
                                  "out first)"});
      continue;
    }
    bool started = std::any_of(run.starts.begin(), run.starts.end(),
                               [&](const RunRecord::Start& st) { return matches(f.op, st.op); });
    std::string why = !started ? f.op + " never started"
                               : "no attempt of " + f.op + " that started matched" +
                                     (f.variant.empty() ? "" : " (variant " + f.variant + ")") +
                                     (f.attempts.empty() ? "" : " (attempts listed)") +
                                     ", or an earlier entry took it";
    out.push_back({f.where, why});
  }
  for (const ScriptedEvent& e : s.events) {
    if (e.on_start.empty()) {
      if (e.at > run.end) {
        out.push_back({e.where, "due at " + exec::format_seconds(static_cast<Micros>(e.at * 1e6)) +
                                    " s, after the run ended at " +
                                    exec::format_seconds(static_cast<Micros>(run.end * 1e6)) +
                                    " s"});
      }
      continue;
    }
    const RunRecord::Start* trigger = nullptr;
    for (const RunRecord::Start& st : run.starts) {
      if (st.attempt == e.on_attempt && matches(e.on_start, st.op)) {
        trigger = &st;
        break;
      }
    }
    if (!trigger) {
      out.push_back({e.where, "attempt " + std::to_string(e.on_attempt) + " of " + e.on_start +
                                  " never started"});
    } else if (trigger->t + e.delay > run.end) {
      out.push_back({e.where, "its delay ran past the end of the run"});
    }
  }
  for (const auto& [task, value] : s.answers) {
    (void)value;
    if (std::find(run.asked.begin(), run.asked.end(), task) == run.asked.end()) {
      out.push_back({member("answers", task), task + " was never asked"});
    }
  }
  return out;
}

}  // namespace coplan::backends
