// The simulator backend: motion timing from IK and trajectories, vacuum loss, broken parts that
// only the human notices, the force release during a pass, and determinism under a seed.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "runtime/executor/plan_builder.hpp"
#include "runtime/sim/backend.hpp"

namespace coplan::sim {
namespace {

const std::string kScene = std::string(COPLAN_SOURCE_DIR) + "/stdlib/scenes/stool.json";

Scene stool() {
  std::string error;
  auto s = load_scene(kScene, error);
  EXPECT_TRUE(s) << error;
  return s ? *s : Scene{};
}

SimFaults faults(const std::string& text) {
  std::string error;
  auto f = parse_sim_faults(text, error);
  EXPECT_TRUE(f) << error;
  return f ? *f : SimFaults{};
}

// Runs operators one after another on the backend alone (no executor) and records every event.
struct Drive {
  exec::EventLoop loop{exec::ClockMode::virtual_time};
  exec::Plan plan;
  SimBackend sim;
  std::vector<exec::Event> events;

  Drive(exec::Plan p, SimFaults f = {}, std::uint64_t seed = 1)
      : plan(std::move(p)), sim(stool(), std::move(f), seed) {
    EXPECT_EQ(sim.open(loop, plan), "");
  }
  // Starts `op` and drains the loop until its completion; returns it.
  exec::Event run(int op) {
    sim.start(plan.ops[static_cast<std::size_t>(op)], 1);
    while (auto e = loop.next()) {
      events.push_back(*e);
      if (e->kind == exec::EventKind::completed && e->op == op) return *e;
    }
    ADD_FAILURE() << "no completion for op " << op;
    return {};
  }
  void drain() {
    while (auto e = loop.next()) events.push_back(*e);
  }
  double now() const { return static_cast<double>(loop.now()) * 1e-6; }
};

exec::PlanBuilder stool_agents(const std::string& cf_place = "table") {
  exec::PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  b.init("position(CF)=" + cf_place);
  return b;
}

TEST(SimMotion, DurationsRespectVelocityLimitsAndGrowWithDistance) {
  Scene s = stool();
  SimBackend sim(s, SimFaults{}, 1);
  SimArm& arm = *sim.arm("right_arm");
  ASSERT_TRUE(arm.move_to(downward({0.70, -0.05, 0.10})).ok);
  Move near = arm.plan(downward({0.70, -0.05, 0.07}));
  Move far = arm.plan(downward({0.70, -0.05, -0.02}));
  Move farther = arm.plan(downward({0.70, -0.05, -0.15}));
  ASSERT_TRUE(near.ok && far.ok && farther.ok);
  auto bound = [&](const Move& m) {
    double t = 0;
    for (std::size_t i = 0; i < m.goal.size(); ++i) {
      double v = arm.limits().velocity[i] * arm.limits().speed_ratio;
      t = std::max(t, std::abs(m.goal[i] - arm.joints()[i]) / v);
    }
    return t;
  };
  for (const Move* m : {&near, &far, &farther}) EXPECT_GE(m->duration, bound(*m) - 1e-9);
  EXPECT_GT(near.duration, 0.0);
  EXPECT_LT(bound(near), bound(far));
  EXPECT_LT(bound(far), bound(farther));
  EXPECT_LT(near.duration, far.duration);
  EXPECT_LT(far.duration, farther.duration);
}

TEST(SimMotion, GetTakesItsTimeFromTheMotion) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6);
  Drive d(b.build());
  exec::Event e = d.run(get);
  EXPECT_TRUE(e.ok) << e.reason;
  EXPECT_GT(d.now(), 1.0);
  EXPECT_NE(d.now(), 6.0);  // not the planner's nominal duration
  EXPECT_EQ(d.sim.world().parts.at("CF").by, "left_arm");
}

