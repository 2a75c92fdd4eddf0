// Generated run traces for the report's tests and benchmark: a plan of two arms and a person,
// and a trace of about `events` lines in the format `coplan run --trace` writes (docs/trace.md):
// attempts that succeed, fail and are retried, time out, are retracted, error buttons, forces,
// an ask point and its answer, a re-plan, and the summary. Seeded, so equal arguments give
// equal text.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/executor/trace.hpp"
#include "runtime/session/session.hpp"

namespace coplan::testing_report {

struct GeneratedTrace {
  std::string text;
  std::size_t attempts = 0, failures = 0, retractions = 0;
  double makespan = 0;
};

inline GeneratedTrace generated_trace(std::size_t events, std::uint64_t seed) {
  const std::vector<std::string> agents = {"left_arm", "right_arm", "human"};
  const std::size_t actions = std::max<std::size_t>(3, events / 7);
  ir::PlanGraph g;
  g.domain = "generated";
  g.problem = "p" + std::to_string(seed);
  g.agents = {{"left_arm", "Arm", 0}, {"right_arm", "Arm", 0}, {"human", "Person", 0}};
  const char* ops[] = {"get", "hold", "pass", "mount", "release"};
  for (std::size_t i = 0; i < actions; ++i) {
    ir::PlanNode n;
    n.id = static_cast<int>(i);
    n.op = ops[i % 5];
    n.agents = {agents[i % 3]};
    n.params = {{"a", agents[i % 3]}, {"o", "part" + std::to_string(i)}};
    n.duration = 2;
    g.nodes.push_back(n);
    if (i >= 3) g.edges.push_back({static_cast<int>(i - 3), static_cast<int>(i), 4});
  }
  compute_derived(g);
  session::RunConfig config;
  config.plan_text = ir::write_plan_graph(g);
  config.backend = "sim";
  GeneratedTrace out;
  out.text = session::config_line(config);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> duration(0.5, 4);
  std::uniform_int_distribution<int> die(0, 99);
  std::vector<exec::Micros> free_at(3, 0);
  std::vector<exec::Micros> busy(3, 0);
  auto us = [](double s) { return static_cast<exec::Micros>(s * 1e6); };
  auto add = [&](exec::TraceLine l) { out.text += std::move(l).finish(); };
  add(exec::TraceLine(0, "plan_loaded")
          .num("operators", static_cast<std::int64_t>(actions))
          .strs("agents", agents));
  std::size_t lines = 2;
  for (std::size_t i = 0; i < actions && lines < events; ++i) {
    const std::size_t a = i % 3;
    const std::string label =
        std::string(ops[i % 5]) + "(" + agents[a] + ", part" + std::to_string(i) + ")";
    const auto op = static_cast<std::int64_t>(i);
    for (int attempt = 1;; ++attempt) {
      const exec::Micros start = free_at[a];
      const exec::Micros end = start + us(duration(rng));
      add(exec::TraceLine(start, "operator_started")
              .num("op", op)
              .str("label", label)
              .strs("agents", {agents[a]})
              .num("attempt", attempt));
      add(exec::TraceLine(start, "agent_busy").str("agent", agents[a]).num("op", op));
      add(exec::TraceLine(end, "agent_free").str("agent", agents[a]));
      lines += 3;
      free_at[a] = end;
      busy[a] += end - start;
      ++out.attempts;
      const int roll = die(rng);
      if (roll < 12 && attempt < 3) {
        add(exec::TraceLine(end, "operator_failed")
                .num("op", op)
                .str("label", label)
                .num("attempt", attempt)
                .str("reason", roll < 3 ? "timeout" : "grasp-failed")
                .num("failures", attempt)
                .num("max_attempts", 3));
        ++lines;
        ++out.failures;
        continue;
      }
      add(exec::TraceLine(end, "operator_succeeded")
              .num("op", op)
              .str("label", label)
              .num("attempt", attempt));
      add(exec::TraceLine(end, "world")
              .str("fact", "done(part" + std::to_string(i) + ")")
              .str("value", "true")
              .num("op", op));
      lines += 2;
      if (roll >= 97) {
        add(exec::TraceLine(end + 1, "error_button").str("agent", agents[a]).num("op", op));
        add(exec::TraceLine(end + 1, "operator_retracted")
                .num("op", op)
                .str("label", label)
                .num("cause", op)
                .str("why", "reported wrong"));
        lines += 2;
        ++out.retractions;
      } else if (roll == 96) {
        add(exec::TraceLine(end, "force").str("agent", agents[a]).str("pattern", "release"));
        ++lines;
      }
      break;
    }
    if (i == actions / 2) {
      const exec::Micros t = *std::max_element(free_at.begin(), free_at.end());
      add(exec::TraceLine(t, "ask")
              .str("task", "bring(part0)")
              .str("network", "Human")
              .str("node", "Action")
              .str("chosen", "Support"));
      add(exec::TraceLine(t, "answer")
              .str("task", "bring(part0)")
              .str("value", "Tool")
              .flag("as_planned", false));
      add(exec::TraceLine(t, "replanned")
              .num("op", -1)
              .str("label", "bring(part0)")
              .str("task", "bring(part0)")
              .str("reason", "answer Tool")
              .num("dropped", 0)
              .num("added", 0));
      lines += 3;
    }
  }
  const exec::Micros makespan = *std::max_element(free_at.begin(), free_at.end());
  out.makespan = static_cast<double>(makespan) / 1e6;
  std::string util = "{";
  for (std::size_t a = 0; a < 3; ++a) {
    util += (a ? ",\"" : "\"") + agents[a] +
            "\":" + std::to_string(makespan ? static_cast<double>(busy[a]) / makespan : 0);
  }
  util += "}";
  add(exec::TraceLine(makespan, "summary")
          .str("status", "completed")
          .seconds("makespan", makespan)
          .raw("utilisation", util)
          .num("operators_done", static_cast<std::int64_t>(actions))
          .num("attempts", static_cast<std::int64_t>(out.attempts))
          .num("failures", static_cast<std::int64_t>(out.failures))
          .num("retractions", static_cast<std::int64_t>(out.retractions))
          .num("replans", 1)
          .seconds("human_idle", makespan - busy[2]));
  return out;
}

}  // namespace coplan::testing_report
