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
  // The person pulled the part of a pass: the gripper opens once the arm is at the pass pose.
  // Refused when the backend's world has the arm not holding the operator's part.
  std::string release(const exec::Operator& op, int attempt) override;
  void set_person_external(bool external) override { person_external_ = external; }
  bool waits_for_pull(int op, int attempt) const override;

  int cancelled() const { return cancelled_; }
  // The backend's world: a value index per fact of the executor's plan (facts interned by
  // re-planning are appended), including every success reported before now.
  const std::vector<int>& world();

 private:
  Micros duration_of(const exec::Operator& op);
  const ScriptedFailure* failure_for(const exec::Operator& op, int attempt) const;
  void schedule(const ScriptedEvent& e, Micros at, const exec::Operator* on = nullptr);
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
  // Passes waiting for the person's pull: the attempt and when the arm is at the pass pose.
  struct Waiting {
    int attempt = 0;
    Micros arrives = 0;
  };
  std::map<int, Waiting> passes_;  // by operator
  bool person_external_ = false;
};

bool matches(const std::string& pattern, const exec::Operator& op);
// Whether a force entry of the script on the start of this attempt of a pass is the person's
// pull (or says they never take the part), so that the backend's own person does not pull.
bool pull_scripted(const FaultScript& script, const exec::Plan& plan, const exec::Operator& op,
                   int attempt);
// The world event of a scripted event that fires on the start of `on`: a force without an
// agent is on the pass's arm.
exec::WorldEvent scripted_world_event(const ScriptedEvent& e, const exec::Plan& plan,
                                      const exec::Operator* on);
// The script's failure for this attempt of the operator (its label or name, its variant when the
// failure names one, the attempt when it lists some), or nullptr. Every backend that reads fault
// scripts applies failures through this.
const ScriptedFailure* find_failure(const FaultScript& script, const exec::Operator& op,
                                    int attempt);

}  // namespace coplan::backends
