// Backends that wrap another (exec::ForwardingBackend): every call they do not change reaches
// the wrapped backend, answered by it and not by the interface's defaults. A wrapper that
// answered waits_for_pull itself turned every hung pass into one "not taken".
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "runtime/backends/terminal_human.hpp"
#include "runtime/executor/backend.hpp"

namespace coplan::exec {
namespace {

// Answers every call with something other than the interface's default, and records it.
class Recorder : public Backend {
 public:
  explicit Recorder(std::vector<std::string>& calls) : calls_(calls) {}
  std::string name() const override { return "recorder"; }
  bool supports_virtual_clock() const override { return true; }
  std::string open(EventLoop&, const Plan&) override { return note("open", "opened"); }
  void start(const Operator&, int attempt) override { note("start " + std::to_string(attempt)); }
  void cancel(int op, int) override { note("cancel " + std::to_string(op)); }
  void ask(const AskPoint& a) override { note("ask " + a.task); }
  std::string release(const Operator&, int attempt) override {
    return note("release " + std::to_string(attempt), "cannot");
  }
  bool waits_for_pull(int op, int) const override {
    calls_.push_back("waits_for_pull " + std::to_string(op));
    return false;
  }
  void set_person_external(bool external) override {
    note(std::string("external ") + (external ? "yes" : "no"));
  }
  void retract(const Retraction& r) override { note("retract " + std::to_string(r.ops.size())); }
  void close() override { note("close"); }
  std::vector<bn::Network> preference_models() const override {
    calls_.push_back("preference_models");
    return {bn::Network("Human")};
  }

 private:
  std::string note(const std::string& call, std::string answer = "") const {
    calls_.push_back(call);
    return answer;
  }
  std::vector<std::string>& calls_;
};

// The calls a wrapper must pass on unchanged, each with the recorder's own answer.
void expect_forwarded(Backend& b, std::vector<std::string>& calls, bool whole) {
  Plan plan;
  Operator op;
  std::vector<int> state;
  EXPECT_FALSE(b.waits_for_pull(4, 1));
  EXPECT_EQ(b.release(op, 2), "cannot");
  b.retract(Retraction{plan, {1, 2}, {}, state});
  ASSERT_EQ(b.preference_models().size(), 1u);
  std::vector<std::string> want = {"waits_for_pull 4", "release 2", "retract 2",
                                   "preference_models"};
  if (whole) {
    EventLoop loop(ClockMode::virtual_time);
    EXPECT_EQ(b.name(), "recorder");
    EXPECT_TRUE(b.supports_virtual_clock());
    EXPECT_EQ(b.open(loop, plan), "opened");
    b.start(op, 3);
    b.cancel(5, 1);
    AskPoint a;
    a.task = "bring(LL)";
    b.ask(a);
    b.set_person_external(true);
    b.close();
    want.insert(want.end(),
                {"open", "start 3", "cancel 5", "ask bring(LL)", "external yes", "close"});
  }
  EXPECT_EQ(calls, want);
}

TEST(BackendForwarding, EveryCallReachesTheWrappedBackend) {
  std::vector<std::string> calls;
  ForwardingBackend b(std::make_unique<Recorder>(calls));
  expect_forwarded(b, calls, true);
}

TEST(BackendForwarding, TheTerminalPersonPassesOnWhatIsTheRobots) {
  std::vector<std::string> calls;
  std::ostringstream out;
  backends::TerminalHuman b(std::make_unique<Recorder>(calls), -1, out);
  expect_forwarded(b, calls, false);
  EXPECT_EQ(b.name(), "recorder+terminal");
  EXPECT_FALSE(b.supports_virtual_clock());
}

}  // namespace
}  // namespace coplan::exec
