#include "runtime/executor/executor.hpp"

#include <algorithm>
#include <functional>
#include <queue>

namespace coplan::exec {

std::string to_string(RunStatus s) {
  switch (s) {
    case RunStatus::completed:
      return "completed";
    case RunStatus::failed:
      return "failed";
    case RunStatus::interrupted:
      return "interrupted";
  }
  return "?";
}

Executor::Executor(Plan plan, Backend& backend, EventLoop& loop, Trace& trace,
                   ExecutorOptions options)
    : plan_(std::move(plan)), backend_(backend), loop_(loop), trace_(trace), options_(options) {
  std::size_t agents = plan_.agents.size();
  agent_op_.assign(agents, -1);
  agent_busy_.assign(agents, 0);
  claimed_.assign(agents, 0);
  asks_.assign(plan_.asks.size(), AskPhase::open);
  for (const Operator& o : plan_.ops) {
    add_op_state(o);
    pending_.push_back(o.id);
  }
  state_.assign(plan_.facts.size(), plan_.false_value());
  writer_.assign(plan_.facts.size(), -1);
  for (const Atom& a : plan_.initial) state_[static_cast<std::size_t>(a.fact)] = a.value;
}

void Executor::add_op_state(const Operator& o) {
  OpState s;
  for (std::size_t k = 0; k < plan_.asks.size(); ++k) {
    const AskPoint& a = plan_.asks[k];
    if (a.op >= 0) {
      if (a.op == o.id && s.variant_ask < 0) s.variant_ask = static_cast<int>(k);
    } else if (s.ask < 0 && std::find(o.path.begin(), o.path.end(), a.task) != o.path.end()) {
      s.ask = static_cast<int>(k);
    }
  }
  ops_.push_back(std::move(s));
}

void Executor::stop() {
  Event e;
  e.kind = EventKind::stop;
  loop_.post(std::move(e));
}

int Executor::max_attempts(int id) const {
  return options_.max_attempts > 0 ? options_.max_attempts : op(id).attempts;
}

std::vector<std::string> Executor::agent_names(const Operator& o) const {
  std::vector<std::string> out;
  for (int a : o.agents) out.push_back(plan_.agents[static_cast<std::size_t>(a)]);
  return out;
}

RunResult Executor::run() {
  trace_.add(line("plan_loaded")
                 .num("operators", static_cast<std::int64_t>(plan_.ops.size()))
                 .strs("agents", plan_.agents));
  dispatch();
  while (!finished_) {
    if (pending_.empty() && running_ == 0 && asks_waiting_ == 0) break;
    if (running_ == 0 && asks_waiting_ == 0 && !loop_.has_timers()) {
      fail_plan(blocked_report());
      break;
    }
    std::optional<Event> event = loop_.next();
    if (!event) {
      fail_plan(blocked_report());
      break;
    }
    handle(*event);
    if (!finished_) dispatch();
  }
  if (result_.status == RunStatus::completed) confirm_choices();
  finish_summary(result_);
  return result_;
}

// --- dispatch (Fig. 3 steps 2-5, 8) -----------------------------------------------------------

void Executor::dispatch() {
  std::fill(claimed_.begin(), claimed_.end(), 0);
  std::size_t blocked = 0;
  for (int op_on : agent_op_) blocked += op_on >= 0;
  std::size_t agents = agent_op_.size();
  for (std::size_t i = 0; i < pending_.size() && blocked < agents;) {
    int id = pending_[i];
    const Operator& o = op(id);
    if (ready(o)) {
      pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(i));
      start(id);
      blocked += o.agents.size();
      continue;
    }
    for (int a : o.agents) {
      auto ai = static_cast<std::size_t>(a);
      if (!claimed_[ai] && agent_op_[ai] < 0) ++blocked;
      claimed_[ai] = 1;
    }
    ++i;
  }
}

bool Executor::ready(const Operator& o) {
  for (int a : o.agents) {
    auto ai = static_cast<std::size_t>(a);
    if (agent_op_[ai] >= 0 || claimed_[ai]) return false;
  }
  for (int d : o.deps) {
    if (st(d).phase != Phase::done && st(d).phase != Phase::dropped) return false;
  }
  if (!preconditions_hold(o)) return false;
  if (waits_for_held_back(o)) return false;
  return gate_on_ask(o);
}

// An operator still running on a retracted effect (its success will be held back) may be
// changing an object an operator about to start works on: the leg a retracted pass gave the
// person is still being mounted. The operator waits until that one has ended (and the backend
// has been brought back into agreement); objects are the operators' parameters.
bool Executor::waits_for_held_back(const Operator& o) const {
  for (int r : agent_op_) {
    if (r < 0 || !st(r).tainted) continue;
    for (const auto& param : op(r).params) {
      const std::string& object =
          param.second;  // a named reference: clang 14 cannot capture a binding
      auto same = [&](const auto& p) { return p.second == object; };
      if (std::any_of(o.params.begin(), o.params.end(), same)) return true;
    }
  }
  return false;
}

bool Executor::preconditions_hold(const Operator& o) const {
  for (const Atom& a : o.pre) {
    auto f = static_cast<std::size_t>(a.fact);
    int value = f < state_.size() ? state_[f] : plan_.false_value();
    if (value != a.value) return false;
  }
  return true;
}

// An operator below a task's ask point, or with an ask point of its own variant, waits for the
// answer (both questions are put at once).
bool Executor::gate_on_ask(const Operator& o) {
  const bool task = ask_answered(st(o.id).ask);
  const bool variant = ask_answered(st(o.id).variant_ask);
  return task && variant;
}

