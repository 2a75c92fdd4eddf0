// The Baxter simulator behind the executor's Backend interface (`--backend sim`). Each robot
// operator becomes arm motions (IK seeded from the current joints, trapezoidal joint-space
// trajectories within the velocity limits times the speed ratio) and gripper actions, so its
// duration and failures (ik-failed, grasp-missed, grasp-lost) come from the robot. The human
// takes, orients and mounts with the scene's action times, pulls parts out of the gripper
// during a pass (force event) and presses an arm's error button when a part is broken or fell.
// The person's own preferences (human.hpp) are sampled at the plan's choice points and sent as
// preference feedback when they differ from the plan. Arm joints follow their trajectories over
// time, so a cancelled operator leaves the arm where its motion had it. Everything runs on the
// loop's timers and two seeded generators (the robot's and the person's), so virtual-clock runs
// are deterministic.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "runtime/executor/backend.hpp"
#include "runtime/sim/arm.hpp"
#include "runtime/sim/faults.hpp"
#include "runtime/sim/human.hpp"
#include "runtime/sim/scene.hpp"
#include "runtime/sim/world.hpp"

namespace coplan::sim {

using exec::Micros;

class SimBackend : public exec::Backend {
 public:
  // Throws kinematics::UrdfError / KinematicsError when the robot description cannot be used.
  SimBackend(Scene scene, SimFaults faults, std::uint64_t seed);

  std::string name() const override { return "sim"; }
  bool supports_virtual_clock() const override { return true; }
  std::string open(exec::EventLoop& loop, const exec::Plan& plan) override;
  void start(const exec::Operator& op, int attempt) override;
  void cancel(int op, int attempt) override;
  void ask(const exec::AskPoint& ask) override;
  // The executor undid work: every part no running operator touches is put where the executor's
  // facts have it (on the slot of its position, in a gripper, in the person's hands, mounted).
  void retract(const exec::Retraction& r) override;
  // The person pulled the part of a pass: the gripper opens (once the arm is at the pass pose)
  // and the pass completes. Refused when the gripper holds nothing (the part fell).
  std::string release(const exec::Operator& op, int attempt) override;
  void set_person_external(bool external) override { person_external_ = external; }
  bool waits_for_pull(int op, int attempt) const override;
  // The world as the plan's part facts (loose, position of a loose part, holding, hand_empty,
  // has, held, mounted), named as the executor names them: "holding(left_arm, CF)" -> "true".
  std::map<std::string, std::string> facts() const;
  // The domain's networks (from the fault script's sim.human): what the plan was made with.
  std::vector<bn::Network> preference_models() const override { return human_.networks; }

  const Scene& scene() const { return scene_; }
  const World& world() const { return world_; }
  SimArm* arm(const std::string& agent);
  // Whether `agent` can reach the part's slot at `place` (IK from the arm's current joints).
  bool reaches(const std::string& agent, const std::string& part, const std::string& place);
  // Perceived position of a part on its slot (marker pose with the scene's noise).
  Eigen::Vector3d perceive(const PartState& p);
  // The person's network named `name` (the domain's with the scene's and the fault script's
  // model files overlaid), or nullptr.
  const bn::Network* person_network(const std::string& name) const;

 private:
  // How an arm takes part in an operator: it holds a part during [hold_from, hold_to] seconds
  // after the start, and still holds it at the end when `holds_after`.
  struct ArmUse {
    std::string agent;
    std::string part;
    double hold_from = 0, hold_to = 0;
    bool holds_after = false;
    // The use ends by opening the gripper where the part is to be left: an opening during it
    // only lets go early, and the part lands where it was being put down.
    bool lets_go = false;
  };
  struct Outcome {
    double duration = 0;
    std::string reason;  // empty: success
    std::vector<ArmUse> arms;
    double arrives = -1;  // a pass: seconds after the start when the arm is at the pass pose
    Eigen::Vector3d pass_at = Eigen::Vector3d::Zero();
  };
  struct VacuumTime {
    double at = 0;  // s
    bool detected = true;
  };
  struct ArmState {
    std::unique_ptr<SimArm> arm;
    std::vector<VacuumTime> vacuum;  // pending openings, sorted
    exec::TimerId idle_button;       // error button for a part lost while idle
    bool fell_sensed = false;        // its part fell while it waited, and its sensor saw it
  };
  struct Running {
    exec::TimerId done;
    double start = 0;  // s
    World before;      // the world when it started
    std::vector<ArmUse> arms;
    std::vector<std::string> agents;
    // A pass waiting for the person's pull: the attempt, the arm, the part, the person, when the
    // arm is at the pass pose (s) and the simulated person's pull on its way.
    bool passing = false;
    int attempt = 0;
    std::string arm, part, person;
    double arrives = 0;
    exec::TimerId pull;
  };

