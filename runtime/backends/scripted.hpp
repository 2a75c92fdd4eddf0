// The scripted backend: performs every operator (robot arms and a simulated human) on the
// executor's timers, driven by a fault script. Works under both clocks; under the virtual clock
// a seed makes runs byte-identical.
#pragma once

#include <cstdint>

#include "runtime/backends/fault_script.hpp"
#include "runtime/executor/backend.hpp"

namespace coplan::backends {

class ScriptedBackend : public exec::Backend {
 public:
  ScriptedBackend(FaultScript script, std::uint64_t seed);

  std::string name() const override { return "scripted"; }
  bool supports_virtual_clock() const override { return true; }
  std::string open(exec::EventLoop& loop, const exec::Plan& plan) override;
  void start(const exec::Operator& op, int attempt) override;
  void cancel(int op, int attempt) override;
  void ask(const exec::AskPoint& ask) override;

  int cancelled() const { return cancelled_; }

 private:
  Micros duration_of(const exec::Operator& op);
  const ScriptedFailure* failure_for(const exec::Operator& op, int attempt) const;
  void schedule(const ScriptedEvent& e, Micros at);
  double uniform();

  FaultScript script_;
  std::uint64_t rng_;
  exec::EventLoop* loop_ = nullptr;
  const exec::Plan* plan_ = nullptr;
  int cancelled_ = 0;
};

bool matches(const std::string& pattern, const exec::Operator& op);
// The script's failure for this attempt of the operator (its label or name, its variant when the
// failure names one, the attempt when it lists some), or nullptr. Every backend that reads fault
// scripts applies failures through this.
const ScriptedFailure* find_failure(const FaultScript& script, const exec::Operator& op,
                                    int attempt);

}  // namespace coplan::backends