bool Executor::ask_answered(int k) {
  if (k < 0) return true;
  AskPhase& phase = asks_[static_cast<std::size_t>(k)];
  if (phase == AskPhase::answered) return true;
  if (phase == AskPhase::open) {
    const AskPoint& ask = plan_.asks[static_cast<std::size_t>(k)];
    phase = AskPhase::waiting;
    ++asks_waiting_;
    TraceLine l = line("ask");
    l.str("task", ask.task).str("network", ask.network).str("node", ask.node);
    if (ask.op >= 0) l.num("op", ask.op);
    trace_.add(std::move(l.str("chosen", ask.chosen)));
    backend_.ask(ask);
  }
  return false;
}

void Executor::start(int id) {
  const Operator& o = op(id);
  OpState& s = st(id);
  s.phase = Phase::running;
  ++s.attempt;
  ++result_.summary.attempts;
  s.started = loop_.now();
  s.tainted = false;
  s.pulled = false;
  s.supporters.clear();
  s.pre_writers.clear();
  s.after.clear();
  for (const Atom& a : o.pre) {
    int w = writer_[static_cast<std::size_t>(a.fact)];
    s.pre_writers.push_back(w);
    if (w >= 0 && std::find(s.supporters.begin(), s.supporters.end(), w) == s.supporters.end()) {
      s.supporters.push_back(w);
    }
  }
  ++running_;
  auto names = agent_names(o);
  TraceLine started = line("operator_started");
  started.num("op", id).str("label", o.label).strs("agents", names).num("attempt", s.attempt);
  if (!o.variant.empty()) started.str("variant", o.variant);
  trace_.add(std::move(started));
  for (int a : o.agents) {
    agent_op_[static_cast<std::size_t>(a)] = id;
    trace_.add(
        line("agent_busy").str("agent", plan_.agents[static_cast<std::size_t>(a)]).num("op", id));
  }
  auto timeout = static_cast<Micros>(static_cast<double>(o.duration) * options_.timeout_factor);
  Event e;
  e.kind = EventKind::timeout;
  e.op = id;
  e.attempt = s.attempt;
  s.timeout = loop_.post_after(std::max(timeout, options_.min_timeout), std::move(e));
  backend_.start(o, s.attempt);
}

// --- events (steps 5-7) -----------------------------------------------------------------------

void Executor::handle(const Event& event) {
  switch (event.kind) {
    case EventKind::completed:
      on_completed(event);
      break;
    case EventKind::timeout:
      on_timeout(event);
      break;
    case EventKind::world:
      on_world(event.world);
      break;
    case EventKind::backend_lost:
      on_backend_lost(event.reason);
      break;
    case EventKind::stop:
      trace_.add(line("stop_requested"));
      cancel_running("interrupted");
      finished_ = true;
      result_.status = RunStatus::interrupted;
      result_.report = "interrupted";
      break;
  }
}

void Executor::on_completed(const Event& e) {
  if (e.op < 0 || e.op >= static_cast<int>(ops_.size())) return;
  const OpState& s = st(e.op);
  if (s.phase != Phase::running || s.attempt != e.attempt) return;
  bool tainted = s.tainted;
  end_running(e.op);
  if (e.ok) {
    succeeded(e.op);
    return;
  }
  std::string reason = e.reason.empty() ? "failed" : e.reason;
  // `not-holding`: the backend found the gripper empty when the operator began (a part dropped
  // without anyone noticing); the part is lost as surely as with `grasp-lost`.
  const bool part_lost = reason == "grasp-lost" || reason == "not-holding";
  if (int grasp = part_lost ? grasp_lost_by(e.op) : -1; grasp >= 0) {
    lost_grasp(e.op, grasp, reason);
    return;
  }
  if (tainted) {
    put_back_tainted(e.op, "failed (" + reason + ") while relying on a retracted operator");
    return;
  }
  failed(e.op, reason);
}

void Executor::on_timeout(const Event& e) {
  const OpState& s = st(e.op);
  if (s.phase != Phase::running || s.attempt != e.attempt) return;
  // A joint operation with the person that times out while the arm waits for the pull at the
  // pass pose was not taken; one whose arm never got there timed out.
  bool not_taken = completes_on_release(plan_, op(e.op)) && !s.pulled &&
                   backend_.waits_for_pull(e.op, e.attempt);
  backend_.cancel(e.op, e.attempt);
  end_running(e.op);
  std::string reason = not_taken ? "not-taken" : "timeout";
  if (s.tainted) {
    put_back_tainted(e.op, "failed (" + reason + ") while relying on a retracted operator");
    return;
  }
  tell_backend({e.op});
  failed(e.op, reason);
}

// An operator that ended while relying on a retracted operator goes back to run again once
// that one is redone, whatever its end: its success is held back, and its failure (a pass whose
// part the retraction took away is never taken) is the retraction's doing, so it spends no
// attempt. The backend left alone what it was changing when the retraction came; now that it
// has ended, those parts are brought into agreement too.
void Executor::put_back_tainted(int id, const std::string& why) {
  trace_.add(line("operator_retracted")
                 .num("op", id)
                 .str("label", op(id).label)
                 .num("cause", st(id).cause)
                 .str("why", why));
  ++result_.summary.retractions;
  put_back(id);
  tell_backend({id});
}