  Outcome perform(const exec::Operator& op);
  Outcome get(const exec::Operator& op);
  Outcome hand_over(const exec::Operator& op);
  struct HeldMove {
    std::string agent;
    SimArm* arm;
    PartState* part;
    Move move;
  };
  std::optional<HeldMove> move_held(const exec::Operator& op, const std::string& kind,
                                    std::size_t part, Outcome& out);
  Outcome pass(const exec::Operator& op);
  void wait_for_pull(const exec::Operator& op, int attempt, const Outcome& out, Running& run);
  Outcome hold(const exec::Operator& op);
  Outcome release(const exec::Operator& op);
  Outcome human_action(const exec::Operator& op, const std::string& action);
  double put_back(SimArm& arm, PartState& p, double at);
  void stop_arms(const exec::Operator& op);
  void undo_uncommitted(const Running& r, double t);
  void decide(std::size_t choice);
  const std::string* outcome(std::size_t choice);
  std::string load_person_networks();
  double human_time(double nominal);
  double after(const Outcome& out) const { return now_s() + out.duration; }
  std::optional<double> notice_broken(const std::string& part, double redo);
  void apply_vacuum(const exec::Operator& op, Outcome& out);
  void settle_idle(const std::string& agent, double start);
  bool fell_seen_by(const std::vector<std::string>& agents) const;
  void check_arm_vacuum(const exec::Operator& op, const ArmUse& use, Outcome& out);
  void drop(const std::string& part);
  void add_vacuum(const std::string& agent, double at, bool detected);
  void schedule_script_events(const exec::Operator& op, int attempt);
  void schedule_vacuum(const exec::Operator& op, int attempt);
  const backends::ScriptedFailure* scripted_failure(const exec::Operator& op, int attempt) const;
  void press_button(const std::string& agent, int op, double at);
  void init_world(const exec::Plan& plan);
  void build_arms();
  std::string unreached(const exec::Plan& plan);
  void fit_scene(const exec::Plan& plan, const std::string& why);
  double gripper_time(const std::string& agent, bool close) const;
  std::string param(const exec::Operator& op, std::size_t i) const;
  double now_s() const;
  double uniform();
  double gaussian();
  double human_uniform();

  Scene scene_;
  SimFaults faults_;
  std::uint64_t rng_;
  std::uint64_t human_rng_;
  std::map<std::string, ArmState> arms_;
  World world_;
  exec::EventLoop* loop_ = nullptr;
  const exec::Plan* plan_ = nullptr;
  std::map<int, Running> running_;
  HumanModel human_;
  std::map<std::string, bn::Network> person_;  // by network name
  std::map<int, std::vector<std::size_t>> choices_of_op_;
  std::vector<bool> decided_;
  std::vector<std::optional<std::string>> outcomes_;  // the person's draw per choice
  bool person_external_ = false;                      // --human terminal pulls, not the model
};

// The backend for `coplan run --backend sim`: the scene is named by the fault script's
// "sim.scene" (a stdlib scene name or a path; default "stool"). Returns nullptr with `error`
// set when the scene or the fault script is bad.
std::unique_ptr<exec::Backend> make_sim_backend(const std::string& faults_text, std::uint64_t seed,
                                                std::string& error);

}  // namespace coplan::sim