TEST(SimMotion, JointsFollowTheProfileAndAStopLeavesThemThere) {
  Scene s = stool();
  SimBackend sim(s, SimFaults{}, 1);
  SimArm& arm = *sim.arm("left_arm");
  std::vector<double> start = arm.joints();
  Move m = arm.move_to(downward({0.60, 0.30, -0.05}), 2.0);
  ASSERT_TRUE(m.ok) << m.message;
  auto profile = kinematics::JointTrajectory::plan(start, m.goal, arm.limits());
  EXPECT_DOUBLE_EQ(profile.duration(), m.duration);
  EXPECT_EQ(arm.joints_at(1.0), start);  // not started yet
  EXPECT_FALSE(arm.moving_at(1.0));
  double t = 2.0 + 0.4 * m.duration;
  EXPECT_TRUE(arm.moving_at(t));
  arm.stop(t);
  std::vector<double> at = profile.position(0.4 * m.duration);
  ASSERT_EQ(arm.joints().size(), start.size());
  int moved = 0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    EXPECT_NEAR(arm.joints()[i], at[i], 1e-12) << i;
    if (std::abs(m.goal[i] - start[i]) < 1e-9) continue;
    ++moved;
    EXPECT_GT(std::abs(arm.joints()[i] - start[i]), 1e-6) << i;
    EXPECT_GT(std::abs(m.goal[i] - arm.joints()[i]), 1e-6) << i;
    EXPECT_GT((arm.joints()[i] - start[i]) * (m.goal[i] - arm.joints()[i]), 0) << i;  // between
  }
  EXPECT_GT(moved, 0);
  EXPECT_FALSE(arm.moving_at(t + m.duration));  // the rest of the motion is dropped
  EXPECT_EQ(arm.joints_at(t + m.duration), arm.joints());
  // The next motion starts where the arm stopped.
  std::vector<double> stopped = arm.joints();
  Move back = arm.move_to(downward({0.60, 0.30, -0.05}), t);
  ASSERT_TRUE(back.ok);
  EXPECT_LT(back.duration, m.duration);
  EXPECT_EQ(arm.joints_at(t), stopped);
}

TEST(SimMotion, CancelledGetStopsTheArmMidMotionAndLeavesThePart) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6);
  Drive d(b.build());
  SimArm& arm = *d.sim.arm("left_arm");
  std::vector<double> home = arm.joints();
  d.sim.start(d.plan.ops[static_cast<std::size_t>(get)], 1);
  std::vector<double> goal = arm.joints();  // where the get would end
  exec::WorldEvent tick;
  d.loop.post_at(1'000'000, exec::world_event(tick));
  ASSERT_TRUE(d.loop.next());
  ASSERT_EQ(d.now(), 1.0);
  ASSERT_TRUE(arm.moving_at(1.0));
  std::vector<double> expected = arm.joints_at(1.0);
  d.sim.cancel(get, 1);
  EXPECT_EQ(arm.joints(), expected);
  EXPECT_NE(arm.joints(), home);
  EXPECT_NE(arm.joints(), goal);
  d.drain();
  for (const exec::Event& e : d.events) EXPECT_NE(e.kind, exec::EventKind::completed);
  EXPECT_EQ(d.sim.world().parts.at("CF").holder, Holder::slot);  // never grasped
  // Started again, the get begins where the arm stopped and takes the part.
  exec::Event again = d.run(get);
  EXPECT_TRUE(again.ok) << again.reason;
  EXPECT_EQ(d.sim.world().parts.at("CF").by, "left_arm");
}

TEST(SimMotion, RightArmCannotGetFromTheSideTable) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"right_arm"}, {"right_arm", "CF"}, 6);
  Drive d(b.build());
  exec::Event e = d.run(get);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.reason, "ik-failed");
}

