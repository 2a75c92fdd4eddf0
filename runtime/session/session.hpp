// One run of a plan as `coplan run` and `coplan replay` perform it: builds the event loop, the
// backend and the executor from a RunConfig, and records the configuration (with the plan and
// fault script texts) as the first trace line so that the trace can be replayed.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "runtime/backends/process.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/trace.hpp"

namespace coplan::session {

struct RunConfig {
  std::string plan_text;    // plan-graph JSON
  std::string faults_text;  // fault script JSON ("" = none)
  std::string backend = "scripted";
  std::string process_command;  // process backend: shell command
  backends::ProcessOptions process_options;  // process backend: ready timeout, kill grace, limits
  std::uint64_t seed = 1;
  exec::ClockMode clock = exec::ClockMode::virtual_time;
  exec::ExecutorOptions options;
  std::string models_dir;  // preference models: DIR/<network>.json ("" = in memory)
  // false for a replay (config_from_line): the run learns into a scratch copy of models_dir and
  // the models there are left as they are, so replaying a trace never learns twice.
  bool save_models = true;
  // Task files the plan was compiled from (absolute paths). When given, the run re-plans with
  // the planner (PlannerReplanner): exhausted operators under OnExhausted::replan, and ask
  // points answered differently from the plan. Replay reads them again from disk.
  std::vector<std::string> task_files;
  // The files the run depended on, with a digest of each (recorded in the header as "inputs").
  std::vector<exec::RunInput> inputs;
};

struct SessionResult {
  std::string error;  // set when the run could not start (bad plan, backend)
  exec::RunResult run;
  std::string trace;
};

// The first trace line for a configuration, and back.
std::string config_line(const RunConfig& config);
std::optional<RunConfig> config_from_line(const std::string& line, std::string& error);

// Wraps the backend that a configuration makes (e.g. the terminal human over a robot
// backend); returns the backend to run.
using BackendWrapper =
    std::function<std::unique_ptr<exec::Backend>(std::unique_ptr<exec::Backend> inner)>;

// Runs to the end. `on_executor` is called with the executor before it runs (e.g. to let a
// signal handler stop it) and with nullptr afterwards.
SessionResult run_session(const RunConfig& config, exec::Replanner* replanner = nullptr,
                          const std::function<void(exec::Executor*)>& on_executor = {},
                          const BackendWrapper& wrap = {}, std::ostream* live = nullptr);

// Backends that live in layers above this one (the Baxter simulator) register a factory here,
// by name, so that run and replay can make them.
using BackendFactory =
    std::function<std::unique_ptr<exec::Backend>(const RunConfig&, std::string& error)>;
void register_backend(const std::string& name, BackendFactory factory);

}  // namespace coplan::session