void Executor::end_running(int id) {
  OpState& s = st(id);
  loop_.cancel(s.timeout);
  s.timeout = TimerId{};
  s.phase = Phase::pending;
  --running_;
  Micros now = loop_.now();
  for (int a : op(id).agents) {
    auto ai = static_cast<std::size_t>(a);
    agent_op_[ai] = -1;
    agent_busy_[ai] += now - s.started;
    trace_.add(line("agent_free").str("agent", plan_.agents[ai]));
  }
}

void Executor::succeeded(int id) {
  OpState& s = st(id);
  if (s.tainted) {
    put_back_tainted(id, "relied on a retracted operator");
    return;
  }
  s.phase = Phase::done;
  done_order_.push_back(id);
  trace_.add(line("operator_succeeded")
                 .num("op", id)
                 .str("label", op(id).label)
                 .num("attempt", s.attempt));
  apply_effects(id);
}

void Executor::failed(int id, const std::string& reason) {
  OpState& s = st(id);
  ++s.failures;
  ++result_.summary.failures;
  s.reasons.push_back(reason);
  trace_.add(line("operator_failed")
                 .num("op", id)
                 .str("label", op(id).label)
                 .num("attempt", s.attempt)
                 .str("reason", reason)
                 .num("failures", s.failures)
                 .num("max_attempts", max_attempts(id)));
  if (s.failures < max_attempts(id)) {
    reschedule(id);
  } else {
    exhausted(id);
  }
}

void Executor::reschedule(int id) {
  put_back(id);
  auto at = std::find(pending_.begin(), pending_.end(), id) - pending_.begin();
  trace_.add(
      line("operator_rescheduled").num("op", id).str("label", op(id).label).num("position", at));
}

// An operator goes back to the list at the top (Fig. 3, step 7), but never before a pending
// operator it depends on: a plan edge, or the writer of one of its preconditions when it last
// started (which a retraction may have sent back). So the list stays in an order that every
// agent can follow: an operator that claims its agents is never waiting for one behind it.
void Executor::put_back(int id) {
  st(id).phase = Phase::pending;
  auto pos = pending_.begin();
  for (auto it = pending_.begin(); it != pending_.end(); ++it) {
    if (follows(id, *it)) pos = it + 1;
  }
  pending_.insert(pos, id);
  // What it goes behind may itself be behind an operator that follows `id` (a tainted orient
  // put back behind its retracted hold, which a retracted pass that needs the orient was ahead
  // of): the whole list is put back in order.
  keep_order();
}

// Whether `id` must not go before `p` in the list: a plan edge, the writer of one of its
// preconditions when it last started, or an operator it was told to wait for.
// An operator dropped by re-planning is stood for by what was added in its place: whatever
// followed the dropped one follows its replacements (a retracted mount follows the re-planned
// pass that brings its part, not only the pass that was dropped).
bool Executor::follows(int id, int p) const {
  const OpState& s = st(id);
  const Operator& o = op(id);
  auto any = [&](const std::vector<int>& xs) {
    return std::any_of(xs.begin(), xs.end(), [&](int x) { return stands_for(x, p); });
  };
  return any(o.deps) || any(s.supporters) || any(s.after);
}

// Whether `p` is `x` or, through re-planning, one of the operators added in its place.
bool Executor::stands_for(int x, int p) const {
  if (x == p) return true;
  if (x < 0 || x >= static_cast<int>(ops_.size())) return false;
  const std::vector<int>& by = st(x).replaced_by;
  return std::any_of(by.begin(), by.end(), [&](int r) { return stands_for(r, p); });
}

// Puts retracted operators back at the top of the list in the order they ran, then restores
// the list's rule: no operator before one it follows. An operator that ran before a plan
// predecessor was redone (its edge was an order, not a need), or one whose predecessor was
// already back in the list from an earlier retraction, goes behind it.
void Executor::put_back_at_top(const std::vector<int>& group) {
  pending_.insert(pending_.begin(), group.begin(), group.end());
  keep_order();
}

// Reorders the list, stably, into an order that follows every `follows` between its operators:
// each operator's position stays as it was unless something it follows is behind it. A cycle
// of waits (which the plan's edges cannot make) keeps the list order for what is left.
void Executor::keep_order() {
  const std::size_t n = pending_.size();
  std::vector<std::vector<std::size_t>> later(n);
  std::vector<int> waits(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i != j && follows(pending_[i], pending_[j])) {
        later[j].push_back(i);
        ++waits[i];
      }
    }
  }
  std::vector<int> ordered;
  std::vector<bool> placed(n, false);
  std::priority_queue<std::size_t, std::vector<std::size_t>, std::greater<>> free;
  for (std::size_t i = 0; i < n; ++i) {
    if (waits[i] == 0) free.push(i);
  }
  while (ordered.size() < n) {
    std::size_t next = 0;
    if (!free.empty()) {
      next = free.top();
      free.pop();
    } else {
      while (placed[next]) ++next;  // a cycle: the first one left
    }
    if (placed[next]) continue;
    placed[next] = true;
    ordered.push_back(pending_[next]);
    for (std::size_t k : later[next]) {
      if (--waits[k] == 0 && !placed[k]) free.push(k);
    }
  }
  pending_ = std::move(ordered);
}

// The executor's world is authoritative: after it undid work the backend hears which operators
// and the state the executor now assumes, and makes its own world agree (docs/backends.md).
void Executor::tell_backend(std::vector<int> undone) {
  std::string ops = "[";
  for (std::size_t i = 0; i < undone.size(); ++i) {
    ops += (i ? "," : "") + std::to_string(undone[i]);
  }
  trace_.add(line("backend_retract").raw("ops", ops + "]"));
  backend_.retract(Retraction{plan_, std::move(undone), running_ops(), state_});
}

