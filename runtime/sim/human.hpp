// The simulated person's preferences (docs/simulator.md). The plan's choice points are the
// `choose` queries the planner answered (e.g. bring(LL): Human.Action = Support given ObjectId =
// LL, ObjectPosition = table, Effect = Got) with the operators each choice produced. The person
// has a network over the same nodes -- by default the one the domain declares -- and, when the
// first operator of a choice starts, samples their own outcome from it; an outcome other than
// the plan's is sent as preference feedback.
//
// `coplan run` on task files embeds the domain's networks and the plan's choice points in the
// fault script (`sim.human`), so the run header holds everything a replay needs.
#pragma once

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "compiler/driver/frontend.hpp"
#include "compiler/ir/plan_graph.hpp"
#include "runtime/bn/network.hpp"
#include "runtime/sim/scene.hpp"

namespace coplan::planner {
struct Domain;
}

namespace coplan::sim {

struct HumanChoice {
  std::string task;           // the task call, e.g. "bring(LL)"
  std::string network, node;  // the queried network and node, e.g. "Human", "Action"
  std::vector<std::pair<std::string, std::string>> given;  // evidence at planning time
  std::string planned;                                     // the outcome the plan follows
  std::vector<int> ops;                                    // the operators it produced
};

struct HumanModel {
  std::vector<bn::Network> networks;  // as the domain declares them
  std::vector<HumanChoice> choices;
  std::string model;  // a model file overlaid on the person's network ("" = none)
};

// The choice points of a plan: every task instance in the nodes' decomposition paths whose task
// has a `choose` query and whose chosen method has a `case`. Evidence terms are evaluated on
// the initial state plus the effects of the operators planned before the task's first one.
std::vector<HumanChoice> plan_choices(const planner::Domain& domain, const ir::PlanGraph& graph);

// sim.human as JSON and back; errors name the JSON location ("sim.human.choices[2].ops: ...").
// read_human_model throws InputError (input_error.hpp) with the location under `at`.
nlohmann::json human_to_json(const HumanModel& model);
std::optional<HumanModel> human_from_json(const nlohmann::json& j, std::string& error);
HumanModel read_human_model(const nlohmann::json& j, const std::string& at);

// The keys and types of a model file (docs/bn-model-file.md) at JSON location `at`: throws
// InputError for an unknown key ("nodes[1].probabilites: unknown key ...; did you mean
// 'probabilities'?") or a value of the wrong type. The tables themselves are checked when they
// are overlaid on a network.
void check_model_json(const nlohmann::json& model, const std::string& at);
// A model file the person's network is overlaid with: readable, JSON and check_model_json, with
// errors as "FILE:LINE:COL: LOCATION: PROBLEM".
bool check_model_file(const std::string& path, std::string& error);

// The person's outcome at a choice point: the value of the choice's node drawn with `u` in
// [0, 1) from P(node | the choice's evidence) of `net`. Every answer and every preference the
// simulated person gives for a choice comes from this one draw.
bn::Result<std::string> sample_outcome(const bn::Network& net, const HumanChoice& choice, double u);

// When the person pulls a passed part out of the gripper: `pull_delay` after the arm is at the
// pass pose (`arrives`, seconds), when the pose is within their reach of where they stand;
// nothing when it is out of reach, and the part is never taken.
std::optional<double> pull_time(const HumanSpec& person, const Eigen::Vector3d& pass_at,
                                double arrives);

// A network from a model file's JSON (values and parents give the structure, then the tables).
bn::Result<bn::Network> network_from_model(const nlohmann::json& model);

// The sim.human object for a plan made from `front`: the networks of the planned problem and
// the plan's choice points, as JSON text ("" with `error` set when the problem cannot be lowered).
std::string human_model_text(const FrontEndResult& front, const ir::PlanGraph& graph,
                             std::string& error);
// The fault script with sim.human added (what the script already says there is kept). Returns
// "" with `error` set when the script is not a JSON object.
std::string add_human_model(const std::string& faults_text, const std::string& human_text,
                            std::string& error);

}  // namespace coplan::sim
