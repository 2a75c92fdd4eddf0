// Lowering of the resolved model (compiler/sema) into a planning Domain, and of its Bayesian
// networks into runtime networks (runtime/bn). Also the `.task` network loader.
#pragma once

#include <memory>
#include <string>

#include "compiler/driver/frontend.hpp"
#include "runtime/bn/result.hpp"
#include "runtime/planner/domain.hpp"

namespace coplan::planner {

inline constexpr double kDefaultDuration = 1.0;  // seconds, for operators without `duration`
inline constexpr int kDefaultAttempts = 3;       // for operators without `attempts`

// Builds the runtime network of sema network `index`: nodes, values, parents and the tables
// (probabilities as written, counts as Dirichlet pseudo-counts); validated.
bn::Result<bn::Network> lower_network(const sema::Model& model, int index);

// Picks the problem to plan among the problems of the root files: the one named `name`, or
// the only one. Reports E0606 and returns -1 when there is none or the choice is ambiguous.
int find_problem(const FrontEndResult& front, const std::string& name, DiagnosticSink& sink);

// Lowers problem `problem` with everything visible to it. Reports E0605 for BN queries that
// cannot be compiled; returns nullptr after an error.
std::unique_ptr<Domain> lower_problem(const FrontEndResult& front, int problem,
                                      DiagnosticSink& sink, double default_threshold = 0.5);

// Registers the loader of networks in `.task` files (the file is loaded with its imports) with
// bn::register_network_loader. Idempotent.
void register_task_network_loader();

}  // namespace coplan::planner