void Executor::exhausted(int id) {
  const std::string& reason = st(id).reasons.back();
  if (options_.on_exhausted == OnExhausted::replan && try_replan(id, reason)) return;
  const Operator& o = op(id);
  std::string report = "operator " + std::to_string(id) + " " + o.label + " on ";
  auto names = agent_names(o);
  for (std::size_t i = 0; i < names.size(); ++i) report += (i ? "+" : "") + names[i];
  report += " failed " + std::to_string(st(id).failures) + " of " +
            std::to_string(max_attempts(id)) + " attempts (";
  for (std::size_t i = 0; i < st(id).reasons.size(); ++i) {
    report += (i ? ", " : "") + st(id).reasons[i];
  }
  fail_plan(report + ")");
}

// --- replanning -------------------------------------------------------------------------------

std::vector<int> Executor::running_ops() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < ops_.size(); ++i) {
    if (ops_[i].phase == Phase::running) out.push_back(static_cast<int>(i));
  }
  return out;
}

bool Executor::try_replan(int id, const std::string& reason) {
  if (!replanner_ || result_.summary.replans >= options_.max_replans) return false;
  ReplanRequest request{plan_,  id, assumed_state(), pending_, op(id).path,
                        reason, {}, running_ops()};
  if (!request.subtask.empty()) request.subtask.pop_back();
  std::optional<Replacement> r = replanner_->replan(request);
  if (!r) {
    trace_.add(line("replan_failed")
                   .num("op", id)
                   .str("label", op(id).label)
                   .str("why", replanner_->why_not()));
    return false;
  }
  st(id).phase = Phase::dropped;
  pending_.erase(std::remove(pending_.begin(), pending_.end(), id), pending_.end());
  ++result_.summary.replans;
  trace_.add(line("replanned")
                 .num("op", id)
                 .str("label", op(id).label)
                 .str("task", r->task)
                 .str("reason", reason)
                 .num("dropped", static_cast<std::int64_t>(r->drop.size()))
                 .num("added", static_cast<std::int64_t>(r->add.size())));
  std::vector<int> added = apply_replacement(std::move(*r));
  st(id).replaced_by = std::move(added);
  return true;
}

// The person answered an ask point differently from the planner's choice: the task is planned
// again with the answer as its outcome. Without a replanner (or when that fails) the plan's
// choice stands.
void Executor::replan_answer(std::size_t k, const std::string& value) {
  std::string task = plan_.asks[k].task;
  if (!replanner_ || result_.summary.replans >= options_.max_replans) {
    trace_.add(line("note").str("text", "no replanner: " + task + " keeps the plan's choice"));
    return;
  }
  ReplanRequest request{plan_,    -1,    assumed_state(), pending_, plan_.asks[k].path,
                        "answer", value, running_ops()};
  request.subtask.push_back(task);
  std::optional<Replacement> r = replanner_->replan(request);
  if (!r) {
    trace_.add(
        line("replan_failed").num("op", -1).str("label", task).str("why", replanner_->why_not()));
    return;
  }
  ++result_.summary.replans;
  trace_.add(line("replanned")
                 .num("op", -1)
                 .str("label", task)
                 .str("task", r->task)
                 .str("reason", "answer " + value)
                 .num("dropped", static_cast<std::int64_t>(r->drop.size()))
                 .num("added", static_cast<std::int64_t>(r->add.size())));
  apply_replacement(std::move(*r));
}

// The state a re-planning starts from: the live state with the effects of every running operator
// assumed, in the order they started. Those operators are not re-planned (the replanner leaves a
// task with a running operator alone) and finish or are retried first, so a plan made from the
// live state alone would redo or contradict what they are doing.
std::vector<int> Executor::assumed_state() const {
  std::vector<int> out = state_;
  std::vector<int> running = running_ops();
  std::sort(running.begin(), running.end(), [&](int a, int b) {
    return st(a).started < st(b).started || (st(a).started == st(b).started && a < b);
  });
  for (int id : running) {
    for (const Atom& a : op(id).effects) {
      auto f = static_cast<std::size_t>(a.fact);
      if (f >= out.size()) out.resize(f + 1, plan_.false_value());
      out[f] = a.value;
    }
  }
  return out;
}

std::vector<int> Executor::apply_replacement(Replacement r) {
  std::vector<int> dropped;
  for (int d : r.drop) {
    if (d < 0 || d >= static_cast<int>(ops_.size()) || st(d).phase != Phase::pending) continue;
    st(d).phase = Phase::dropped;
    pending_.erase(std::remove(pending_.begin(), pending_.end(), d), pending_.end());
    trace_.add(line("operator_dropped").num("op", d).str("label", op(d).label));
    dropped.push_back(d);
  }
  for (AskPoint& a : r.asks) {
    plan_.asks.push_back(std::move(a));
    asks_.push_back(AskPhase::open);
  }
  std::vector<int> added;
  for (Operator& o : r.add) {
    o.id = static_cast<int>(plan_.ops.size());
    if (o.label.empty()) o.label = make_label(o.name, o.params);
    plan_.ops.push_back(o);
    add_op_state(plan_.ops.back());
    added.push_back(o.id);
    TraceLine added_line = line("operator_added");
    added_line.num("op", o.id).str("label", o.label).strs("agents", agent_names(o));
    if (!o.variant.empty()) added_line.str("variant", o.variant);
    trace_.add(std::move(added_line));
  }
  pending_.insert(pending_.begin(), added.begin(), added.end());
  state_.resize(plan_.facts.size(), plan_.false_value());
  writer_.resize(plan_.facts.size(), -1);
  for (int d : dropped) st(d).replaced_by = added;
  return added;
}

