// Fuzz target: one line from a process backend (the protocol of docs/backends.md), decoded
// against a plan of three agents and eight operators.
// Properties, for any input: decode_backend_message returns a message or names the wrong field
// and what is wrong, never a crash or an exception; every accepted `done` names an operator of
// the plan and an attempt >= 1; every accepted agent is one of the plan's.
#include "runtime/backends/process.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

constexpr int kOps = 8;

const coplan::exec::Plan& plan() {
  static const coplan::exec::Plan p = [] {
    coplan::exec::Plan plan = coplan::exec::make_empty_plan();
    plan.agents = {"left_arm", "right_arm", "human"};
    plan.agent_kinds = {"Arm", "Arm", "Person"};
    return plan;
  }();
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto decoded = coplan::backends::decode_backend_message(coplan::fuzz::as_text(data, size), plan(), kOps);
  if (!decoded) {
    if (decoded.field.empty() || decoded.error.empty()) {
      coplan::fuzz::fail("a refused message names its field and what is wrong", decoded.error);
    }
    return 0;
  }
  const auto& m = *decoded.message;
  using Kind = coplan::backends::BackendMessage::Kind;
  if (m.kind == Kind::done && (m.op < 0 || m.op >= kOps || m.attempt < 1)) {
    coplan::fuzz::fail("an accepted completion names a plan operator and an attempt >= 1",
                       std::to_string(m.op) + "/" + std::to_string(m.attempt));
  }
  if (m.kind == Kind::world && !m.world.agent.empty() && plan().find_agent(m.world.agent) < 0) {
    coplan::fuzz::fail("an accepted message names an agent of the plan", m.world.agent);
  }
  if (m.kind == Kind::world && m.world.op >= kOps) {
    coplan::fuzz::fail("an accepted error button names a plan operator", std::to_string(m.world.op));
  }
  return 0;
}
