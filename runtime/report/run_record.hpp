// A run read back from its trace for the report (docs/report.md): the lanes (one per agent of
// the plan), every attempt of every operator with its start, end and outcome, the marks on the
// timeline (failures, retractions, timeouts, error buttons, asks and answers, re-plans, forces),
// the busy intervals of each agent, the summary and what the run learned. The header is read by
// session::config_from_line, as `coplan replay` reads it; every other line is checked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "compiler/ir/plan_graph.hpp"

namespace coplan::report {

struct Lane {
  std::string agent, kind;
  bool human = false;
  std::vector<std::pair<double, double>> busy;  // agent_busy .. agent_free, in seconds
};

enum class Outcome { succeeded, failed, cancelled, unfinished };
const char* to_string(Outcome o);

struct Attempt {
  int op = -1, attempt = 1;
  std::string label, variant, reason;  // reason: of a failure or a cancellation
  std::vector<int> lanes;              // indices into Run::lanes
  double start = 0, end = 0;
  Outcome outcome = Outcome::unfinished;
  bool retracted = false;
  std::size_t line = 0, end_line = 0;  // trace lines (from 1) of its start and its end
};

// What a mark on the timeline stands for; its CSS class is to_string(kind).
enum class MarkKind {
  failure,
  timeout,
  retraction,
  error_button,
  ask,
  answer,
  replan,
  force,
  backend_lost,
  plan_failed
};
const char* to_string(MarkKind k);

struct Mark {
  double t = 0;
  MarkKind kind = MarkKind::failure;
  int lane = -1;  // -1: across every lane (re-plans, the end of a run)
  std::string text;
  std::size_t line = 0;
};

struct ModelUpdate {
  std::string network, node, from, value, error;
  int row = -1;
  bool saved = false;
  std::size_t line = 0;
};

struct Feedback {
  std::string network, node, given, preferred;
  std::size_t line = 0;
};

struct Answer {
  std::string task, network, node, chosen, value;
  bool as_planned = true;
  std::size_t line = 0;
};

struct RunSummary {
  std::string status;
  double makespan = 0, human_idle = 0;
  std::map<std::string, double> utilisation;
  long long operators_done = 0, attempts = 0, failures = 0, retractions = 0, replans = 0;
};

struct Run {
  std::string file;  // as given, for messages and titles
  std::string backend, clock, models_dir;
  std::uint64_t seed = 0;
  std::optional<ir::PlanGraph> plan;  // the plan the run started with (the header's "plan")
  std::vector<Lane> lanes;
  std::vector<Attempt> attempts;
  std::vector<Mark> marks;
  std::vector<ModelUpdate> updates;
  std::vector<Feedback> feedback;
  std::vector<Answer> answers;
  RunSummary summary;
  std::size_t lines = 0;
  std::map<std::string, std::size_t> undrawn;  // events the report does not draw, by kind
};

// Reads a trace. On bad input returns nullopt and sets `error` to "FILE:LINE: what is wrong"
// (not a trace, a line cut short, a field of the wrong type, no summary at the end).
std::optional<Run> read_run(const std::string& text, const std::string& file, std::string& error);

}  // namespace coplan::report