// --- world state ------------------------------------------------------------------------------

void Executor::apply_effects(int id) {
  for (const Atom& a : op(id).effects) set_fact(a.fact, a.value, id, -1);
}

void Executor::set_fact(int fact, int value, int writer, int cause) {
  auto f = static_cast<std::size_t>(fact);
  if (f >= state_.size()) {
    state_.resize(f + 1, plan_.false_value());
    writer_.resize(f + 1, -1);
  }
  writer_[f] = writer;
  if (state_[f] == value) return;
  state_[f] = value;
  TraceLine l = line("world");
  l.str("fact", plan_.facts[f]).str("value", plan_.values[static_cast<std::size_t>(value)]);
  if (cause >= 0) {
    l.num("retracted_by", cause);
  } else {
    l.num("op", writer);
  }
  trace_.add(std::move(l));
}

// --- late failures (an operator that succeeded is reported wrong) ----------------------------

void Executor::on_error_button(const WorldEvent& w) {
  int agent = plan_.find_agent(w.agent);
  int target = w.op;
  if (target < 0 && agent >= 0) target = attribute_press(agent);
  TraceLine l = line("error_button");
  l.str("agent", w.agent).num("op", target);
  trace_.add(std::move(l));
  if (target < 0 || target >= static_cast<int>(ops_.size())) return;
  st(target).pressed = true;
  if (st(target).phase == Phase::running) {
    backend_.cancel(target, st(target).attempt);
    end_running(target);
    tell_backend({target});
    failed(target, "human-error");
  } else if (st(target).phase == Phase::done) {
    late_failure(target);
  }
}

// A press that names only the arm (a real person presses a button on an arm): the operator the
// arm is running; otherwise, when the arm holds a part, the operator that grasped it (followed
// back through hand-overs), since what is wrong with a part in the gripper was wrong since it
// was grasped; otherwise the arm's last finished operator, which put its last part where it is.
int Executor::attribute_press(int agent) const {
  if (int r = running_on(agent); r >= 0) return r;
  if (int g = grasp_of_held(agent); g >= 0) return g;
  return last_done_by(agent);
}

// The done operator that took hold of the part the arm holds: the writer of the true
// `holding(ARM, PART)` fact and, while that writer needed another `holding(_, PART)`, the
// writer of that one. -1 when the arm holds nothing.
int Executor::grasp_of_held(int agent) const {
  const std::string prefix = "holding(" + plan_.agents[static_cast<std::size_t>(agent)] + ", ";
  for (std::size_t f = 0; f < state_.size() && f < plan_.facts.size(); ++f) {
    const std::string& name = plan_.facts[f];
    if (state_[f] == plan_.true_value() && writer_[f] >= 0 && name.starts_with(prefix) &&
        name.ends_with(")")) {
      return grasp_of(static_cast<int>(f));
    }
  }
  return -1;
}

// The done operator that grasped the part of the true fact `holding(ARM, PART)`: its writer,
// followed back while that writer itself needed a `holding(_, PART)` (a hand-over goes back to
// the get before it). -1 when the fact is not true or the initial state wrote it.
int Executor::grasp_of(int fact) const {
  auto f = static_cast<std::size_t>(fact);
  if (f >= state_.size() || state_[f] != plan_.true_value()) return -1;
  const std::string& name = plan_.facts[f];
  auto comma = name.find(", ");
  if (!name.starts_with("holding(") || comma == std::string::npos) return -1;
  const std::string suffix = name.substr(comma);  // ", PART)"
  int writer = writer_[f];
  for (int guard = 0; writer >= 0 && guard <= static_cast<int>(ops_.size()); ++guard) {
    if (st(writer).phase != Phase::done) return -1;
    const Operator& o = op(writer);
    const OpState& s = st(writer);
    int next = -1;
    for (std::size_t i = 0; i < o.pre.size() && i < s.pre_writers.size(); ++i) {
      const std::string& pre = plan_.facts[static_cast<std::size_t>(o.pre[i].fact)];
      if (o.pre[i].value == plan_.true_value() && pre.starts_with("holding(") &&
          pre.ends_with(suffix)) {
        next = s.pre_writers[i];
      }
    }
    if (next < 0 || st(next).phase != Phase::done) break;
    writer = next;
  }
  return writer;
}

// The grasp whose part an operator that failed with `grasp-lost` dropped: the operator needed
// `holding(ARM, PART)` for one of its own arms, so the part was in that gripper when it started
// and is not any more. -1 when it needed no part in a gripper (a `get` that lost its part left
// the world as it was).
int Executor::grasp_lost_by(int id) const {
  const Operator& o = op(id);
  for (const Atom& a : o.pre) {
    if (a.value != plan_.true_value()) continue;
    const std::string& name = plan_.facts[static_cast<std::size_t>(a.fact)];
    for (int agent : o.agents) {
      const std::string prefix = "holding(" + plan_.agents[static_cast<std::size_t>(agent)] + ", ";
      if (!name.starts_with(prefix)) continue;
      if (int g = grasp_of(a.fact); g >= 0) return g;
    }
  }
  return -1;
}

