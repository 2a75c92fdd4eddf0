// The paper's human and robot affordance networks answer the planner's questions.
#include <gtest/gtest.h>

#include "runtime/bn/compiled_query.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/learning.hpp"
#include "runtime/bn/paper_models.hpp"

namespace coplan::bn {
namespace {

std::string human_action(const Network& net, const std::string& part, const std::string& position,
                         const std::string& effect) {
  Engine engine(net);
  auto ev =
      make_evidence(net, {{"ObjectId", part}, {"ObjectPosition", position}, {"Effect", effect}});
  EXPECT_TRUE(ev.ok());
  auto best = engine.argmax(*net.node_id("Action"), *ev, 0.6);
  EXPECT_TRUE(best.ok());
  EXPECT_FALSE(best->ambiguous);
  return net.node(*net.node_id("Action")).values[static_cast<std::size_t>(best->value)];
}

TEST(BnPaperModels, HumanActsOnReachablePartsAndNeedsSupportOtherwise) {
  Network net = human_affordance_model();
  for (std::string part : {"CF", "LL", "RL", "TO"}) {
    for (std::string effect : {"Got", "Mounted"}) {
      EXPECT_EQ(human_action(net, part, "Table", effect), "Support") << part << " " << effect;
      EXPECT_EQ(human_action(net, part, "Workspace", effect), "Act") << part << " " << effect;
    }
  }
}

TEST(BnPaperModels, HumanThresholdFlagsTheUncertainCase) {
  Network net = human_affordance_model();
  Engine engine(net);
  auto ev = make_evidence(
      net, {{"ObjectId", "CF"}, {"ObjectPosition", "Workspace"}, {"Effect", "Mounted"}});
  auto best = engine.argmax(*net.node_id("Action"), *ev, 0.8);
  ASSERT_TRUE(best.ok());
  EXPECT_EQ(best->value, 0);
  EXPECT_NEAR(best->probability, 0.6, 1e-12);
  EXPECT_TRUE(best->ambiguous);
}

TEST(BnPaperModels, RobotReturnsThePreferredVariantPerPartAndEffect) {
  Network net = robot_affordance_model();
  auto cq = CompiledQuery::compile(net, "Action", {"ObjectId", "Effect"});
  ASSERT_TRUE(cq.ok()) << cq.error().describe();
  const Node& action = net.node(*net.node_id("Action"));
  for (int part = 0; part < 4; ++part) {
    for (int effect = 0; effect < 4; ++effect) {
      const std::string part_name =
          net.node(*net.node_id("ObjectId")).values[static_cast<std::size_t>(part)];
      const std::string effect_name =
          net.node(*net.node_id("Effect")).values[static_cast<std::size_t>(effect)];
      int values[] = {part, effect};
      Argmax best = cq->argmax(values, 0.5);
      EXPECT_EQ(action.values[static_cast<std::size_t>(best.value)],
                preferred_robot_action(part_name, effect_name));
      EXPECT_NEAR(best.probability, 8.0 / 14.0, 1e-12);
      EXPECT_FALSE(best.ambiguous);
    }
  }
}

TEST(BnPaperModels, MarginalOverPartsWhenOnlyPositionIsKnown) {
  Network net = human_affordance_model();
  Engine engine(net);
  auto post =
      engine.posterior(*net.node_id("Action"), *make_evidence(net, {{"ObjectPosition", "Table"}}));
  ASSERT_TRUE(post.ok());
  EXPECT_NEAR((*post)[1], 0.9, 1e-12);
}

}  // namespace
}  // namespace coplan::bn
