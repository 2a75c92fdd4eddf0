// What `coplan run` checks and records about its inputs (docs/backends.md, docs/trace.md): the
// fault script read as checked input and matched against the plan (and the scene, for the
// simulator) before the run, the files the run depends on with a digest of each for the trace
// header, and after the run, which entries of the fault script never fired.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "runtime/backends/fault_script.hpp"
#include "runtime/session/session.hpp"
#include "runtime/executor/trace.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/sim/faults.hpp"

namespace coplan::cli {

struct CheckedFaults {
  std::string path;                             // the fault script file ("" = none)
  std::optional<backends::FaultScript> script;  // as every backend reads it
  std::optional<sim::SimFaults> sim;            // with the sim object, for --backend sim
  std::string scene_path;                       // the scene the simulator will load
  std::string scene_model;                      // its human.model, resolved
};

// What a re-plan could add, from the task files the plan was compiled from (nullopt when the
// problem cannot be lowered).
std::optional<backends::ReplanDomain> replan_domain_of(const planner::CompileResult& compiled);

// Reads the fault script `text` of file `path` for the run `config` and checks it against the
// plan; `replan` is the domain when a re-plan may change the plan. Errors and warnings go to
// `err` as FILE:LINE:COL lines. Returns false when there were errors.
bool check_faults(const std::string& path, const std::string& text,
                  const session::RunConfig& config, const backends::ReplanDomain* replan,
                  CheckedFaults& out, std::ostream& err);

// The files of a front end (the task files and every module they import).
std::vector<exec::RunInput> source_inputs(const FrontEndResult& front);
// Every file the run reads besides the task files: the plan file, the fault script, the scene
// and the person's model files, and the learned models under --models.
std::vector<exec::RunInput> run_inputs(const session::RunConfig& config,
                                       const std::string& plan_file, const CheckedFaults& faults);

// "fault script: N entries, all fired" or the entries that never fired, one per line with its
// FILE:LINE:COL and why.
void print_fault_summary(const CheckedFaults& faults, const std::string& backend,
                         const std::string& trace, std::ostream& out);

}  // namespace coplan::cli
