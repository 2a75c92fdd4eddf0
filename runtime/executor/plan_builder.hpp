// Builds executor plans in code (tests, benchmarks, replanners). Conditions are written as
// "fact" (true), "!fact" (false) or "fact=value", e.g. "holding(left_arm, CF)",
// "position(CF)=table".
#pragma once

#include <initializer_list>
#include <string>
#include <vector>

#include "runtime/executor/plan.hpp"

namespace coplan::exec {

class PlanBuilder {
 public:
  PlanBuilder();
  PlanBuilder& agent(const std::string& name, const std::string& kind = "arm");
  PlanBuilder& init(const std::string& condition);
  // Adds an operator; returns its id. `params` are the objects after the name in its label.
  int op(const std::string& name, const std::vector<std::string>& agents,
         const std::vector<std::string>& params, double seconds,
         const std::vector<std::string>& pre = {}, const std::vector<std::string>& effects = {});
  PlanBuilder& after(int from, int to);  // dependency edge
  PlanBuilder& path(int id, std::vector<std::string> path);
  PlanBuilder& attempts(int id, int attempts);
  PlanBuilder& ask(const std::string& task, const std::string& chosen);
  Plan& plan() { return plan_; }
  Plan build() const { return plan_; }

 private:
  Atom atom(const std::string& condition);
  Plan plan_;
};

// An operator for a replacement (Replanner): conditions are interned into `plan`.
Operator make_operator(Plan& plan, const std::string& name, const std::vector<std::string>& agents,
                       const std::vector<std::string>& params, double seconds,
                       const std::vector<std::string>& pre,
                       const std::vector<std::string>& effects);

}  // namespace coplan::exec
