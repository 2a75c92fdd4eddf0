// The scripted backend: performs every operator (robot arms and a simulated human) on the
// executor's timers, driven by a fault script. Works under both clocks; under the virtual clock
// a seed makes runs byte-identical. It keeps a world of its own, the plan's facts with the
// effects of every success it reported and the executor accepted, brought back into agreement
// by the executor's retractions (docs/backends.md).
#pragma once

#include <cstdint>
#include <map>
#include <vector>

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
  void retract(const exec::Retraction& r) override;

  int cancelled() const { return cancelled_; }
  // The backend's world: a value index per fact of the executor's plan (facts interned by
  // re-planning are appended), including every success reported before now.
  const std::vector<int>& world();

 private:
  Micros duration_of(const exec::Operator& op);
  const ScriptedFailure* failure_for(const exec::Operator& op, int attempt) const;
  void schedule(const ScriptedEvent& e, Micros at);
  double uniform();
  // A success reported for (op, attempt) at `end`, whose effects count once it is delivered.
  struct Reported {
    int attempt = 0;
    Micros end = 0;
    std::vector<exec::Atom> effects;
  };
  void apply(const std::vector<exec::Atom>& effects);
  // Applies, in the order they ended, the reported successes `take` selects.
  template <class Take>
  void apply_reported(Take take);
  void settle(const std::vector<int>& running);

  FaultScript script_;
  std::uint64_t rng_;
  exec::EventLoop* loop_ = nullptr;
  const exec::Plan* plan_ = nullptr;
  int cancelled_ = 0;
  std::vector<int> world_;
  std::map<int, Reported> reported_;  // by operator
};

bool matches(const std::string& pattern, const exec::Operator& op);
// The script's failure for this attempt of the operator (its label or name, its variant when the
// failure names one, the attempt when it lists some), or nullptr. Every backend that reads fault
// scripts applies failures through this.
const ScriptedFailure* find_failure(const FaultScript& script, const exec::Operator& op,
                                    int attempt);

}  // namespace coplan::backends
