// On-line learning: observations and user feedback change the robot's preferred variant.
#include <gtest/gtest.h>

#include "runtime/bn/compiled_query.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/learning.hpp"
#include "runtime/bn/paper_models.hpp"

namespace coplan::bn {
namespace {

struct Robot {
  Network net = robot_affordance_model();
  NodeId action = *net.node_id("Action");
  Evidence given = *make_evidence(net, {{"ObjectId", "LL"}, {"Effect", "Got"}});
  int grab_left = *net.value_index(action, "GrabLeft");
  int grab_right = *net.value_index(action, "GrabRight");

  int best() {
    Engine engine(net);
    return engine.argmax(action, given)->value;
  }
  // Feedback rounds for GrabRight until it becomes the argmax.
  int rounds_until_switch(double forgetting) {
    for (int round = 1; round <= 100; ++round) {
      EXPECT_TRUE(feedback(net, action, given, grab_right, 1.0, forgetting).ok());
      if (best() == grab_right) return round;
    }
    return -1;
  }
};

TEST(BnOnline, RepeatedFeedbackChangesTheArgmax) {
  Robot robot;
  ASSERT_EQ(robot.best(), robot.grab_left);
  EXPECT_EQ(robot.rounds_until_switch(1.0), 8);  // 8 + 1 pseudo-counts: the 8th round wins
  // Other rows are untouched.
  Engine engine(robot.net);
  auto other = make_evidence(robot.net, {{"ObjectId", "RL"}, {"Effect", "Got"}});
  EXPECT_EQ(engine.argmax(robot.action, *other)->value, robot.grab_right);
  auto cf = make_evidence(robot.net, {{"ObjectId", "CF"}, {"Effect", "Got"}});
  EXPECT_NEAR(engine.posterior(robot.action, *cf)->at(2), 8.0 / 14.0, 1e-12);
}

TEST(BnOnline, ForgettingMakesThePreferenceSwitchSooner) {
  Robot plain, forgetful;
  int slow = plain.rounds_until_switch(1.0);
  int fast = forgetful.rounds_until_switch(0.5);
  EXPECT_GT(fast, 0);
  EXPECT_LT(fast, slow);
  // Factor 0.5: GrabLeft 8 -> 4 -> 2 -> 1 while GrabRight 1 -> 1.5 -> 1.75 -> 1.875.
  EXPECT_EQ(fast, 3);
}

TEST(BnOnline, FeedbackMustFixTheParents) {
  Robot robot;
  auto partial = make_evidence(robot.net, {{"ObjectId", "LL"}});
  Status s = feedback(robot.net, robot.action, *partial, robot.grab_right);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("Effect"), std::string::npos);
  EXPECT_FALSE(feedback(robot.net, robot.action, robot.given, 99).ok());
  EXPECT_FALSE(feedback(robot.net, robot.action, robot.given, robot.grab_right, 1.0, 1.5).ok());
}

TEST(BnOnline, ObservationUpdatesEveryFullyObservedFamily) {
  Robot robot;
  auto obs =
      make_evidence(robot.net, {{"ObjectId", "LL"}, {"Effect", "Got"}, {"Action", "GrabRight"}});
  const double before = robot.net.probability(*robot.net.node_id("ObjectId"), 0, 1);
  ASSERT_TRUE(observe(robot.net, *obs).ok());
  EXPECT_GT(robot.net.probability(*robot.net.node_id("ObjectId"), 0, 1), before);
  EXPECT_NEAR(
      robot.net.node(robot.action).table[static_cast<std::size_t>(1 * 4 * 7 + robot.grab_right)],
      2.0, 0);
  Evidence none;
  EXPECT_FALSE(observe(robot.net, none).ok());
}

TEST(BnOnline, CompiledQueryNoticesChangedTablesAndRefreshes) {
  Robot robot;
  auto cq = CompiledQuery::compile(robot.net, robot.action,
                                   {*robot.net.node_id("ObjectId"), *robot.net.node_id("Effect")});
  ASSERT_TRUE(cq.ok());
  int values[] = {1, 0};
  EXPECT_EQ(cq->argmax(values).value, robot.grab_left);
  for (int i = 0; i < 10; ++i)
    ASSERT_TRUE(feedback(robot.net, robot.action, robot.given, robot.grab_right).ok());
  EXPECT_TRUE(cq->stale(robot.net));
  ASSERT_TRUE(cq->refresh(robot.net).ok());
  EXPECT_FALSE(cq->stale(robot.net));
  EXPECT_EQ(cq->argmax(values).value, robot.grab_right);
}

TEST(BnOnline, ProbabilityTablesMustBeTurnedIntoCountsFirst) {
  Network net("p");
  NodeId a = *net.add_node("A", {"x", "y"});
  ASSERT_TRUE(net.set_probabilities(a, {0.25, 0.75}).ok());
  ASSERT_TRUE(net.validate().ok());
  EXPECT_FALSE(feedback(net, a, {}, 0).ok());
  ASSERT_TRUE(net.to_counts(a, 4.0).ok());
  ASSERT_TRUE(feedback(net, a, {}, 0).ok());
  EXPECT_NEAR(net.probability(a, 0, 0), 2.0 / 5.0, 1e-12);
}

}  // namespace
}  // namespace coplan::bn