int Executor::running_on(int agent) const {
  return agent_op_[static_cast<std::size_t>(agent)];
}

int Executor::last_done_by(int agent) const {
  for (auto it = done_order_.rbegin(); it != done_order_.rend(); ++it) {
    const auto& agents = op(*it).agents;
    if (std::find(agents.begin(), agents.end(), agent) != agents.end()) return *it;
  }
  return -1;
}

// Whether operator `x` (done after the group's members, or running) depends on the retracted
// `group`: one of its preconditions was written by a member, or one of its effects undoes a
// precondition of a member (a release that lets go of the frame the redone mounts need held).
bool Executor::relies_on(int x, const std::vector<int>& group) const {
  auto in_group = [&](int g) { return std::find(group.begin(), group.end(), g) != group.end(); };
  const auto& sup = st(x).supporters;
  if (std::any_of(sup.begin(), sup.end(), in_group)) return true;
  for (const Atom& e : op(x).effects) {
    for (int g : group) {
      for (const Atom& p : op(g).pre) {
        if (p.fact == e.fact && p.value != e.value) return true;
      }
    }
  }
  return false;
}

// `id`, which ran while the retracted `group` was done, goes back behind every operator of the
// group except those the plan puts after it: following them would be a cycle. Behind the whole
// rest, not only what it relied on: the plan's order between it and the others may have run
// through operators that stay done.
void Executor::wait_behind(int id, const std::vector<int>& group) {
  OpState& s = st(id);
  for (int g : group) {
    if (!after_in_plan(g, id)) s.after.push_back(g);
  }
}

// Whether the plan orders `x` after `y`: a path of plan edges from `x` back to `y`.
bool Executor::after_in_plan(int x, int y) const {
  std::vector<int> todo{x};
  std::vector<bool> seen(ops_.size(), false);
  while (!todo.empty()) {
    int at = todo.back();
    todo.pop_back();
    for (int d : op(at).deps) {
      if (d == y) return true;
      if (d >= 0 && d < static_cast<int>(seen.size()) && !seen[static_cast<std::size_t>(d)]) {
        seen[static_cast<std::size_t>(d)] = true;
        todo.push_back(d);
      }
    }
  }
  return false;
}

std::vector<int> Executor::dependents_of(int id) const {
  std::vector<int> group{id};
  auto it = std::find(done_order_.begin(), done_order_.end(), id);
  for (++it; it < done_order_.end(); ++it) {
    if (relies_on(*it, group)) group.push_back(*it);
  }
  return group;
}

void Executor::late_failure(int id) {
  std::vector<int> group = retract_with_dependents(id, id, "reported wrong");
  // The dependents go back at the top in the order they ran (each ran after what it relied on),
  // and the reported operator before them (failed() reschedules it).
  put_back_at_top({group.begin() + 1, group.end()});
  tell_backend(group);
  failed(id, "human-error");
}

// An operator that failed with `grasp-lost` while it moved or held a part (a vacuum that opens
// during `hold`): the part is not in the gripper any more, so the grasp that took it is undone
// as after a late error -- it and what relied on it go back to the top of the list in the order
// they ran, the failed operator behind them -- and the backend is told what was undone, the
// failed attempt with it. The failure counts against the failed operator, not the grasp.
void Executor::lost_grasp(int id, int grasp, const std::string& reason) {
  std::vector<int> group =
      retract_with_dependents(grasp, id, "its part was lost by " + op(id).label);
  put_back_at_top(group);
  OpState& s = st(id);
  wait_behind(id, group);  // the legs' passes after a lost frame's hold come after the hold
  s.tainted = false;
  group.push_back(id);
  tell_backend(group);
  failed(id, reason);
}

// Retracts the done operator `id` and every done operator that relied on it (the group, `id`
// first, the rest in the order they ran): they become pending (not yet in the list), running
// operators that relied on them are tainted, and the world is rebuilt without them. `cause` is
// the operator traced as the cause of `id`'s retraction, `why` the reason.
std::vector<int> Executor::retract_with_dependents(int id, int cause, const std::string& why) {
  std::vector<int> group = dependents_of(id);
  auto in_group = [&](int x) { return std::find(group.begin(), group.end(), x) != group.end(); };
  for (int r : group) {
    st(r).phase = Phase::pending;
    st(r).cause = r == id ? -1 : id;
    ++result_.summary.retractions;
    trace_.add(line("operator_retracted")
                   .num("op", r)
                   .str("label", op(r).label)
                   .num("cause", r == id ? cause : id)
                   .str("why", r == id ? why : "relied on a retracted operator"));
  }
  for (std::size_t i = 0; i < ops_.size(); ++i) {
    OpState& s = ops_[i];
    if (s.phase == Phase::running && relies_on(static_cast<int>(i), group)) {
      s.tainted = true;
      s.cause = id;
      wait_behind(static_cast<int>(i), group);  // a retracted pass may need this orient
    }
  }
  done_order_.erase(std::remove_if(done_order_.begin(), done_order_.end(), in_group),
                    done_order_.end());
  rebuild_world(id);
  return group;
}

void Executor::rebuild_world(int cause) {
  std::vector<int> target(state_.size(), plan_.false_value());
  std::vector<int> writers(state_.size(), -1);
  for (const Atom& a : plan_.initial) target[static_cast<std::size_t>(a.fact)] = a.value;
  for (int d : done_order_) {
    for (const Atom& a : op(d).effects) {
      target[static_cast<std::size_t>(a.fact)] = a.value;
      writers[static_cast<std::size_t>(a.fact)] = d;
    }
  }
  for (std::size_t f = 0; f < state_.size(); ++f) {
    set_fact(static_cast<int>(f), target[f], writers[f], cause);
  }
}

