// The person at the terminal as the human agent (docs/backends.md): a decorator over a robot
// backend. Operators of human agents are not passed on; the terminal names the action and the
// person confirms it (Enter = done, `f` = failed). A pass (a joint operation of an arm and the
// person) goes to the robot backend, whose arm waits at the pass pose, and the terminal asks the
// person to take the part: Enter is their pull, sent as the `release` on the arm. At any time `l` /
// `r` press the error button of the left / right arm, and at an ask point the person types an
// outcome. Input is read line by line (from a pipe too); lines that cannot be used yet (an Enter
// while no action waits, an outcome before the question) wait their turn. At the end of input the
// run is stopped as soon as it waits for the person. Needs the real clock.
#pragma once

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "runtime/executor/backend.hpp"

namespace coplan::backends {

class TerminalHuman : public exec::ForwardingBackend {
 public:
  // Reads commands from file descriptor `in` and writes prompts to `out`.
  TerminalHuman(std::unique_ptr<exec::Backend> robot, int in, std::ostream& out);
  ~TerminalHuman() override;

  std::string name() const override { return inner().name() + "+terminal"; }
  // The person types at their own pace: the run is on the real clock.
  bool supports_virtual_clock() const override { return false; }
  std::string open(exec::EventLoop& loop, const exec::Plan& plan) override;
  void start(const exec::Operator& op, int attempt) override;
  void cancel(int op, int attempt) override;
  void ask(const exec::AskPoint& ask) override;
  void close() override;

 private:
  struct Waiting {
    int op, attempt;
    std::string label;
    std::string arm;  // a pass: the arm whose part the person takes ("" otherwise)
  };
  bool is_human(const exec::Operator& op) const;
  std::string arm(const std::string& side) const;
  bool is_outcome(const std::string& word) const;
  void read_loop();
  void pump();                         // mutex held
  bool take(const std::string& line);  // mutex held; false: the line must wait
  void say(const std::string& text);
  void prompt();  // mutex held

  int in_;
  std::ostream& out_;
  exec::EventLoop* loop_ = nullptr;
  const exec::Plan* plan_ = nullptr;
  std::mutex mutex_;
  std::deque<std::string> input_;
  std::deque<Waiting> waiting_;
  std::vector<exec::AskPoint> asks_;
  bool eof_ = false, stopped_ = false;
  std::atomic<bool> closing_{false};
  std::thread reader_;
};

}  // namespace coplan::backends
