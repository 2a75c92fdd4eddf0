// The planner behind OnExhausted::replan and answers at ask points (docs/runtime.md): re-plans
// the innermost task of the failed operator's decomposition path that can be decomposed again
// from the live world state, with every failed operator instance (in its variant) excluded and
// every answer fixed, and replaces the task's pending operators with the new ones. A fragment
// is taken only when the whole list can then run to its end: the new operators must leave the
// world as the rest of the pending plan needs it (an arm that keeps the frame cannot then get the
// legs); otherwise the enclosing task is re-planned, so the other branches are planned again too.
#pragma once

#include <string>
#include <vector>

#include "runtime/executor/executor.hpp"
#include "runtime/planner/replan.hpp"

namespace coplan::session {

// Whether the list that `r` leaves (its operators at the top, then `pending` less `r.drop`) runs
// to its end from `state` when nothing fails, under the executor's dispatch rule applied one
// operator at a time: the first operator in list order whose agents no earlier operator claims,
// whose dependencies are done and whose preconditions hold starts and succeeds. Returns "" when
// it does, else the first operator left waiting and what for ("get(left_arm, LL) waits for
// hand_empty(left_arm)=true"). The new operators get ids plan.ops.size() + k, as the executor
// gives them.
std::string stuck_after(const exec::Plan& plan, const std::vector<int>& state,
                        const std::vector<int>& pending, const exec::Replacement& r);

class PlannerReplanner : public exec::Replanner {
 public:
  // `files` must hold a lowered domain.
  explicit PlannerReplanner(planner::LoweredFiles files, planner::PlanOptions options = {});

  std::optional<exec::Replacement> replan(const exec::ReplanRequest& request) override;
  // Why the last replan() found nothing (the planner's first diagnostic per level tried).
  const std::string& last_error() const { return last_error_; }
  std::string why_not() const override { return last_error_; }
  // Whether a fragment must let the rest of the list run (stuck_after), the default. Off, the
  // innermost task's fragment is taken as it comes, which can leave the plan blocked; the fault
  // tests shrink their kept cases against that.
  void set_require_fit(bool on) { require_fit_ = on; }

 private:
  std::optional<exec::Replacement> replan_level(const exec::ReplanRequest& request,
                                                std::size_t level,
                                                const std::vector<ir::FactValue>& state);

  planner::LoweredFiles files_;
  planner::PlanOptions options_;
  planner::SearchHooks hooks_;
  std::string last_error_;
  bool require_fit_ = true;
};

}  // namespace coplan::session