TEST(SimGripper, VacuumOpeningLosesThePart) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6);
  int hold = b.op("hold", {"left_arm"}, {"left_arm", "CF"}, 4);
  SimFaults f = faults(R"({"sim": {"vacuum_open": [{"arm": "left_arm", "on_start": "hold",
                           "delay": 0.5}]}})");
  Drive d(b.build(), f);
  EXPECT_TRUE(d.run(get).ok);
  double started = d.now();
  exec::Event e = d.run(hold);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.reason, "grasp-lost");
  EXPECT_NEAR(d.now() - started, 0.5, 1e-6);
  EXPECT_EQ(d.sim.world().parts.at("CF").holder, Holder::slot);
  EXPECT_EQ(d.sim.world().parts.at("CF").place, "table");
}

TEST(SimGripper, ElectricGripperIgnoresVacuumOpening) {
  exec::PlanBuilder b = stool_agents("workspace");
  int get = b.op("get", {"right_arm"}, {"right_arm", "CF"}, 6);
  int hold = b.op("hold", {"right_arm"}, {"right_arm", "CF"}, 4);
  SimFaults f = faults(R"({"sim": {"vacuum_open": [{"arm": "right_arm", "on_start": "hold"}]}})");
  Drive d(b.build(), f);
  EXPECT_TRUE(d.run(get).ok);
  EXPECT_TRUE(d.run(hold).ok);
}

TEST(SimGripper, GraspMissProbabilityOneAlwaysMisses) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6);
  Drive d(b.build(), faults(R"({"sim": {"grasp_miss": 1.0}})"));
  exec::Event e = d.run(get);
  EXPECT_EQ(e.reason, "grasp-missed");
}

TEST(SimHuman, OnlyTheHumanNoticesABrokenPart) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6);
  int pass = b.op("pass", {"left_arm"}, {"left_arm", "human", "CF"}, 5);
  int orient = b.op("orient", {"human"}, {"human", "CF"}, 4);
  Drive d(b.build(), faults(R"({"sim": {"broken": ["CF"]}})"));
  EXPECT_TRUE(d.run(get).ok);  // the marker is right: the robot sees nothing wrong
  EXPECT_TRUE(d.run(pass).ok);
  double touched = d.now();
  d.sim.start(d.plan.ops[static_cast<std::size_t>(orient)], 1);
  std::optional<exec::Event> button;
  while (auto e = d.loop.next()) {
    if (e->kind == exec::EventKind::world && e->world.kind == exec::WorldKind::error_button) {
      button = e;
      break;
    }
  }
  ASSERT_TRUE(button);
  EXPECT_EQ(button->world.agent, "left_arm");
  EXPECT_EQ(button->world.op, get);
  EXPECT_NEAR(d.now() - touched, d.sim.scene().human.notice_delay, 1e-6);
  EXPECT_EQ(d.sim.world().parts.at("CF").place, "table");  // a good frame replaces it
}

TEST(SimHuman, PassEndsWithTheHumanPulling) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6);
  int pass = b.op("pass", {"left_arm", "human"}, {"left_arm", "human", "CF"}, 5);
  Drive d(b.build());
  d.run(get);
  const exec::Operator& op = d.plan.ops[static_cast<std::size_t>(pass)];
  d.sim.start(op, 1);
  std::optional<exec::Event> pull;
  while (auto e = d.loop.next()) {
    ASSERT_NE(e->kind, exec::EventKind::completed);  // the arm waits for the person
    if (e->kind == exec::EventKind::world && e->world.kind == exec::WorldKind::force) {
      pull = e;
      break;
    }
  }
  ASSERT_TRUE(pull);
  EXPECT_EQ(pull->world.value, "release");
  EXPECT_EQ(pull->world.agent, "left_arm");
  EXPECT_EQ(d.sim.world().parts.at("CF").holder, Holder::arm);
  EXPECT_TRUE(d.sim.waits_for_pull(pass, 1));
  EXPECT_EQ(d.sim.release(op, 1), "");
  std::optional<exec::Event> done;
  while (auto e = d.loop.next()) {
    if (e->kind == exec::EventKind::completed) {
      done = e;
      break;
    }
  }
  ASSERT_TRUE(done);
  EXPECT_TRUE(done->ok);
  EXPECT_EQ(d.sim.world().parts.at("CF").holder, Holder::human);
}

