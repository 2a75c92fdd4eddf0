#include "runtime/backends/terminal_human.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>

namespace coplan::backends {

namespace {

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

constexpr const char* kHelp =
    "terminal: Enter = the action is done, f = it failed, l / r = error on the left / right arm, "
    "an outcome answers the question";

}  // namespace

// The arm on that side: the first robot agent whose name contains `side` ("left_arm").
std::string TerminalHuman::arm(const std::string& side) const {
  for (std::size_t a = 0; a < plan_->agents.size(); ++a) {
    if (!plan_->is_human(static_cast<int>(a)) && plan_->agents[a].find(side) != std::string::npos) {
      return plan_->agents[a];
    }
  }
  return side + "_arm";
}

bool TerminalHuman::is_outcome(const std::string& word) const {
  return std::any_of(plan_->asks.begin(), plan_->asks.end(),
                     [&](const exec::AskPoint& a) { return a.candidates.count(word) > 0; });
}

TerminalHuman::TerminalHuman(std::unique_ptr<exec::Backend> robot, int in, std::ostream& out)
    : ForwardingBackend(std::move(robot)), in_(in), out_(out) {}

TerminalHuman::~TerminalHuman() {
  closing_ = true;
  if (reader_.joinable()) reader_.join();
}

std::string TerminalHuman::open(exec::EventLoop& loop, const exec::Plan& plan) {
  loop_ = &loop;
  plan_ = &plan;
  inner().set_person_external(true);
  std::string error = inner().open(loop, plan);
  if (!error.empty()) return error;
  say(kHelp);
  reader_ = std::thread([this] { read_loop(); });
  return "";
}

void TerminalHuman::close() {
  closing_ = true;
  if (reader_.joinable()) reader_.join();
  inner().close();
}

bool TerminalHuman::is_human(const exec::Operator& op) const {
  return std::any_of(op.agents.begin(), op.agents.end(), [&](int a) { return plan_->is_human(a); });
}

void TerminalHuman::say(const std::string& text) {
  std::string line = "> " + text + "\n";
  out_ << line << std::flush;
}

void TerminalHuman::start(const exec::Operator& op, int attempt) {
  int arm = exec::release_arm(*plan_, op);
  if (!is_human(op) || arm >= 0) inner().start(op, attempt);
  if (!is_human(op)) return;
  std::lock_guard lock(mutex_);
  if (arm >= 0) {
    // The part is the operator's argument that is not an agent: "take LL from left_arm?".
    std::string part;
    for (const auto& [name, value] : op.params) {
      if (part.empty() && plan_->find_agent(value) < 0) part = value;
    }
    std::string from = plan_->agents[static_cast<std::size_t>(arm)];
    waiting_.push_back(
        {op.id, attempt, "take " + (part.empty() ? op.label : part) + " from " + from, from});
  } else {
    waiting_.push_back({op.id, attempt, op.label, ""});
  }
  prompt();
  pump();
}

void TerminalHuman::cancel(int op, int attempt) {
  std::lock_guard lock(mutex_);
  auto it = std::find_if(waiting_.begin(), waiting_.end(),
                         [&](const Waiting& w) { return w.op == op && w.attempt == attempt; });
  if (it == waiting_.end()) {
    inner().cancel(op, attempt);
    return;
  }
  say("never mind " + it->label + " (cancelled)");
  if (!it->arm.empty()) inner().cancel(op, attempt);
  waiting_.erase(it);
}

void TerminalHuman::ask(const exec::AskPoint& ask) {
  std::lock_guard lock(mutex_);
  asks_.push_back(ask);
  prompt();
  pump();
}

// What the person is asked now: the oldest question first, else the oldest action.
void TerminalHuman::prompt() {
  if (!asks_.empty()) {
    const exec::AskPoint& a = asks_.front();
    std::string options;
    for (const auto& [value, p] : a.candidates) options += (options.empty() ? "" : " / ") + value;
    say("question: " + a.task + "? type " + options + " (the plan expects " + a.chosen + ")");
  } else if (!waiting_.empty() && !waiting_.front().arm.empty()) {
    say(waiting_.front().label + "? [enter when taken]");
  } else if (!waiting_.empty()) {
    say("please " + waiting_.front().label + " -- Enter when done, f if it failed");
  }
}

void TerminalHuman::read_loop() {
  std::string buffer;
  char chunk[256];
  while (!closing_) {
    pollfd p{in_, POLLIN, 0};
    int ready = ::poll(&p, 1, 100);
    if (ready <= 0) continue;
    ssize_t n = ::read(in_, chunk, sizeof chunk);
    std::lock_guard lock(mutex_);
    if (n <= 0) {
      if (!buffer.empty()) input_.push_back(buffer);
      eof_ = true;
      pump();
      return;
    }
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (auto nl = buffer.find('\n'); nl != std::string::npos; nl = buffer.find('\n')) {
      input_.push_back(buffer.substr(0, nl));
      buffer.erase(0, nl + 1);
    }
    pump();
  }
}

// Uses the queued lines in order while they can be used; at the end of input, stops the run
// once it waits for the person.
void TerminalHuman::pump() {
  while (!input_.empty() && take(trim(input_.front()))) input_.pop_front();
  if (eof_ && !stopped_ && (!waiting_.empty() || !asks_.empty())) {
    stopped_ = true;
    say("end of input on the terminal while the run waits for the person; stopping the run");
    exec::Event stop;
    stop.kind = exec::EventKind::stop;
    loop_->post(std::move(stop));
  }
}

bool TerminalHuman::take(const std::string& line) {
  if (line == "l" || line == "r") {
    exec::WorldEvent w;
    w.kind = exec::WorldKind::error_button;
    w.agent = arm(line == "l" ? "left" : "right");
    loop_->post(exec::world_event(std::move(w)));
    return true;
  }
  if (line == "?" || line == "h") {
    say(kHelp);
    return true;
  }
  if (line.empty() || line == "f") {
    if (waiting_.empty()) return false;
    Waiting w = waiting_.front();
    if (!w.arm.empty()) {
      if (line == "f") {
        say("a passed part is taken by pulling it: Enter when you have it; left in the gripper, "
            "the pass fails as not taken");
        return true;
      }
      // The person's pull on the arm: the executor lets the robot backend open the gripper.
      waiting_.pop_front();
      exec::WorldEvent pull;
      pull.kind = exec::WorldKind::force;
      pull.agent = w.arm;
      pull.value = exec::kReleasePattern;
      loop_->post(exec::world_event(std::move(pull)));
      prompt();
      return true;
    }
    waiting_.pop_front();
    loop_->post(
        exec::completion(w.op, w.attempt, line.empty(), line.empty() ? "" : "human-failed"));
    prompt();
    return true;
  }
  if (asks_.empty()) {
    if (is_outcome(line)) return false;  // typed ahead of the question
    say("'" + line + "' is not understood");
    say(kHelp);
    return true;
  }
  exec::AskPoint a = asks_.front();
  if (a.candidates.count(line) == 0 && line != a.chosen) {
    say("'" + line + "' is not an outcome of " + a.task);
    prompt();
    return true;
  }
  asks_.erase(asks_.begin());
  exec::WorldEvent w;
  w.kind = exec::WorldKind::answer;
  w.task = a.task;
  w.value = line;
  loop_->post(exec::world_event(std::move(w)));
  prompt();
  return true;
}

}  // namespace coplan::backends
