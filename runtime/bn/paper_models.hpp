// The two affordance networks of the collaborative-assembly paper, with synthetic preference tables
// (as counts, so they can learn on-line). Human: Action in {Act, Support} given ObjectId,
// ObjectPosition, Effect; parts on the Table (out of reach) call for Support. Robot: Action given
// ObjectId, Effect, with one preferred variant per part and effect (see preferred_robot_action).
#pragma once

#include <string>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

Network human_affordance_model();
Network robot_affordance_model();
// The variant the synthetic robot table prefers for a part ("CF", "LL", "RL", "TO") and effect.
std::string preferred_robot_action(const std::string& part, const std::string& effect);

}  // namespace coplan::bn