// --- world events: error channel, preferences, answers, backend loss --------------------------

void Executor::on_world(const WorldEvent& w) {
  switch (w.kind) {
    case WorldKind::error_button:
      on_error_button(w);
      break;
    case WorldKind::preference:
      on_preference(w);
      break;
    case WorldKind::answer:
      on_answer(w);
      break;
    case WorldKind::force:
      on_force(w);
      break;
    case WorldKind::note:
      trace_.add(line("note").str("text", w.value));
      break;
  }
}

namespace {

std::string given_text(const std::vector<std::pair<std::string, std::string>>& given) {
  auto sorted = given;
  std::sort(sorted.begin(), sorted.end());
  std::string out;
  for (const auto& [k, v] : sorted) out += (out.empty() ? "" : ",") + k + "=" + v;
  return out;
}

}  // namespace

// A completed run's confirmations (docs/runtime.md, "Preference models"): every task the plan's
// networks chose whose operators all ran, none pressed on, that was not asked (its answer
// counted) and that no preference feedback disagreed with; then every operator whose variant
// the plan chose, likewise. Each adds the confirmation weight to its outcome in the row.
void Executor::confirm_choices() {
  if (!preferences_) return;
  for (const Choice& c : plan_.choices) {
    const std::string key = c.network + "|" + c.node + "|" + given_text(c.given);
    if (std::find(disagreements_.begin(), disagreements_.end(), key) != disagreements_.end())
      continue;
    bool asked = false;
    for (const AskPoint& a : plan_.asks) {
      asked = asked || (a.op < 0 && a.task == c.task && a.path.size() < c.path.size() &&
                        std::equal(a.path.begin(), a.path.end(), c.path.begin()));
    }
    bool ran = false, accepted = !asked;
    for (std::size_t i = 0; i < plan_.ops.size() && accepted; ++i) {
      const Operator& o = plan_.ops[i];
      if (o.path.size() < c.path.size() ||
          !std::equal(c.path.begin(), c.path.end(), o.path.begin()))
        continue;
      ran = true;
      accepted = ops_[i].phase == Phase::done && !ops_[i].pressed;
    }
    if (ran && accepted)
      learn("confirmation", c.network, c.node, c.given, c.value,
            preferences_->confirmation_weight());
  }
  for (int id : done_order_) {
    const Operator& o = op(id);
    const OpState& s = st(id);
    if (o.variant.empty() || o.variant_given.empty() || s.pressed || s.variant_ask >= 0) continue;
    const std::string key =
        o.variant_network + "|" + o.variant_node + "|" + given_text(o.variant_given);
    if (std::find(disagreements_.begin(), disagreements_.end(), key) != disagreements_.end())
      continue;
    learn("confirmation", o.variant_network, o.variant_node, o.variant_given, o.variant,
          preferences_->confirmation_weight());
  }
}

// The force interaction: the person's pull ("release") on an arm that is passing a part (a
// running joint operation of the arm and the person) lets the backend open the gripper, and the
// operator completes when the backend reports it. A pull on an arm that is not passing, twice in
// one attempt, or that the backend cannot act on (the gripper holds nothing, the arm is not at
// the pass pose) completes nothing and is traced as ignored with the reason.
void Executor::on_force(const WorldEvent& w) {
  TraceLine l = line("force");
  l.str("agent", w.agent).str("pattern", w.value);
  std::string ignored;
  int agent = plan_.find_agent(w.agent);
  int id = agent >= 0 ? running_on(agent) : -1;
  if (w.value != kReleasePattern) {
    ignored = "no operator waits for the pattern '" + w.value + "'";
  } else if (agent < 0) {
    ignored = "'" + w.agent + "' is not an agent of the plan";
  } else if (id < 0) {
    ignored = w.agent + " is not passing a part (it is idle)";
  } else if (release_arm(plan_, op(id)) != agent) {
    ignored = w.agent + " is not passing a part (it runs " + op(id).label + ")";
  } else if (st(id).pulled) {
    ignored = op(id).label + " is already released";
  } else {
    ignored = backend_.release(op(id), st(id).attempt);
  }
  if (id >= 0) l.num("op", id);
  if (ignored.empty()) {
    st(id).pulled = true;
  } else {
    l.str("ignored", ignored);
  }
  trace_.add(std::move(l));
}

void Executor::on_preference(const WorldEvent& w) {
  disagreements_.push_back(w.network + "|" + w.node + "|" + given_text(w.given));
  std::string given;
  for (const auto& [k, v] : w.given) given += (given.empty() ? "" : ",") + k + "=" + v;
  trace_.add(line("feedback")
                 .str("network", w.network)
                 .str("node", w.node)
                 .str("given", given)
                 .str("preferred", w.value));
  if (!preferences_) {
    trace_.add(line("bn_update").str("network", w.network).str("error", "no models loaded"));
    return;
  }
  PreferenceUpdate u = preferences_->apply(w);
  TraceLine l = line("bn_update");
  l.str("network", w.network).str("node", w.node).num("row", u.row).flag("saved", u.saved);
  if (!u.error.empty()) l.str("error", u.error);
  trace_.add(std::move(l));
}

