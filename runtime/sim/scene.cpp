#include "runtime/sim/scene.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "runtime/executor/file_io.hpp"

#include "runtime/kinematics/robot.hpp"
#include "runtime/sim/human.hpp"
#include "runtime/sim/input_error.hpp"

namespace coplan::sim {

using nlohmann::json;

namespace {

using backends::check_keys;
using backends::element;
using backends::member;

const json& need(const json& j, const char* key, const std::string& at) {
  if (!j.is_object() || !j.contains(key)) {
    throw InputError(at, std::string("missing '") + key + "'");
  }
  return j[key];
}

double number(const json& j, const char* key, const std::string& at, double fallback) {
  return backends::finite_number(j, key, at, fallback);
}

double non_negative(const json& j, const char* key, const std::string& at, double fallback) {
  return backends::non_negative(j, key, at, fallback);
}

std::string text(const json& j, const char* key, const std::string& at) {
  return backends::string_value(j, key, at);
}

Eigen::Vector3d vec3(const json& j, const std::string& at) {
  if (!j.is_array() || j.size() != 3) throw InputError(at, "expected [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number() || !std::isfinite(j[i].get<double>())) {
      throw InputError(at, "expected [x, y, z]");
    }
    v[i] = j[i].get<double>();
  }
  return v;
}

Pose read_pose(const json& j, const std::string& at) {
  check_keys(j, at, {"comment", "xyz", "rpy"});
  Eigen::Vector3d xyz = vec3(need(j, "xyz", at), member(at, "xyz"));
  Eigen::Vector3d rpy =
      j.contains("rpy") ? vec3(j["rpy"], member(at, "rpy")) : Eigen::Vector3d(M_PI, 0, 0);
  return Pose::from_xyz_rpy(xyz, rpy);
}

GripperSpec read_gripper(const json& j, const std::string& at) {
  check_keys(j, at, {"comment", "type", "close_time", "open_time", "miss_probability"});
  GripperSpec g;
  std::string type = text(j, "type", at);
  if (type != "electric" && type != "vacuum") {
    throw InputError(member(at, "type"),
                     "expected \"electric\" or \"vacuum\", got \"" + type + "\"");
  }
  g.type = type == "vacuum" ? GripperType::vacuum : GripperType::electric;
  g.close_time = non_negative(j, "close_time", at, g.close_time);
  g.open_time = non_negative(j, "open_time", at, g.open_time);
  g.miss_probability = non_negative(j, "miss_probability", at, 0);
  if (g.miss_probability > 1) throw InputError(member(at, "miss_probability"), "expected 0..1");
  return g;
}

ArmSpec read_arm(const json& j, const std::string& at) {
  check_keys(j, at, {"comment", "agent", "side", "gripper", "home"});
  ArmSpec a;
  a.agent = text(j, "agent", at);
  a.side = text(j, "side", at);
  if (!kinematics::parse_side(a.side)) {
    throw InputError(member(at, "side"), "expected \"left\" or \"right\", got \"" + a.side + "\"");
  }
  a.gripper = read_gripper(need(j, "gripper", at), member(at, "gripper"));
  if (j.contains("home")) {
    if (!j["home"].is_array() || j["home"].size() != 7) {
      throw InputError(member(at, "home"), "expected 7 joint positions");
    }
    for (std::size_t i = 0; i < 7; ++i) {
      const json& q = j["home"][i];
      if (!q.is_number() || !std::isfinite(q.get<double>())) {
        throw InputError(element(member(at, "home"), i), "expected a joint position (radians)");
      }
      a.home.push_back(q.get<double>());
    }
  }
  return a;
}

int read_marker(const json& j, const std::string& at) {
  const json& marker = need(j, "marker", at);
  if (!marker.is_number_integer()) throw InputError(member(at, "marker"), "expected an integer");
  return backends::whole_number(j, "marker", at, 0, 0);
}

std::map<std::string, Eigen::Vector3d> read_slots(const json& slots, const std::string& at,
                                                  bool may_be_empty) {
  if (!slots.is_object() || (slots.empty() && !may_be_empty)) {
    throw InputError(at, "expected an object");
  }
  std::map<std::string, Eigen::Vector3d> out;
  for (auto& [place, v] : slots.items()) out[place] = vec3(v, member(at, place));
  return out;
}

PartSpec read_part(const json& j, const std::string& at) {
  check_keys(j, at, {"comment", "id", "marker", "slots", "spares"});
  PartSpec p;
  p.id = text(j, "id", at);
  p.marker = read_marker(j, at);
  p.slots = read_slots(need(j, "slots", at), member(at, "slots"), false);
  if (j.contains("spares")) {
    std::string list = member(at, "spares");
    if (!j["spares"].is_array()) throw InputError(list, "expected a list of {marker, slots}");
    for (std::size_t i = 0; i < j["spares"].size(); ++i) {
      const json& e = j["spares"][i];
      std::string here = element(list, i);
      check_keys(e, here, {"comment", "marker", "slots"});
      SpareSpec s;
      s.marker = read_marker(e, here);
      if (e.contains("slots")) s.slots = read_slots(e["slots"], member(here, "slots"), true);
      for (const auto& [place, pos] : s.slots) {
        if (!p.slots.count(place)) {
          throw InputError(
              member(member(here, "slots"), place),
              "the part has no slot '" + place + "'; a spare lies at a place of its part");
        }
      }
      p.spares.push_back(std::move(s));
    }
  }
  return p;
}

HumanSpec read_human(const json& j, const std::string& at) {
  check_keys(j, at,
             {"comment", "agent", "position", "reach", "times", "pull_delay", "notice_delay",
              "time_noise", "model"});
  HumanSpec h;
  if (j.contains("agent")) h.agent = text(j, "agent", at);
  if (j.contains("position")) h.position = vec3(j["position"], member(at, "position"));
  h.reach = non_negative(j, "reach", at, h.reach);
  h.pull_delay = non_negative(j, "pull_delay", at, h.pull_delay);
  h.notice_delay = non_negative(j, "notice_delay", at, h.notice_delay);
  h.time_noise = non_negative(j, "time_noise", at, h.time_noise);
  if (h.time_noise >= 1) {
    throw InputError(member(at, "time_noise"), "expected a fraction below 1");
  }
  if (j.contains("model")) h.model = text(j, "model", at);
  if (j.contains("times")) {
    std::string times = member(at, "times");
    check_keys(j["times"], times, {"take", "orient", "mount"});
    for (auto& [name, v] : j["times"].items()) {
      (void)v;
      h.times[name] = non_negative(j["times"], name.c_str(), times, 0);
    }
  }
  return h;
}

template <typename T, typename Read>
std::vector<T> read_list(const json& j, const char* key, Read read) {
  const json& a = need(j, key, "");
  if (!a.is_array() || a.empty()) throw InputError(key, "expected a non-empty list");
  std::vector<T> out;
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back(read(a[i], element(key, i)));
  return out;
}

void check_unique(const Scene& s) {
  std::set<std::string> ids, agents;
  std::set<int> markers;
  for (std::size_t i = 0; i < s.parts.size(); ++i) {
    std::string at = element("parts", i);
    if (!ids.insert(s.parts[i].id).second) throw InputError(at + ".id", "duplicate part id");
    if (!markers.insert(s.parts[i].marker).second)
      throw InputError(at + ".marker", "duplicate marker");
    for (std::size_t k = 0; k < s.parts[i].spares.size(); ++k) {
      if (!markers.insert(s.parts[i].spares[k].marker).second) {
        throw InputError(element(at + ".spares", k) + ".marker",
                         "duplicate marker (every piece has a marker of its own)");
      }
    }
  }
  for (std::size_t i = 0; i < s.arms.size(); ++i) {
    if (!agents.insert(s.arms[i].agent).second) {
      throw InputError(element("arms", i) + ".agent", "duplicate arm agent");
    }
  }
}

Scene read_scene(const json& j) {
  check_keys(j, "",
             {"comment", "robot", "speed_ratio", "approach_height", "grasp_height",
              "variant_offset", "arms", "parts", "poses", "human", "perception", "bin"});
  Scene s;
  if (j.contains("robot")) s.robot = text(j, "robot", "");
  s.speed_ratio = number(j, "speed_ratio", "", s.speed_ratio);
  if (s.speed_ratio <= 0 || s.speed_ratio > 1) throw InputError("speed_ratio", "expected (0, 1]");
  s.approach_height = non_negative(j, "approach_height", "", s.approach_height);
  s.grasp_height = non_negative(j, "grasp_height", "", s.grasp_height);
  s.variant_offset = non_negative(j, "variant_offset", "", s.variant_offset);
  s.arms = read_list<ArmSpec>(j, "arms", read_arm);
  s.parts = read_list<PartSpec>(j, "parts", read_part);
  if (j.contains("poses")) {
    if (!j["poses"].is_object()) throw InputError("poses", "expected {name: pose}");
    for (auto& [name, v] : j["poses"].items()) s.poses[name] = read_pose(v, member("poses", name));
  }
  if (j.contains("human")) s.human = read_human(j["human"], "human");
  if (j.contains("perception")) {
    const json& p = j["perception"];
    check_keys(p, "perception", {"comment", "position_noise", "detect_time"});
    s.perception.position_noise = non_negative(p, "position_noise", "perception", 0.002);
    s.perception.detect_time = non_negative(p, "detect_time", "perception", 0.2);
  }
  if (j.contains("bin")) s.bin = vec3(j["bin"], "bin");
  check_unique(s);
  return s;
}

}  // namespace

