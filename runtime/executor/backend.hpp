// The interface between the executor and whatever performs the operators (docs/backends.md).
//
// The executor calls start/cancel/ask from its own thread. A backend reports back only by
// posting events on the EventLoop it was opened with (from any thread): a completion for every
// started (op, attempt) -- success, or failure with a reason code such as "ik-failed",
// "grasp-lost", "killed" -- and world events from its channels (error buttons, force
// interaction, preference feedback, answers). Completions for an attempt that is no longer
// running (cancelled, timed out) are ignored by the executor, so cancel may be best effort.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "runtime/bn/network.hpp"
#include "runtime/executor/event_loop.hpp"
#include "runtime/executor/plan.hpp"

namespace coplan::exec {

// What the executor has undone (docs/backends.md, `retract`): the operators whose work it no
// longer assumes (a late error's retraction, a success held back because it relied on a
// retracted operator, a cancelled attempt), its world state afterwards (a value index per fact of
// `plan`, the executor's own plan, which may have grown by re-planning) and the operators it
// still counts as running. The backend makes its world agree with `state` for everything those
// running operators do not touch.
struct Retraction {
  const Plan& plan;
  std::vector<int> ops;
  std::vector<int> running;
  const std::vector<int>& state;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  // Whether the backend runs on the loop's timers only (then the virtual clock may be used).
  virtual bool supports_virtual_clock() const { return false; }
  // Called once before the run. Returns an error message, or "" when ready.
  virtual std::string open(EventLoop& loop, const Plan& plan) = 0;
  virtual void start(const Operator& op, int attempt) = 0;
  virtual void cancel(int op, int attempt) = 0;
  // Asks the human at an ask point; the answer comes back as a WorldKind::answer event.
  virtual void ask(const AskPoint& ask) = 0;
  // The person pulled the part of a running joint operation of an arm and the person (a pass,
  // event.hpp `completes_on_release`): the backend opens the gripper and then reports the
  // operator's completion. Returns "" when it does, or why it cannot (the arm holds nothing, it
  // is not at the pass pose), and the executor traces the release as ignored. A backend that
  // ends passes by itself leaves the default.
  virtual std::string release(const Operator& op, int attempt) {
    (void)op;
    (void)attempt;
    return "";
  }
  // Whether the arm of this running pass is at the pass pose waiting for the person's pull: its
  // timeout then means the part was not taken, otherwise the arm never got there. A backend
  // that cannot tell says it waits.
  virtual bool waits_for_pull(int op, int attempt) const {
    (void)op;
    (void)attempt;
    return true;
  }
  // The person is played outside the backend (`--human terminal`): the backend still performs
  // the arm's part of a joint operation with the person but never pulls a part itself.
  virtual void set_person_external(bool external) { (void)external; }
  // The executor undid work (above); called before anything else is started.
  virtual void retract(const Retraction& r) { (void)r; }
  // Called once after the run (also after an interruption).
  virtual void close() {}
  // Networks the plan was made with, when the backend knows them (the simulator gets the
  // domain's): preference feedback then updates these instead of the built-in paper models.
  virtual std::vector<bn::Network> preference_models() const { return {}; }
};

// A backend that wraps another and passes every call on to it: a wrapper derives from this and
// overrides only what it changes, so a call it does not mean to change is never answered by
// the defaults above instead of by the backend it wraps.
class ForwardingBackend : public Backend {
 public:
  explicit ForwardingBackend(std::unique_ptr<Backend> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  bool supports_virtual_clock() const override { return inner_->supports_virtual_clock(); }
  std::string open(EventLoop& loop, const Plan& plan) override { return inner_->open(loop, plan); }
  void start(const Operator& op, int attempt) override { inner_->start(op, attempt); }
  void cancel(int op, int attempt) override { inner_->cancel(op, attempt); }
  void ask(const AskPoint& ask) override { inner_->ask(ask); }
  std::string release(const Operator& op, int attempt) override {
    return inner_->release(op, attempt);
  }
  bool waits_for_pull(int op, int attempt) const override {
    return inner_->waits_for_pull(op, attempt);
  }
  void set_person_external(bool external) override { inner_->set_person_external(external); }
  void retract(const Retraction& r) override { inner_->retract(r); }
  void close() override { inner_->close(); }
  std::vector<bn::Network> preference_models() const override {
    return inner_->preference_models();
  }

 protected:
  Backend& inner() const { return *inner_; }

 private:
  std::unique_ptr<Backend> inner_;
};

}  // namespace coplan::exec
