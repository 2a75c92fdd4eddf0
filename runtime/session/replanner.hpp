// The planner behind OnExhausted::replan and answers at ask points (docs/runtime.md): re-plans
// the innermost task of the failed operator's decomposition path that can be decomposed again
// from the live world state, with every failed operator instance (in its variant) excluded and
// every answer fixed, and replaces the task's pending operators with the new ones.
#pragma once

#include <string>

#include "runtime/executor/executor.hpp"
#include "runtime/planner/replan.hpp"

namespace coplan::session {

class PlannerReplanner : public exec::Replanner {
 public:
  // `files` must hold a lowered domain.
  explicit PlannerReplanner(planner::LoweredFiles files, planner::PlanOptions options = {});

  std::optional<exec::Replacement> replan(const exec::ReplanRequest& request) override;
  // Why the last replan() found nothing (the planner's first diagnostic per level tried).
  const std::string& last_error() const { return last_error_; }

 private:
  std::optional<exec::Replacement> replan_level(const exec::ReplanRequest& request,
                                                std::size_t level,
                                                const std::vector<ir::FactValue>& state);

  planner::LoweredFiles files_;
  planner::PlanOptions options_;
  planner::SearchHooks hooks_;
  std::string last_error_;
};

}  // namespace coplan::session