const ArmSpec* Scene::arm(std::string_view agent) const {
  for (const ArmSpec& a : arms) {
    if (a.agent == agent) return &a;
  }
  return nullptr;
}

const PartSpec* Scene::part(std::string_view id) const {
  for (const PartSpec& p : parts) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

int PartSpec::marker_of(int piece) const {
  if (piece <= 0 || piece > static_cast<int>(spares.size())) return marker;
  return spares[static_cast<std::size_t>(piece - 1)].marker;
}

const Eigen::Vector3d* PartSpec::slot(int piece, std::string_view place) const {
  std::string name(place);
  if (piece > 0 && piece <= static_cast<int>(spares.size())) {
    const auto& own = spares[static_cast<std::size_t>(piece - 1)].slots;
    if (auto it = own.find(name); it != own.end()) return &it->second;
  }
  auto it = slots.find(name);
  return it == slots.end() ? nullptr : &it->second;
}

const Pose* Scene::pose(std::string_view name) const {
  auto it = poses.find(std::string(name));
  return it == poses.end() ? nullptr : &it->second;
}

std::optional<Scene> parse_scene(std::string_view text, std::string& error,
                                 const std::string& file) {
  std::optional<Scene> out;
  if (!backends::read_json_input(
          text, file, "scene", [&](const backends::JsonInput& in) { out = read_scene(in.root()); },
          error)) {
    return std::nullopt;
  }
  return out;
}

std::optional<Scene> load_scene(const std::string& path, std::string& error) {
  auto text = exec::read_text_file(path, error);
  if (!text) return std::nullopt;
  auto scene = parse_scene(*text, error, path);
  if (!scene) return scene;
  // A relative model path is relative to the scene file; the file is checked input too.
  std::filesystem::path model(scene->human.model);
  if (!model.empty() && model.is_relative()) {
    scene->human.model = (std::filesystem::path(path).parent_path() / model).string();
  }
  if (!scene->human.model.empty() && !check_model_file(scene->human.model, error)) {
    error = path + ": human.model: " + error;
    return std::nullopt;
  }
  return scene;
}

std::string resolve_scene(const std::string& name) {
  bool is_path = name.find('/') != std::string::npos || name.ends_with(".json");
  if (is_path) return name;
  auto stdlib = kinematics::find_stdlib();
  if (!stdlib) return name;
  return (*stdlib / "scenes" / (name + ".json")).string();
}

Pose downward(const Eigen::Vector3d& position) {
  return Pose::from_xyz_rpy(position, Eigen::Vector3d(M_PI, 0, 0));
}

}  // namespace coplan::sim
