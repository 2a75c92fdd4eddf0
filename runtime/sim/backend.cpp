#include "runtime/sim/backend.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "compiler/support/file_reader.hpp"
#include "runtime/backends/scripted.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/model_file.hpp"
#include "runtime/kinematics/robot.hpp"
#include "runtime/kinematics/urdf.hpp"

namespace coplan::sim {

namespace {

Micros to_micros(double seconds) {
  return static_cast<Micros>(std::llround(seconds * 1e6));
}

bool listed(const std::vector<int>& attempts, int attempt) {
  return attempts.empty() || std::find(attempts.begin(), attempts.end(), attempt) != attempts.end();
}

// Lifts a position by `dz`.
Eigen::Vector3d above(Eigen::Vector3d p, double dz) {
  p.z() += dz;
  return p;
}

}  // namespace

SimBackend::SimBackend(Scene scene, SimFaults faults, std::uint64_t seed)
    : scene_(std::move(scene)),
      faults_(std::move(faults)),
      rng_(seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL),
      human_rng_(seed * 0xD1B54A32D192ED03ULL + 0x8CB92BA72F3D8DD7ULL),
      human_(std::move(faults_.human)) {
  build_arms();
}

void SimBackend::build_arms() {
  if (faults_.notice_delay) scene_.human.notice_delay = *faults_.notice_delay;
  kinematics::UrdfModel model =
      kinematics::load_urdf(kinematics::resolve_robot_description(scene_.robot));
  arms_.clear();
  for (const ArmSpec& spec : scene_.arms) {
    ArmSpec s = spec;
    if (faults_.grasp_miss) s.gripper.miss_probability = *faults_.grasp_miss;
    arms_[s.agent].arm = std::make_unique<SimArm>(model, s, scene_.speed_ratio);
  }
}

// The first reach fact of the plan's initial state, reaches(ARM, PLACE), that the scene does not
// bear out: ARM finds no IK solution for some part's slot at PLACE. "" when there is none.
std::string SimBackend::unreached(const exec::Plan& plan) {
  for (const exec::Atom& a : plan.initial) {
    const std::string& fact = plan.facts[static_cast<std::size_t>(a.fact)];
    if (!fact.starts_with("reaches(") || plan.values[static_cast<std::size_t>(a.value)] != "true") {
      continue;
    }
    std::size_t comma = fact.find(", ");
    if (comma == std::string::npos || !fact.ends_with(")")) continue;
    std::string agent = fact.substr(8, comma - 8);
    std::string place = fact.substr(comma + 2, fact.size() - comma - 3);
    if (!arms_.count(agent)) continue;
    for (const PartSpec& p : scene_.parts) {
      if (p.slots.count(place) && !reaches(agent, p.id, place)) {
        return fact + ", but " + agent + " finds no IK solution for " + p.id + "'s " + place +
               " slot";
      }
    }
  }
  return "";
}

// A fault script that names no scene runs in the first shipped scene (stdlib/scenes, by name)
// whose arms reach what the plan says they reach, so that a problem declaring another cell
// (domains/stool/test2_case1.task: the right arm reaches the table) gets that cell. When none
// fits, the default scene stays and the unreachable gets fail with ik-failed.
void SimBackend::fit_scene(const exec::Plan& plan, const std::string& why) {
  auto stdlib = kinematics::find_stdlib();
  if (!stdlib) return;
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(*stdlib / "scenes", ec)) {
    if (e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::string current = std::filesystem::path(resolve_scene(faults_.scene)).filename().string();
  Scene kept = scene_;
  for (const auto& f : files) {
    if (f.filename() == current) continue;
    std::string error;
    auto other = load_scene(f.string(), error);
    if (!other) continue;
    scene_ = std::move(*other);
    build_arms();
    if (unreached(plan).empty()) {
      exec::WorldEvent w;
      w.value = "sim: the plan says " + why + " in scene " + faults_.scene + "; running in scene " +
                f.stem().string() + ", where its arms reach what the plan says";
      loop_->post(exec::world_event(std::move(w)));
      return;
    }
  }
  scene_ = std::move(kept);
  build_arms();
}

namespace {

// splitmix64 step, as a uniform number in [0, 1).
double next_uniform(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace

double SimBackend::uniform() {
  return next_uniform(rng_);
}

// The person draws from a stream of their own, so their choices do not shift the robot's noise.
double SimBackend::human_uniform() {
  return next_uniform(human_rng_);
}

double SimBackend::gaussian() {
  double u = std::max(uniform(), 1e-12);
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * uniform());
}

double SimBackend::now_s() const {
  return static_cast<double>(loop_->now()) * 1e-6;
}

SimArm* SimBackend::arm(const std::string& agent) {
  auto it = arms_.find(agent);
  return it == arms_.end() ? nullptr : it->second.arm.get();
}

std::string SimBackend::param(const exec::Operator& op, std::size_t i) const {
  return i < op.params.size() ? op.params[i].second : std::string();
}

double SimBackend::gripper_time(const std::string& agent, bool close) const {
  const GripperSpec& g = arms_.at(agent).arm->spec().gripper;
  return close ? g.close_time : g.open_time;
}

Eigen::Vector3d SimBackend::perceive(const PartState& p) {
  Eigen::Vector3d pos = *scene_.part(p.id)->slot(p.piece, p.place);
  double sigma = scene_.perception.position_noise;
  for (int i = 0; i < 3; ++i) pos[i] += sigma * gaussian();
  return pos;
}

bool SimBackend::reaches(const std::string& agent, const std::string& part,
                         const std::string& place) {
  SimArm* a = arm(agent);
  const PartSpec* p = scene_.part(part);
  if (!a || !p || !p->slots.count(place)) return false;
  return a->reaches(downward(above(p->slots.at(place), scene_.grasp_height)));
}

void SimBackend::init_world(const exec::Plan& plan) {
  world_.parts.clear();
  for (const PartSpec& spec : scene_.parts) {
    PartState p;
    p.id = spec.id;
    p.place = spec.slots.begin()->first;
    p.broken = faults_.broken.count(spec.id) > 0;
    p.marker = spec.marker;
    world_.parts[spec.id] = p;
  }
  for (const exec::Atom& a : plan.initial) {
    const std::string& fact = plan.facts[static_cast<std::size_t>(a.fact)];
    if (!fact.starts_with("position(") || !fact.ends_with(")")) continue;
    PartState* p = world_.part(fact.substr(9, fact.size() - 10));
    const std::string& place = plan.values[static_cast<std::size_t>(a.value)];
    if (p && scene_.part(p->id)->slots.count(place)) p->place = place;
  }
  for (auto& [id, p] : world_.parts) p.origin = p.place;
}

std::string SimBackend::open(exec::EventLoop& loop, const exec::Plan& plan) {
  loop_ = &loop;
  plan_ = &plan;
  for (const std::string& agent : plan.agents) {
    if (!plan.is_human(plan.find_agent(agent)) && !arms_.count(agent)) {
      return "sim: the plan's agent '" + agent + "' is not an arm of the scene";
    }
  }
  if (!faults_.scene_given) {
    if (std::string why = unreached(plan); !why.empty()) fit_scene(plan, why);
  }
  init_world(plan);
  world_.bin.clear();
  if (std::string e = load_person_networks(); !e.empty()) return e;
  choices_of_op_.clear();
  decided_.assign(human_.choices.size(), false);
  outcomes_.assign(human_.choices.size(), std::nullopt);
  for (std::size_t i = 0; i < human_.choices.size(); ++i) {
    for (int op : human_.choices[i].ops) choices_of_op_[op].push_back(i);
  }
  for (const backends::ScriptedEvent& e : faults_.script.events) {
    if (e.at < 0 || !e.on_start.empty()) continue;
    exec::WorldEvent w = e.event;
    if (!e.op.empty()) w.op = plan.find_op(e.op);
    loop.post_at(to_micros(e.at), exec::world_event(std::move(w)));
  }
  for (const VacuumOpen& v : faults_.vacuum) {
    if (v.at >= 0 && v.on_start.empty()) add_vacuum(v.arm, v.at, v.detected);
  }
  if (faults_.kill_at >= 0) {
    loop.post_at(to_micros(faults_.kill_at), exec::backend_lost("sim: kill button pressed"));
  }
  return "";
}

void SimBackend::add_vacuum(const std::string& agent, double at, bool detected) {
  auto it = arms_.find(agent);
  if (it == arms_.end() || it->second.arm->spec().gripper.type != GripperType::vacuum) return;
  auto& v = it->second.vacuum;
  v.push_back({at, detected});
  std::sort(v.begin(), v.end(),
            [](const VacuumTime& a, const VacuumTime& b) { return a.at < b.at; });
}

void SimBackend::schedule_script_events(const exec::Operator& op, int attempt) {
  for (const backends::ScriptedEvent& e : faults_.script.events) {
    if (e.on_start.empty() || e.on_attempt != attempt || !backends::matches(e.on_start, op)) {
      continue;
    }
    if (e.never) continue;  // the person does not take the part
    loop_->post_after(to_micros(e.delay),
                      exec::world_event(backends::scripted_world_event(e, *plan_, &op)));
  }
}

void SimBackend::schedule_vacuum(const exec::Operator& op, int attempt) {
  for (const VacuumOpen& v : faults_.vacuum) {
    if (!v.on_start.empty() && listed(v.attempts, attempt) && backends::matches(v.on_start, op)) {
      add_vacuum(v.arm, now_s() + v.delay, v.detected);
    }
  }
}

const backends::ScriptedFailure* SimBackend::scripted_failure(const exec::Operator& op,
                                                              int attempt) const {
  return backends::find_failure(faults_.script, op, attempt);
}

void SimBackend::press_button(const std::string& agent, int op, double at) {
  exec::WorldEvent w;
  w.kind = exec::WorldKind::error_button;
  w.agent = agent;
  w.op = op;
  loop_->post_at(to_micros(at), exec::world_event(std::move(w)));
}

void SimBackend::start(const exec::Operator& op, int attempt) {
  if (auto it = choices_of_op_.find(op.id); it != choices_of_op_.end()) {
    for (std::size_t c : it->second) decide(c);
  }
  stop_arms(op);
  schedule_script_events(op, attempt);
  schedule_vacuum(op, attempt);
  Running run;
  run.start = now_s();
  for (int a : op.agents) {
    if (a >= 0 && arms_.count(plan_->agents[static_cast<std::size_t>(a)])) {
      run.agents.push_back(plan_->agents[static_cast<std::size_t>(a)]);
    }
  }
  // What fell from a gripper while its arm waited is settled before the operator acts: a part
  // the operator grasps now is not the one that fell.
  for (const std::string& agent : run.agents) settle_idle(agent, run.start);
  run.before = world_;
  Outcome out = perform(op);
  if (const backends::ScriptedFailure* f = scripted_failure(op, attempt)) {
    world_ = run.before;
    if (f->hang) {
      running_[op.id] = std::move(run);  // no completion: only a cancel ends it
      return;
    }
    if (f->after >= 0) out.duration = f->after;
    out.reason = f->reason;
  } else if (out.reason.empty()) {
    apply_vacuum(op, out);
  } else if (out.reason == "not-holding" && fell_seen_by(run.agents)) {
    out.reason = "grasp-lost";
  }
  bool robot = !plan_->is_human(op.agents.empty() ? -1 : op.agents.front());
  if (robot && out.reason.empty() && faults_.failure_probability > 0 &&
      uniform() < faults_.failure_probability) {
    world_ = run.before;
    out.reason = "action-failed";
  }
  bool ok = out.reason.empty();
  if (ok) run.arms = out.arms;
  if (ok && out.arrives >= 0) {
    wait_for_pull(op, attempt, out, run);
    running_[op.id] = std::move(run);
    return;
  }
  run.done =
      loop_->post_after(to_micros(out.duration), exec::completion(op.id, attempt, ok, out.reason));
  running_[op.id] = std::move(run);
}

// An arm that starts an operator stops whatever motion is left of its last one (which ended,
// failed or was cancelled): its next move starts where it is now.
void SimBackend::stop_arms(const exec::Operator& op) {
  double now = now_s();
  for (int a : op.agents) {
    if (a < 0) continue;
    auto it = arms_.find(plan_->agents[static_cast<std::size_t>(a)]);
    if (it != arms_.end()) it->second.arm->stop(now);
  }
}

// A cancelled operator leaves the world as far as it got: a part it had not yet grasped (or not
// yet let go of) is where it was when the operator started.
void SimBackend::undo_uncommitted(const Running& r, double t) {
  double rel = t - r.start;
  for (const ArmUse& use : r.arms) {
    bool committed = use.holds_after ? rel >= use.hold_from : rel >= use.hold_to;
    auto before = r.before.parts.find(use.part);
    // A part whose piece went into the discard bin meanwhile stays with its spare.
    if (!committed && before != r.before.parts.end() &&
        before->second.piece == world_.parts[use.part].piece) {
      world_.parts[use.part] = before->second;
    }
  }
}

void SimBackend::cancel(int op, int) {
  auto it = running_.find(op);
  if (it == running_.end()) return;
  double now = now_s();
  if (it->second.done.valid()) loop_->cancel(it->second.done);
  if (it->second.pull.valid()) loop_->cancel(it->second.pull);
  for (const std::string& agent : it->second.agents) arms_.at(agent).arm->stop(now);
  undo_uncommitted(it->second, now);
  running_.erase(it);
}

// --- agreement with the executor -------------------------------------------------------------

namespace {

// A fact's value in the executor's state, "" when the executor's plan has no such fact.
std::string fact_value(const exec::Retraction& r, const std::map<std::string, int>& index,
                       const std::string& fact) {
  auto it = index.find(fact);
  if (it == index.end()) return "";
  auto f = static_cast<std::size_t>(it->second);
  int v = f < r.state.size() ? r.state[f] : r.plan.false_value();
  return r.plan.values[static_cast<std::size_t>(v)];
}

// Whether a ground fact such as "holding(left_arm, CF)" names `object` among its arguments.
bool mentions(const std::string& fact, const std::string& object) {
  std::size_t open = fact.find('(');
  if (open == std::string::npos) return false;
  std::size_t from = open + 1;
  while (from < fact.size()) {
    std::size_t end = fact.find_first_of(",)", from);
    if (end == std::string::npos) end = fact.size();
    std::size_t b = fact.find_first_not_of(' ', from);
    if (b < end && fact.compare(b, end - b, object) == 0) return true;
    from = end + 1;
  }
  return false;
}

// Whether the simulator models the fact (SimBackend::facts): where a part is and who holds it.
bool simulated(const std::string& fact) {
  for (const char* kind :
       {"loose(", "position(", "holding(", "hand_empty(", "has(", "held(", "mounted(", "placed("}) {
    if (fact.starts_with(kind)) return true;
  }
  return false;
}

}  // namespace

void SimBackend::retract(const exec::Retraction& r) {
  std::map<std::string, int> index;
  for (std::size_t f = 0; f < r.plan.facts.size(); ++f)
    index[r.plan.facts[f]] = static_cast<int>(f);
  // Parts that an operator still under way changes are left to it: their facts agree once it
  // is done (or is undone in turn).
  std::vector<std::string> busy;
  for (int id : r.running) {
    if (id < 0 || id >= static_cast<int>(r.plan.ops.size())) continue;
    for (const exec::Atom& a : r.plan.ops[static_cast<std::size_t>(id)].effects) {
      const std::string& fact = r.plan.facts[static_cast<std::size_t>(a.fact)];
      if (!simulated(fact)) continue;
      for (const auto& [part, state] : world_.parts) {
        if (mentions(fact, part)) busy.push_back(part);
      }
    }
  }
  std::vector<std::string> humans;
  for (std::size_t a = 0; a < r.plan.agents.size(); ++a) {
    if (r.plan.is_human(static_cast<int>(a))) humans.push_back(r.plan.agents[a]);
  }
  for (auto& [id, p] : world_.parts) {
    if (std::find(busy.begin(), busy.end(), id) != busy.end()) continue;
    if (p.holder == Holder::discarded) continue;  // no piece of it is left to put anywhere
    auto is_true = [&](const std::string& fact) { return fact_value(r, index, fact) == "true"; };
    std::string arm_by, human_by;
    for (const auto& [agent, state] : arms_) {
      if (is_true("holding(" + agent + ", " + id + ")")) arm_by = agent;
    }
    for (const std::string& h : humans) {
      if (is_true("has(" + h + ", " + id + ")")) human_by = h;
    }
    if (!arm_by.empty()) {
      p.holder = Holder::arm;
      p.by = arm_by;
      p.held = is_true("held(" + id + ")");
    } else if (!human_by.empty()) {
      p.holder = Holder::human;
      p.by = human_by;
      p.held = false;
    } else if (is_true("mounted(" + id + ")") || is_true("placed(" + id + ")")) {
      p.holder = is_true("mounted(" + id + ")") ? Holder::mounted : Holder::bench;
      p.by.clear();
      p.held = false;
    } else if (is_true("loose(" + id + ")")) {
      std::string place = fact_value(r, index, "position(" + id + ")");
      if (!scene_.part(id)->slots.count(place)) place = p.origin;
      if (p.holder != Holder::slot || p.place != place) {
        world_.put_on_slot(p, place);
        p.grasp_arm.clear();
        p.grasp_op = -1;
      }
    } else {
      continue;  // the executor's facts do not say where it is
    }
    p.lost_from.clear();
  }
}

std::map<std::string, std::string> SimBackend::facts() const {
  std::map<std::string, std::string> out;
  std::vector<std::string> humans;
  for (std::size_t a = 0; plan_ && a < plan_->agents.size(); ++a) {
    if (plan_->is_human(static_cast<int>(a))) humans.push_back(plan_->agents[a]);
  }
  auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  for (const auto& [agent, state] : arms_) {
    bool empty = true;
    for (const auto& [id, p] : world_.parts) empty = empty && !World::holds(p, agent);
    out["hand_empty(" + agent + ")"] = flag(empty);
  }
  for (const auto& [id, p] : world_.parts) {
    out["loose(" + id + ")"] = flag(p.holder == Holder::slot);
    if (p.holder == Holder::slot) out["position(" + id + ")"] = p.place;
    out["mounted(" + id + ")"] = flag(p.holder == Holder::mounted);
    out["placed(" + id + ")"] = flag(p.holder == Holder::bench);
    out["held(" + id + ")"] = flag(p.holder == Holder::arm && p.held);
    for (const auto& [agent, state] : arms_) {
      out["holding(" + agent + ", " + id + ")"] = flag(World::holds(p, agent));
    }
    for (const std::string& h : humans) {
      out["has(" + h + ", " + id + ")"] = flag(p.holder == Holder::human && p.by == h);
    }
  }
  return out;
}

// --- the person's preferences ----------------------------------------------------------------

std::string SimBackend::load_person_networks() {
  person_.clear();
  for (const bn::Network& n : human_.networks) person_.emplace(n.name(), n);
  for (const std::string& path : {scene_.human.model, human_.model}) {
    if (path.empty()) continue;
    coplan::FileReadError failure;
    std::string text =
        coplan::read_regular_file(path, coplan::kDefaultMaxFileBytes, failure).value_or("");
    if (failure.kind != coplan::ReadFailure::none) {
      return "sim: " + path + ": not a readable model file (" + coplan::read_error_reason(failure) +
             ")";
    }
    auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("network")) {
      return "sim: " + path + ": not a readable model file (docs/bn-model-file.md)";
    }
    std::string name = j["network"].is_string() ? j["network"].get<std::string>() : "";
    auto it = person_.find(name);
    bn::Status s = bn::ok_status();
    if (it != person_.end()) {
      s = bn::overlay_model(it->second, text, path);
    } else if (auto net = network_from_model(j)) {
      person_.emplace(name, std::move(*net));
    } else {
      s = net.error();
    }
    if (!s) return "sim: human model " + path + ": " + s.error().message;
  }
  return "";
}

const bn::Network* SimBackend::person_network(const std::string& name) const {
  auto it = person_.find(name);
  return it == person_.end() ? nullptr : &it->second;
}

// The person's outcome for a choice, drawn once from their own network -- at the choice's ask
// point or when its first operator starts, whichever comes first -- so that what they answer
// and the preference they state later come from the same draw. nullptr when they cannot decide.
const std::string* SimBackend::outcome(std::size_t i) {
  if (outcomes_[i]) return outcomes_[i]->empty() ? nullptr : &*outcomes_[i];
  outcomes_[i] = "";
  const HumanChoice& c = human_.choices[i];
  const bn::Network* net = person_network(c.network);
  if (!net) return nullptr;
  auto value = sample_outcome(*net, c, human_uniform());
  if (!value) {
    exec::WorldEvent w;
    w.value = "simulated human: cannot decide " + c.task + ": " + value.error().message;
    loop_->post(exec::world_event(std::move(w)));
    return nullptr;
  }
  outcomes_[i] = *value;
  return &*outcomes_[i];
}

// When the first operator of a choice starts and the plan follows another outcome than the
// person's, they say so (preference feedback).
void SimBackend::decide(std::size_t i) {
  if (decided_[i]) return;
  decided_[i] = true;
  const HumanChoice& c = human_.choices[i];
  const std::string* value = outcome(i);
  if (!value || *value == c.planned) return;
  exec::WorldEvent w;
  w.kind = exec::WorldKind::preference;
  w.network = c.network;
  w.node = c.node;
  w.given = c.given;
  w.value = *value;
  loop_->post(exec::world_event(std::move(w)));
}

double SimBackend::human_time(double nominal) {
  double noise = scene_.human.time_noise;
  if (noise <= 0) return nominal;
  return nominal * (1.0 + noise * (2.0 * human_uniform() - 1.0));
}

void SimBackend::ask(const exec::AskPoint& ask) {
  exec::WorldEvent w;
  w.kind = exec::WorldKind::answer;
  w.task = ask.task;
  // A scripted answer is the person's outcome; otherwise they answer with their own draw.
  auto it = faults_.script.answers.find(ask.task);
  w.value = it != faults_.script.answers.end() ? it->second : ask.chosen;
  if (ask.op >= 0 && it == faults_.script.answers.end()) {
    // The way an operator is done: the person answers from their own network, among the
    // variants the question offers.
    const bn::Network* net = person_network(ask.network);
    auto node = net ? net->node_id(ask.node) : bn::Result<bn::NodeId>(bn::make_error("no network"));
    auto evidence = net && node ? bn::make_evidence(*net, ask.given)
                                : bn::Result<bn::Evidence>(bn::make_error("no node"));
    if (net && node && evidence) {
      auto post = bn::Engine(*net).posterior(*node, *evidence);
      if (post) {
        double total = 0;
        for (const auto& [value, p] : ask.candidates) {
          auto v = net->value_index(*node, value);
          if (v) total += (*post)[static_cast<std::size_t>(*v)];
        }
        double u = human_uniform() * total, sum = 0;
        for (const auto& [value, p] : ask.candidates) {
          auto v = net->value_index(*node, value);
          if (!v) continue;
          sum += (*post)[static_cast<std::size_t>(*v)];
          w.value = value;
          if (u < sum) break;
        }
      }
    }
  }
  for (std::size_t i = 0; i < human_.choices.size(); ++i) {
    if (human_.choices[i].task != ask.task || human_.choices[i].node != ask.node) continue;
    if (it != faults_.script.answers.end()) {
      if (!outcomes_[i]) outcomes_[i] = it->second;
    } else if (const std::string* value = outcome(i)) {
      w.value = *value;
    }
  }
  loop_->post_after(to_micros(faults_.script.answer_delay), exec::world_event(std::move(w)));
}

SimBackend::Outcome SimBackend::perform(const exec::Operator& op) {
  if (op.name == "get") return get(op);
  if (op.name == "hand_over") return hand_over(op);
  if (op.name == "pass") return pass(op);
  if (op.name == "hold") return hold(op);
  if (op.name == "release") return release(op);
  if (op.name == "take" || op.name == "orient" || op.name == "mount") {
    return human_action(op, op.name);
  }
  Outcome out;
  out.duration = static_cast<double>(op.duration) * 1e-6;
  return out;
}

// --- vacuum --------------------------------------------------------------------------------

void SimBackend::drop(const std::string& part) {
  PartState* p = world_.part(part);
  if (p) world_.put_on_slot(*p, p->origin);
}

void SimBackend::apply_vacuum(const exec::Operator& op, Outcome& out) {
  for (const ArmUse& use : out.arms) check_arm_vacuum(op, use, out);
}

void SimBackend::settle_idle(const std::string& agent, double start) {
  ArmState& s = arms_.at(agent);
  auto& v = s.vacuum;
  s.fell_sensed = false;
  if (s.idle_button.valid() && !v.empty() && v.front().at < start) {
    PartState* p = world_.held_by(agent);
    if (p) drop(p->id);  // it fell while the arm waited
    if (p && v.front().detected) {
      // The gripper's sensor saw it go: the arm's next operator with the part fails
      // `grasp-lost` at once, and nobody needs to press the button.
      s.fell_sensed = true;
      loop_->cancel(s.idle_button);
    }  // else the person saw it and the button is on its way
    v.erase(v.begin());
  } else if (s.idle_button.valid()) {
    loop_->cancel(s.idle_button);  // still held: the opening is judged again below
  }
  s.idle_button = {};
  while (!v.empty() && v.front().at < start) v.erase(v.begin());  // nothing was held then
}

// Whether one of the agents' grippers sensed its part fall while it waited (settle_idle).
bool SimBackend::fell_seen_by(const std::vector<std::string>& agents) const {
  return std::any_of(agents.begin(), agents.end(),
                     [&](const std::string& a) { return arms_.at(a).fell_sensed; });
}

void SimBackend::check_arm_vacuum(const exec::Operator& op, const ArmUse& use, Outcome& out) {
  ArmState& s = arms_.at(use.agent);
  double start = now_s();  // start() has settled what fell before
  auto& v = s.vacuum;
  if (v.empty()) return;
  VacuumTime t = v.front();
  double rel = t.at - start;
  bool during = rel >= use.hold_from && rel <= use.hold_to && rel < out.duration;
  PartState* p = world_.part(use.part);
  if (!p || (!during && !(use.holds_after && rel >= out.duration))) return;
  int grasp_op = p->grasp_op >= 0 ? p->grasp_op : op.id;
  double at = t.at + scene_.human.notice_delay;
  if (!during) {  // the part falls after the operator, while the arm waits
    exec::WorldEvent w;
    w.kind = exec::WorldKind::error_button;
    w.agent = use.agent;
    w.op = grasp_op;
    s.idle_button = loop_->post_at(to_micros(at), exec::world_event(std::move(w)));
    return;
  }
  v.erase(v.begin());
  if (use.lets_go) {  // lowered onto where it is released: it lands there, nothing is lost
    exec::WorldEvent w;
    w.kind = exec::WorldKind::note;
    w.value = "sim: " + use.agent + "'s vacuum opens while it lowers " + use.part +
              ", which lands where it was being put down";
    loop_->post_at(to_micros(t.at), exec::world_event(std::move(w)));
    return;
  }
  drop(use.part);
  if (t.detected) {
    out.duration = rel;
    out.reason = "grasp-lost";
  } else {
    p->lost_from = use.agent;
    press_button(use.agent, grasp_op, at);
  }
}

// --- robot operators -----------------------------------------------------------------------

double SimBackend::put_back(SimArm& a, PartState& p, double at) {
  Eigen::Vector3d slot = *scene_.part(p.id)->slot(p.piece, p.origin);
  Move m = a.move_to(downward(above(slot, scene_.grasp_height)), at);
  world_.put_on_slot(p, p.origin);
  return m.duration + gripper_time(a.spec().agent, false);
}

SimBackend::Outcome SimBackend::get(const exec::Operator& op) {
  Outcome out;
  std::string agent = param(op, 0);
  SimArm* a = arm(agent);
  PartState* p = world_.part(param(op, 1));
  out.duration = scene_.perception.detect_time;
  if (!a || !p || p->holder != Holder::slot) {
    // Every piece of a discarded part is in the bin: nothing carries its marker any more.
    out.reason = p && p->holder == Holder::discarded ? "no-spare" : "part-not-found";
    return out;
  }
  if (PartState* other = world_.held_by(agent)) out.duration += put_back(*a, *other, after(out));
  Eigen::Vector3d at = perceive(*p);
  if (op.variant == "GrabLeft") at.y() += scene_.variant_offset;
  if (op.variant == "GrabRight") at.y() -= scene_.variant_offset;
  Eigen::Vector3d grasp = above(at, scene_.grasp_height);
  for (const Eigen::Vector3d& target : {above(grasp, scene_.approach_height), grasp}) {
    Move m = a->move_to(downward(target), after(out));
    if (!m.ok) {
      out.reason = "ik-failed";
      return out;
    }
    out.duration += m.duration;
  }
  out.duration += gripper_time(agent, true);
  double grasped = out.duration;
  out.duration += a->move_to(downward(above(grasp, scene_.approach_height)), after(out)).duration;
  if (uniform() < a->spec().gripper.miss_probability) {
    out.reason = "grasp-missed";
    return out;
  }
  p->holder = Holder::arm;
  p->by = agent;
  p->grasp_arm = agent;
  p->grasp_op = op.id;
  p->lost_from.clear();
  out.arms.push_back({agent, p->id, grasped, out.duration, true});
  return out;
}

SimBackend::Outcome SimBackend::hand_over(const exec::Operator& op) {
  Outcome out;
  std::string from = param(op, 0), to = param(op, 1);
  SimArm* a = arm(from);
  SimArm* b = arm(to);
  PartState* p = world_.part(param(op, 2));
  if (!a || !b || !p || !World::believes_holding(*p, from)) {
    out.reason = "not-holding";
    return out;
  }
  const Pose* pa = scene_.pose("hand_over." + from);
  const Pose* pb = scene_.pose("hand_over." + to);
  if (!pa || !pb) {
    out.reason = "no-pose";
    return out;
  }
  Move ma = a->move_to(*pa, now_s());
  Move mb = b->move_to(*pb, now_s());
  if (!ma.ok || !mb.ok) {
    out.reason = "ik-failed";
    return out;
  }
  double meet = std::max(ma.duration, mb.duration);
  double closed = meet + gripper_time(to, true);
  out.duration = closed + gripper_time(from, false);
  if (World::holds(*p, from)) p->by = to;
  out.arms.push_back({from, p->id, 0, closed, false});
  out.arms.push_back({to, p->id, closed, out.duration, true});
  return out;
}

// Moves the arm named by the operator's first parameter, holding the part named by parameter
// `part`, to the scene pose `KIND.VARIANT` (or `KIND`). Nothing, with out.reason set, when the
// arm does not hold the part, the scene has no such pose, or no IK solution reaches it.
std::optional<SimBackend::HeldMove> SimBackend::move_held(const exec::Operator& op,
                                                          const std::string& kind, std::size_t part,
                                                          Outcome& out) {
  HeldMove h{param(op, 0), arm(param(op, 0)), world_.part(param(op, part)), {}};
  const Pose* target = scene_.pose(kind + "." + op.variant);
  if (!target) target = scene_.pose(kind);
  if (!h.arm || !h.part || !World::believes_holding(*h.part, h.agent) || !target) {
    out.reason = h.arm && target ? "not-holding" : "no-pose";
    return std::nullopt;
  }
  h.move = h.arm->move_to(*target, now_s());
  if (!h.move.ok) {
    out.reason = "ik-failed";
    return std::nullopt;
  }
  return h;
}

// A pass moves the arm to the pass pose, where it waits with the part for the person's pull
// (start() and wait_for_pull); the part is the person's only once they pulled it (release()).
// The duration is the expected end, pull_delay after arriving, for the vacuum's window.
SimBackend::Outcome SimBackend::pass(const exec::Operator& op) {
  Outcome out;
  auto held = move_held(op, "pass", 2, out);
  if (!held) return out;
  const Pose* target = scene_.pose("pass." + op.variant);
  if (!target) target = scene_.pose("pass");
  double arrives = held->move.duration;
  if (!exec::completes_on_release(*plan_, op)) {
    // Not a joint operation with the person (a plan of the arm alone): the arm lets go at the
    // pose and the part is the person's, without a pull.
    out.duration = arrives + gripper_time(held->agent, false);
    if (World::holds(*held->part, held->agent)) {
      held->part->holder = Holder::human;
      held->part->by = param(op, 1);
    }
    out.arms.push_back({held->agent, held->part->id, 0, arrives, false});
    return out;
  }
  out.arrives = arrives;
  out.pass_at = target->position;
  double pulled = out.arrives + scene_.human.pull_delay;
  out.duration = pulled + gripper_time(held->agent, false);
  out.arms.push_back({held->agent, held->part->id, 0, pulled, false});
  return out;
}

// The pass waits at the pose. The simulated person pulls pull_delay after the arm arrives, when
// the pose is within their reach and the part is still in the gripper (a vacuum opening before
// the pull leaves nothing to take), unless a fault script's force entry is their pull on this
// attempt or the person is at the terminal.
void SimBackend::wait_for_pull(const exec::Operator& op, int attempt, const Outcome& out,
                               Running& run) {
  run.arms.clear();  // nothing changes hands before the pull
  run.passing = true;
  run.attempt = attempt;
  run.arm = param(op, 0);
  run.person = param(op, 1);
  run.part = param(op, 2);
  run.arrives = run.start + out.arrives;
  PartState* p = world_.part(run.part);
  if (!p || !World::holds(*p, run.arm) || person_external_ ||
      backends::pull_scripted(faults_.script, *plan_, op, attempt)) {
    return;
  }
  std::optional<double> t = pull_time(scene_.human, out.pass_at, out.arrives);
  if (!t) return;  // out of the person's reach: it is never taken
  exec::WorldEvent w;
  w.kind = exec::WorldKind::force;
  w.agent = run.arm;
  w.value = exec::kReleasePattern;
  run.pull = loop_->post_after(to_micros(*t), exec::world_event(std::move(w)));
}

bool SimBackend::waits_for_pull(int op, int attempt) const {
  auto it = running_.find(op);
  return it != running_.end() && it->second.passing && it->second.attempt == attempt &&
         now_s() >= it->second.arrives;
}

std::string SimBackend::release(const exec::Operator& op, int attempt) {
  auto it = running_.find(op.id);
  if (it == running_.end() || !it->second.passing || it->second.attempt != attempt) {
    return "the simulator is not passing with " + op.label;
  }
  Running& r = it->second;
  PartState* p = world_.part(r.part);
  if (!p || !World::holds(*p, r.arm)) {
    return r.arm + " holds nothing to pass (" + r.part +
           (p && p->lost_from == r.arm ? " fell from its gripper)" : " is not in its gripper)");
  }
  if (r.pull.valid()) loop_->cancel(r.pull);
  r.pull = {};
  r.passing = false;
  double opens = std::max(now_s(), r.arrives);
  p->holder = Holder::human;
  p->by = r.person;
  // Cancelled before the gripper opens (a release before the arm arrived), the arm keeps it.
  r.arms.push_back({r.arm, r.part, 0, opens - r.start, false});
  double end = opens + gripper_time(r.arm, false);
  r.done = loop_->post_at(to_micros(end), exec::completion(op.id, attempt, true));
  return "";
}

SimBackend::Outcome SimBackend::hold(const exec::Operator& op) {
  Outcome out;
  auto held = move_held(op, "hold", 1, out);
  if (!held) return out;
  const std::string& agent = held->agent;
  PartState* p = held->part;
  out.duration = held->move.duration;
  p->held = World::holds(*p, agent);
  out.arms.push_back({agent, p->id, 0, out.duration, true});
  return out;
}

SimBackend::Outcome SimBackend::release(const exec::Operator& op) {
  Outcome out;
  std::string agent = param(op, 0);
  SimArm* a = arm(agent);
  PartState* p = world_.part(param(op, 1));
  if (!a || !p || !World::believes_holding(*p, agent)) {
    out.reason = "not-holding";
    return out;
  }
  const Eigen::Vector3d* slot = scene_.part(p->id)->slot(p->piece, "workspace");
  if (!slot) {
    out.reason = "no-pose";
    return out;
  }
  Eigen::Vector3d down = above(*slot, scene_.grasp_height);
  Move m = a->move_to(downward(down), now_s());
  if (!m.ok) {
    out.reason = "ik-failed";
    return out;
  }
  double opened = m.duration + gripper_time(agent, false);
  out.duration =
      opened + a->move_to(downward(above(down, scene_.approach_height)), now_s() + opened).duration;
  if (World::holds(*p, agent)) world_.put_on_slot(*p, "workspace");
  out.arms.push_back({agent, p->id, 0, opened, false, true});
  return out;
}

// --- human ---------------------------------------------------------------------------------

// The person notices that the piece they work on is broken. When an arm fetched it, they press
// that arm's error button (naming its get) `notice_delay` later. Either way the broken piece
// goes into the discard bin and the part's next spare lies on its slot of the place the part
// started at, for the retried get to fetch; a piece the person had taken themselves they
// replace themselves when the spare is within their reach: the operator then goes on with the
// spare, taking a take's time and its own once more (the returned extra seconds). nullopt: the
// operator's work is lost.
std::optional<double> SimBackend::notice_broken(const std::string& part, double redo) {
  PartState* p = world_.part(part);
  if (!p || !p->broken) return 0.0;
  const PartSpec* spec = scene_.part(p->id);
  std::string arm = p->grasp_arm;
  int grasp_op = p->grasp_op;
  Holder holder = p->holder;
  std::string by = p->by;
  int marker = p->marker;
  if (!arm.empty()) press_button(arm, grasp_op, now_s() + scene_.human.notice_delay);
  bool spare = world_.discard(*p, *spec);
  std::string text = "the person puts the broken " + part + " (marker " + std::to_string(marker) +
                     ") in the discard bin; ";
  std::optional<double> extra;
  if (!spare) {
    text += "no spare of " + part + " is left";
  } else {
    text += "its spare (marker " + std::to_string(p->marker) + ") lies on the " + p->place;
    if (arm.empty() && holder == Holder::human &&
        (*spec->slot(p->piece, p->place) - scene_.human.position).norm() <= scene_.human.reach) {
      p->holder = Holder::human;
      p->by = by;
      auto take = scene_.human.times.find("take");
      extra = redo + (take != scene_.human.times.end() ? take->second : 0.0);
      text += "; the person takes it and carries on";
    }
  }
  exec::WorldEvent w;
  w.kind = exec::WorldKind::note;
  w.value = "sim: " + text;
  loop_->post(exec::world_event(std::move(w)));
  return extra;
}

SimBackend::Outcome SimBackend::human_action(const exec::Operator& op, const std::string& action) {
  Outcome out;
  auto t = scene_.human.times.find(action);
  out.duration = human_time(
      t != scene_.human.times.end() ? t->second : static_cast<double>(op.duration) * 1e-6);
  std::string human = param(op, 0);
  PartState* p = world_.part(param(op, 1));
  if (!p) return out;
  if (p->holder == Holder::discarded) {  // its last piece is in the bin
    out.reason = "no-spare";
    return out;
  }
  if (action == "take") {
    const PartSpec* spec = scene_.part(p->id);
    double d = p->holder == Holder::slot
                   ? (*spec->slot(p->piece, p->place) - scene_.human.position).norm()
                   : 1e9;
    if (d > scene_.human.reach) {
      out.reason = "out-of-reach";
      return out;
    }
    p->holder = Holder::human;
    p->by = human;
  }
  if (p->broken) {
    bool by_arm = !p->grasp_arm.empty();
    std::optional<double> extra = notice_broken(p->id, out.duration);
    if (!extra) {
      // A piece no arm fetched is the person's own to replace: without a spare in their reach
      // their operator fails (the arm's button press undoes an arm's work instead).
      if (!by_arm) out.reason = p->holder == Holder::discarded ? "no-spare" : "out-of-reach";
      return out;
    }
    out.duration += *extra;
  }
  if (action == "mount") {
    p->holder = Holder::mounted;
    p->by.clear();
  }
  if (action == "orient" && p->holder == Holder::human) {  // oriented in the hands, set down
    p->holder = Holder::bench;
    p->by.clear();
  }
  return out;
}

// --- factory -------------------------------------------------------------------------------

std::unique_ptr<exec::Backend> make_sim_backend(const std::string& faults_text, std::uint64_t seed,
                                                std::string& error) {
  auto faults = parse_sim_faults(faults_text, error);
  if (!faults) return nullptr;
  std::string scene_name = "stool";
  auto j = nlohmann::json::parse(faults_text.empty() ? "{}" : faults_text, nullptr, false, true);
  if (j.is_object() && j.contains("sim") && j["sim"].contains("scene")) {
    scene_name = j["sim"]["scene"].get<std::string>();
  }
  auto scene = load_scene(resolve_scene(scene_name), error);
  if (!scene) return nullptr;
  try {
    return std::make_unique<SimBackend>(std::move(*scene), std::move(*faults), seed);
  } catch (const std::exception& e) {
    error = std::string("sim: ") + e.what();
    return nullptr;
  }
}

}  // namespace coplan::sim