// Seconds each of three takes lasts with the scene's time noise, for one seed.
std::vector<double> take_times(double noise, std::uint64_t seed) {
  Scene s = stool();
  s.human.time_noise = noise;
  exec::PlanBuilder b = stool_agents("workspace");
  b.init("position(LL)=workspace").init("position(RL)=workspace");
  std::vector<int> takes;
  for (const char* part : {"CF", "LL", "RL"})
    takes.push_back(b.op("take", {"human"}, {"human", part}, 3));
  exec::EventLoop loop(exec::ClockMode::virtual_time);
  exec::Plan plan = b.build();
  SimBackend sim(s, SimFaults{}, seed);
  EXPECT_EQ(sim.open(loop, plan), "");
  std::vector<double> out;
  for (int op : takes) {
    double start = static_cast<double>(loop.now()) * 1e-6;
    sim.start(plan.ops[static_cast<std::size_t>(op)], 1);
    while (auto e = loop.next()) {
      if (e->kind == exec::EventKind::completed) break;
    }
    out.push_back(static_cast<double>(loop.now()) * 1e-6 - start);
  }
  return out;
}

TEST(SimHuman, ActionTimesCarrySeededNoise) {
  EXPECT_EQ(take_times(0, 1), (std::vector<double>{3.0, 3.0, 3.0}));  // the scene's take time
  std::vector<double> noisy = take_times(0.2, 1);
  EXPECT_EQ(noisy, take_times(0.2, 1));
  EXPECT_NE(noisy, take_times(0.2, 2));
  for (double t : noisy) {
    EXPECT_GE(t, 3.0 * 0.8 - 1e-6);
    EXPECT_LE(t, 3.0 * 1.2 + 1e-6);
    EXPECT_NE(t, 3.0);
  }
}

TEST(SimHuman, CannotTakeFromTheRobotsTable) {
  exec::PlanBuilder b = stool_agents();
  int take = b.op("take", {"human"}, {"human", "CF"}, 3);
  Drive d(b.build());
  EXPECT_EQ(d.run(take).reason, "out-of-reach");
}

TEST(SimFaultsScript, ScriptedFailureOfOneAttempt) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6);
  Drive d(b.build(),
          faults(R"({"failures": [{"operator": "get", "attempts": [1], "reason": "jam"}]})"));
  exec::Event e = d.run(get);
  EXPECT_EQ(e.reason, "jam");
  EXPECT_EQ(d.sim.world().parts.at("CF").holder, Holder::slot);
}

TEST(SimFaultsScript, BadSimSectionIsReported) {
  std::string error;
  EXPECT_FALSE(parse_sim_faults(R"({"sim": {"vacuum_open": [{"at": 1}]}})", error));
  EXPECT_EQ(error, "sim.vacuum_open[0]: missing 'arm'");
}

std::vector<double> run_times(std::uint64_t seed) {
  exec::PlanBuilder b = stool_agents();
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6);
  int hand = b.op("hand_over", {"left_arm", "right_arm"}, {"left_arm", "right_arm", "CF"}, 5);
  int hold = b.op("hold", {"right_arm"}, {"right_arm", "CF"}, 4);
  Drive d(b.build(), faults(R"({"sim": {"failure_probability": 0.3}})"), seed);
  std::vector<double> out;
  for (int op : {get, hand, hold}) {
    exec::Event e = d.run(op);
    out.push_back(d.now() + (e.ok ? 0 : 1000));
  }
  return out;
}

TEST(SimDeterminism, SameSeedSameRun) {
  EXPECT_EQ(run_times(7), run_times(7));
  bool differs = false;
  for (std::uint64_t s = 1; s < 20 && !differs; ++s) differs = run_times(s) != run_times(7);
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace coplan::sim