// An answer or a confirmation counted into a network, traced as `bn_update` with `from`.
void Executor::learn(const std::string& from, const std::string& network, const std::string& node,
                     const std::vector<std::pair<std::string, std::string>>& given,
                     const std::string& value, double weight) {
  if (!preferences_) return;
  PreferenceUpdate u = preferences_->learn(network, node, given, value, weight);
  TraceLine l = line("bn_update");
  l.str("network", network).str("node", node).num("row", u.row).flag("saved", u.saved);
  l.str("from", from).str("value", value);
  if (!u.error.empty()) l.str("error", u.error);
  trace_.add(std::move(l));
}

// An answer is training data for the network that was asked (docs/runtime.md, "Preference
// models"), whether or not it agrees with the plan. A variant's answer picks the variant of
// its operator, which has not started; a task's answer other than the plan's re-plans the task.
void Executor::on_answer(const WorldEvent& w) {
  for (std::size_t k = 0; k < plan_.asks.size(); ++k) {
    const AskPoint& ask = plan_.asks[k];
    if (ask.task != w.task || asks_[k] != AskPhase::waiting) continue;
    asks_[k] = AskPhase::answered;
    --asks_waiting_;
    bool as_planned = w.value == ask.chosen;
    const bool known = ask.candidates.count(w.value) > 0;
    trace_.add(
        line("answer").str("task", ask.task).str("value", w.value).flag("as_planned", as_planned));
    if (!known) {
      trace_.add(line("note").str("text", "answer '" + w.value + "' is not an outcome of " +
                                              ask.task + "; the plan's choice stands"));
      return;
    }
    const AskPoint asked = ask;  // replan_answer may add ask points
    if (preferences_ && !asked.given.empty()) {
      learn("answer", asked.network, asked.node, asked.given, w.value,
            preferences_->answer_weight());
    }
    if (asked.op >= 0) {
      if (!as_planned) plan_.ops[static_cast<std::size_t>(asked.op)].variant = w.value;
      return;
    }
    if (!as_planned) replan_answer(k, w.value);
    return;
  }
  trace_.add(line("note").str("text", "answer for no open ask point: " + w.task));
}

// A lost backend (its process died or wrote garbage, the kill button) is the run's failure, not
// an operator's: the running operators are cancelled without counting an attempt against them
// and the report names the backend and its message.
void Executor::on_backend_lost(const std::string& message) {
  trace_.add(line("backend_lost").str("message", message));
  cancel_running("backend lost");
  fail_plan("backend lost (" + backend_.name() + "): " + message);
}

// --- end of the run ---------------------------------------------------------------------------

void Executor::cancel_running(const std::string& why) {
  for (std::size_t i = 0; i < ops_.size(); ++i) {
    if (ops_[i].phase != Phase::running) continue;
    int id = static_cast<int>(i);
    backend_.cancel(id, ops_[i].attempt);
    trace_.add(line("operator_cancelled").num("op", id).str("label", op(id).label).str("why", why));
    end_running(id);
  }
}

void Executor::fail_plan(const std::string& report) {
  if (finished_) return;
  cancel_running("plan failed");
  finished_ = true;
  result_.status = RunStatus::failed;
  result_.report = report;
  trace_.add(line("plan_failed").str("report", report));
}

std::string Executor::blocked_report() const {
  if (pending_.empty()) return "nothing can run";
  int id = pending_.front();
  const Operator& o = op(id);
  std::string out = "blocked: operator " + std::to_string(id) + " " + o.label + " waits for";
  for (const Atom& a : o.pre) {
    auto f = static_cast<std::size_t>(a.fact);
    int value = f < state_.size() ? state_[f] : plan_.false_value();
    if (value == a.value) continue;
    out += " " + plan_.facts[f] + "=" + plan_.values[static_cast<std::size_t>(a.value)] + " (is " +
           plan_.values[static_cast<std::size_t>(value)] + ")";
  }
  for (int d : o.deps) {
    if (st(d).phase != Phase::done && st(d).phase != Phase::dropped) {
      out += " operator " + std::to_string(d);
    }
  }
  return out;
}

void Executor::finish_summary(RunResult& result) {
  Summary& s = result.summary;
  s.makespan = loop_.now();
  s.operators_done = static_cast<int>(done_order_.size());
  s.agents.clear();
  s.human_idle = 0;
  for (std::size_t a = 0; a < plan_.agents.size(); ++a) {
    double u =
        s.makespan > 0 ? static_cast<double>(agent_busy_[a]) / static_cast<double>(s.makespan) : 0;
    s.agents.push_back({plan_.agents[a], agent_busy_[a], u});
    if (plan_.is_human(static_cast<int>(a))) s.human_idle += s.makespan - agent_busy_[a];
  }
  std::string utilisation = "{";
  for (std::size_t a = 0; a < s.agents.size(); ++a) {
    if (a) utilisation += ",";
    append_json_string(utilisation, s.agents[a].name);
    char buf[32];
    std::snprintf(buf, sizeof buf, ":%.4f", s.agents[a].utilisation);
    utilisation += buf;
  }
  utilisation += "}";
  trace_.add(line("summary")
                 .str("status", to_string(result.status))
                 .seconds("makespan", s.makespan)
                 .raw("utilisation", utilisation)
                 .num("operators_done", s.operators_done)
                 .num("attempts", s.attempts)
                 .num("failures", s.failures)
                 .num("retractions", s.retractions)
                 .num("replans", s.replans)
                 .seconds("human_idle", s.human_idle));
}

}  // namespace coplan::exec
