#include "runtime/backends/scripted.hpp"

#include <algorithm>
#include <cmath>

namespace coplan::backends {

bool matches(const std::string& pattern, const exec::Operator& op) {
  return pattern == "*" || pattern == op.label || pattern == op.name ||
         pattern == std::to_string(op.id);
}

bool pull_scripted(const FaultScript& script, const exec::Plan& plan, const exec::Operator& op,
                   int attempt) {
  int arm = exec::release_arm(plan, op);
  if (arm < 0) return false;
  const std::string& name = plan.agents[static_cast<std::size_t>(arm)];
  return std::any_of(script.events.begin(), script.events.end(), [&](const ScriptedEvent& e) {
    return e.event.kind == exec::WorldKind::force && e.event.value == exec::kReleasePattern &&
           !e.on_start.empty() && e.on_attempt == attempt && matches(e.on_start, op) &&
           (e.event.agent.empty() || e.event.agent == name);
  });
}

exec::WorldEvent scripted_world_event(const ScriptedEvent& e, const exec::Plan& plan,
                                      const exec::Operator* on) {
  exec::WorldEvent w = e.event;
  if (!e.op.empty()) w.op = plan.find_op(e.op);
  if (w.kind == exec::WorldKind::force && w.agent.empty() && on) {
    int arm = exec::release_arm(plan, *on);
    if (arm < 0 && !on->agents.empty()) arm = on->agents.front();
    if (arm >= 0) w.agent = plan.agents[static_cast<std::size_t>(arm)];
  }
  return w;
}

namespace {

Micros to_micros(double seconds) {
  return static_cast<Micros>(std::llround(seconds * 1e6));
}

}  // namespace

ScriptedBackend::ScriptedBackend(FaultScript script, std::uint64_t seed)
    : script_(std::move(script)), rng_(seed * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL) {}

double ScriptedBackend::uniform() {
  // splitmix64: the same numbers on every platform.
  std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

std::string ScriptedBackend::open(exec::EventLoop& loop, const exec::Plan& plan) {
  loop_ = &loop;
  plan_ = &plan;
  world_.assign(plan.facts.size(), plan.false_value());
  reported_.clear();
  for (const exec::Atom& a : plan.initial) world_[static_cast<std::size_t>(a.fact)] = a.value;
  passes_.clear();
  for (const ScriptedEvent& e : script_.events) {
    if (e.at >= 0 && e.on_start.empty()) schedule(e, to_micros(e.at));
  }
  return "";
}

void ScriptedBackend::schedule(const ScriptedEvent& e, Micros at, const exec::Operator* on) {
  if (e.never) return;  // the person does not take the part
  loop_->post_at(at, exec::world_event(scripted_world_event(e, *plan_, on)));
}

Micros ScriptedBackend::duration_of(const exec::Operator& op) {
  Micros d = op.duration;
  if (auto it = script_.durations.find(op.label); it != script_.durations.end()) {
    d = to_micros(it->second);
  } else if (auto by_name = script_.durations.find(op.name); by_name != script_.durations.end()) {
    d = to_micros(by_name->second);
  }
  if (script_.jitter > 0) {
    double f = 1.0 + script_.jitter * (2.0 * uniform() - 1.0);
    d = static_cast<Micros>(std::llround(static_cast<double>(d) * f));
  }
  return std::max<Micros>(d, 0);
}

const ScriptedFailure* find_failure(const FaultScript& script, const exec::Operator& op,
                                    int attempt) {
  for (const ScriptedFailure& f : script.failures) {
    if (!matches(f.op, op) || (!f.variant.empty() && f.variant != op.variant)) continue;
    if (f.attempts.empty() ||
        std::find(f.attempts.begin(), f.attempts.end(), attempt) != f.attempts.end()) {
      return &f;
    }
  }
  return nullptr;
}

const ScriptedFailure* ScriptedBackend::failure_for(const exec::Operator& op, int attempt) const {
  return find_failure(script_, op, attempt);
}

void ScriptedBackend::start(const exec::Operator& op, int attempt) {
  Micros now = loop_->now();
  for (const ScriptedEvent& e : script_.events) {
    if (!e.on_start.empty() && e.on_attempt == attempt && matches(e.on_start, op)) {
      schedule(e, now + to_micros(e.delay), &op);
    }
  }
  Micros d = duration_of(op);
  const ScriptedFailure* f = failure_for(op, attempt);
  int arm = exec::release_arm(*plan_, op);
  if (!f && arm >= 0) {
    // A pass: the arm is at the pass pose after its duration and waits for the person's pull,
    // which the scripted person gives as it arrives unless the script says otherwise.
    passes_[op.id] = {attempt, now + d};
    if (!person_external_ && !pull_scripted(script_, *plan_, op, attempt)) {
      exec::WorldEvent w;
      w.kind = exec::WorldKind::force;
      w.agent = plan_->agents[static_cast<std::size_t>(arm)];
      w.value = exec::kReleasePattern;
      loop_->post_at(now + d, exec::world_event(std::move(w)));
    }
  } else if (!f) {
    loop_->post_at(now + d, exec::completion(op.id, attempt, true));
    reported_[op.id] = {attempt, now + d, op.effects};
  } else if (!f->hang) {
    Micros at = f->after >= 0 ? to_micros(f->after) : d;
    loop_->post_at(now + at, exec::completion(op.id, attempt, false, f->reason));
  }
}

std::string ScriptedBackend::release(const exec::Operator& op, int attempt) {
  auto it = passes_.find(op.id);
  if (it == passes_.end() || it->second.attempt != attempt) {
    return "the backend is not passing with " + op.label;
  }
  const int arm_id = exec::release_arm(*plan_, op);
  if (arm_id < 0 || static_cast<std::size_t>(arm_id) >= plan_->agents.size()) {
    return op.label + " has no arm that lets go of the part";
  }
  const std::string& arm = plan_->agents[static_cast<std::size_t>(arm_id)];
  const std::vector<int>& now_world = world();
  for (const exec::Atom& a : op.pre) {
    auto f = static_cast<std::size_t>(a.fact);
    if (a.fact < 0 || f >= plan_->facts.size()) continue;
    const std::string& fact = plan_->facts[f];
    int value = f < now_world.size() ? now_world[f] : plan_->false_value();
    if (fact.starts_with("holding(" + arm + ",") && value != a.value) {
      return arm + " holds nothing to pass (" + fact + " is " +
             plan_->values[static_cast<std::size_t>(value)] + ")";
    }
  }
  Micros end = std::max(loop_->now(), it->second.arrives);
  passes_.erase(it);
  loop_->post_at(end, exec::completion(op.id, attempt, true));
  reported_[op.id] = {attempt, end, op.effects};
  return "";
}

bool ScriptedBackend::waits_for_pull(int op, int attempt) const {
  auto it = passes_.find(op);
  return it != passes_.end() && it->second.attempt == attempt && loop_->now() >= it->second.arrives;
}

void ScriptedBackend::cancel(int op, int attempt) {
  ++cancelled_;
  if (auto p = passes_.find(op); p != passes_.end() && p->second.attempt == attempt) {
    passes_.erase(p);
  }
  auto it = reported_.find(op);
  if (it != reported_.end() && it->second.attempt == attempt) reported_.erase(it);
}

void ScriptedBackend::apply(const std::vector<exec::Atom>& effects) {
  for (const exec::Atom& a : effects) {
    auto f = static_cast<std::size_t>(a.fact);
    if (f >= world_.size()) world_.resize(f + 1, 0);
    world_[f] = a.value;
  }
}

// A reported success whose operator the executor no longer counts as running was delivered (a
// completion the executor rejects is always cancelled first): its effects are in the world now.
template <class Take>
void ScriptedBackend::apply_reported(Take take) {
  std::vector<std::pair<Micros, int>> order;  // (end, operator): the order they ended
  for (const auto& [id, rep] : reported_) {
    if (take(id, rep)) order.emplace_back(rep.end, id);
  }
  std::sort(order.begin(), order.end());
  for (const auto& [end, id] : order) {
    apply(reported_[id].effects);
    reported_.erase(id);
  }
}

void ScriptedBackend::settle(const std::vector<int>& running) {
  apply_reported([&](int id, const Reported&) {
    return std::find(running.begin(), running.end(), id) == running.end();
  });
}

// The executor's state wins, except for facts that an operator still under way will write.
void ScriptedBackend::retract(const exec::Retraction& r) {
  settle(r.running);
  std::vector<char> busy(r.state.size(), 0);
  for (const auto& [id, rep] : reported_) {
    for (const exec::Atom& a : rep.effects) {
      if (static_cast<std::size_t>(a.fact) < busy.size())
        busy[static_cast<std::size_t>(a.fact)] = 1;
    }
  }
  if (world_.size() < r.state.size()) world_.resize(r.state.size(), 0);
  for (std::size_t f = 0; f < r.state.size(); ++f) {
    if (!busy[f]) world_[f] = r.state[f];
  }
}

const std::vector<int>& ScriptedBackend::world() {
  Micros now = loop_ ? loop_->now() : 0;
  apply_reported([&](int, const Reported& rep) { return rep.end <= now; });
  return world_;
}

void ScriptedBackend::ask(const exec::AskPoint& ask) {
  exec::WorldEvent w;
  w.kind = exec::WorldKind::answer;
  w.task = ask.task;
  auto it = script_.answers.find(ask.task);
  w.value = it != script_.answers.end() ? it->second : ask.chosen;
  loop_->post_after(to_micros(script_.answer_delay), exec::world_event(std::move(w)));
}

}  // namespace coplan::backends
