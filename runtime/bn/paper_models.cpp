#include "runtime/bn/paper_models.hpp"

#include <cassert>

namespace coplan::bn {

namespace {

const std::vector<std::string> kParts = {"CF", "LL", "RL", "TO"};
const std::vector<std::string> kRobotActions = {"GrabLeft",  "GrabRight", "GrabCenter", "PassLeft",
                                                "PassRight", "HoldSide",  "HoldCenter"};

NodeId add_uniform(Network& net, const std::string& name, std::vector<std::string> values) {
  const std::size_t n = values.size();
  NodeId id = *net.add_node(name, std::move(values));
  Status s = net.set_counts(id, std::vector<double>(n, 1.0));
  assert(s.ok());
  (void)s;
  return id;
}

}  // namespace

Network human_affordance_model() {
  Network net("human");
  NodeId object = add_uniform(net, "ObjectId", kParts);
  NodeId position = add_uniform(net, "ObjectPosition", {"Workspace", "Table"});
  NodeId effect = add_uniform(net, "Effect", {"Got", "Mounted"});
  NodeId action = *net.add_node("Action", {"Act", "Support"});
  Status s = net.set_parents(action, std::vector<NodeId>{object, position, effect});
  std::vector<double> counts;
  for (std::size_t part = 0; part < kParts.size(); ++part) {
    for (int pos = 0; pos < 2; ++pos) {
      for (int eff = 0; eff < 2; ++eff) {
        // Reachable parts: the human acts; parts on the table need the robot's support. Mounting
        // the large frame (CF) is the least certain case.
        double act = pos == 0 ? (part == 0 && eff == 1 ? 6.0 : 9.0) : 1.0;
        double support = pos == 0 ? (part == 0 && eff == 1 ? 4.0 : 1.0) : 9.0;
        counts.insert(counts.end(), {act, support});
      }
    }
  }
  if (s) s = net.set_counts(action, counts);
  if (s) s = net.validate();
  assert(s.ok());
  return net;
}

std::string preferred_robot_action(const std::string& part, const std::string& effect) {
  const bool left = part == "LL", right = part == "RL", center = part == "CF" || part == "TO";
  if (effect == "Got") return left ? "GrabLeft" : right ? "GrabRight" : "GrabCenter";
  if (effect == "Passed") return left || part == "CF" ? "PassLeft" : "PassRight";
  if (effect == "HandedOver") return right || part == "TO" ? "PassRight" : "PassLeft";
  return center ? "HoldCenter" : "HoldSide";
}

Network robot_affordance_model() {
  Network net("robot");
  NodeId object = add_uniform(net, "ObjectId", kParts);
  const std::vector<std::string> effects = {"Got", "Passed", "HandedOver", "Held"};
  NodeId effect = add_uniform(net, "Effect", effects);
  NodeId action = *net.add_node("Action", kRobotActions);
  Status s = net.set_parents(action, std::vector<NodeId>{object, effect});
  std::vector<double> counts;
  for (const std::string& part : kParts) {
    for (const std::string& eff : effects) {
      const std::string best = preferred_robot_action(part, eff);
      for (const std::string& a : kRobotActions) counts.push_back(a == best ? 8.0 : 1.0);
    }
  }
  if (s) s = net.set_counts(action, counts);
  if (s) s = net.validate();
  assert(s.ok());
  return net;
}

}  // namespace coplan::bn
