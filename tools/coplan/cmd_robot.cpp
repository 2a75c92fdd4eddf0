// `coplan robot`: forward and inverse kinematics, description summary and motion timing for a robot
// arm described by URDF (Baxter's shipped description, or any URDF file with --base/--tip).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "runtime/kinematics/ik.hpp"
#include "runtime/kinematics/robot.hpp"
#include "runtime/kinematics/trajectory.hpp"
#include "tools/coplan/command.hpp"

namespace coplan::cli {
namespace {

namespace kin = coplan::kinematics;

constexpr std::string_view kRobotUsage =
    "coplan robot fk|ik|info|move [OPTIONS]\n"
    "  fk   --joints J1,..,Jn [--link NAME]              pose of the tool (or a link) in the base "
    "frame\n"
    "  ik   --pose x,y,z,qx,qy,qz,qw [--seed-joints J1,..,Jn] [--timeout-ms N] [--seed N]\n"
    "  info                                             joints, limits and reach of the arm\n"
    "  move --from J1,..,Jn --to J1,..,Jn [--speed-ratio R] [--acceleration A] [--samples N]\n"
    "common options:\n"
    "  --robot baxter|FILE.urdf   shipped description or a URDF file (default baxter)\n"
    "  --arm left|right           Baxter arm (base `base`, tip `<arm>_hand` + tool offset)\n"
    "  --base LINK --tip LINK     chain of any URDF (tool offset 0 unless given)\n"
    "  --tool-offset M            tool point along the tip z axis, metres (Baxter default 0.1577)\n"
    "  --format text|json";

// Exit-code-carrying error: kExitErrors for bad robot descriptions and failed solves, kExitUsage
// for bad command lines (including malformed or out-of-range numbers) and I/O.
struct RobotError {
  int code;
  std::string message;
  bool show_usage = true;
};

[[noreturn]] void input_error(const std::string& message) {
  throw RobotError{kExitErrors, message, false};
}
[[noreturn]] void usage_failure(const std::string& message) {
  throw RobotError{kExitUsage, message};
}
// A number on the command line that is malformed, of the wrong count or out of range.
[[noreturn]] void value_error(const std::string& message) {
  throw RobotError{kExitUsage, message, false};
}

using Options = std::map<std::string, std::string>;

Options parse_options(Args args, const std::vector<std::string>& allowed) {
  Options options;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) usage_failure("unexpected argument '" + a + "'");
    std::string name = a.substr(2), value;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      usage_failure("option --" + name + " needs a value");
    }
    bool known = false;
    for (const std::string& k : allowed) known = known || k == name;
    if (!known) usage_failure("unknown option --" + name);
    if (options.count(name)) usage_failure("option --" + name + " given twice");
    options[name] = value;
  }
  return options;
}

std::optional<std::string> get(const Options& options, const std::string& name) {
  const auto it = options.find(name);
  if (it == options.end()) return std::nullopt;
  return it->second;
}

std::string require(const Options& options, const std::string& name) {
  auto v = get(options, name);
  if (!v) usage_failure("missing option --" + name);
  return *v;
}

double parse_number(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size())
    value_error(what + ": '" + text + "' is not a number");
  if (errno == ERANGE || !std::isfinite(v))
    value_error(what + ": '" + text + "' is not a finite number in the range of a double");
  return v;
}

std::vector<double> parse_list(const std::string& text, const std::string& what) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    values.push_back(parse_number(item, what));
  }
  if (!text.empty() && text.back() == ',') value_error(what + ": trailing comma");
  return values;
}

std::vector<double> parse_joints(const std::string& text, const std::string& what, int dof) {
  std::vector<double> q = parse_list(text, what);
  if (static_cast<int>(q.size()) != dof) {
    value_error(what + ": expected " + std::to_string(dof) + " joint values, got " +
                std::to_string(q.size()));
  }
  return q;
}

// The arm being worked on.
struct Arm {
  std::string robot;
  std::string side;  // empty unless --arm
  kin::UrdfModel model;
  kin::Chain chain;
  double tool_offset = 0;
};

std::string root_link(const kin::UrdfModel& model) {
  for (const std::string& link : model.links) {
    if (!model.parent_joint(link)) return link;
  }
  return model.links.front();
}

kin::UrdfModel load_model(const std::string& robot) {
  std::filesystem::path path;
  try {
    path = kin::resolve_robot_description(robot);
  } catch (const kin::UrdfError& e) {
    usage_failure(e.what());
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) usage_failure("cannot read " + path.string());
  try {
    return kin::load_urdf(path);
  } catch (const kin::UrdfError& e) {
    if (e.line() == 0) usage_failure(e.what());
    input_error(e.what());
  }
}

Arm load_arm(const Options& options) {
  Arm arm;
  arm.robot = get(options, "robot").value_or("baxter");
  arm.model = load_model(arm.robot);
  const auto side = get(options, "arm");
  const auto tip = get(options, "tip");
  if (side && tip) usage_failure("give either --arm or --tip, not both");
  if (!side && !tip) usage_failure("missing option --arm (Baxter) or --tip (any URDF)");
  const auto offset = get(options, "tool-offset");
  try {
    if (side) {
      const auto parsed = kin::parse_side(*side);
      if (!parsed) usage_failure("--arm must be left or right, got '" + *side + "'");
      if (get(options, "base")) usage_failure("--base goes with --tip, not --arm");
      arm.side = *side;
      arm.tool_offset =
          offset ? parse_number(*offset, "--tool-offset") : kin::kBaxterElectricGripperOffset;
      arm.chain = kin::baxter_arm(arm.model, *parsed, arm.tool_offset);
    } else {
      const std::string base = get(options, "base").value_or(root_link(arm.model));
      arm.tool_offset = offset ? parse_number(*offset, "--tool-offset") : 0.0;
      arm.chain = kin::with_tool_offset(kin::Chain::extract(arm.model, base, *tip), arm.tool_offset,
                                        *tip + "_tool");
    }
  } catch (const kin::KinematicsError& e) {
    input_error(e.what());
  }
  return arm;
}

bool json_format(const Options& options) {
  const std::string f = get(options, "format").value_or("text");
  if (f != "text" && f != "json") usage_failure("--format must be text or json, got '" + f + "'");
  return f == "json";
}

std::string num(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// A number for messages: enough digits to recognise the value as it was typed.
std::string brief(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

std::string fixed(double v, int digits = 6) {
  char text[40];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      out += esc;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string json_numbers(const double* v, size_t n) {
  std::string out = "[";
  for (size_t i = 0; i < n; ++i) out += (i ? ", " : "") + num(v[i]);
  return out + "]";
}

std::string json_names(const kin::Chain& chain) {
  std::string out = "[";
  for (int i = 0; i < chain.dof(); ++i) {
    out += (i ? ", " : "") + json_string(chain.joints()[i].name);
  }
  return out + "]";
}

std::string text_numbers(const double* v, size_t n, int digits = 6) {
  std::string out;
  for (size_t i = 0; i < n; ++i) out += (i ? " " : "") + fixed(v[i], digits);
  return out;
}

// Joint values within this of a limit (rad or m) are taken as at the limit, so that the limits
// as `coplan robot info` prints them (6 significant digits) can be typed back.
constexpr double kJointLimitTolerance = 1e-5;

// Joint values outside the chain's position limits are refused: the arm cannot be there. Values
// within kJointLimitTolerance outside are moved onto the limit.
void check_limits(const kin::Chain& chain, std::vector<double>& q, const std::string& what) {
  for (int i = 0; i < chain.dof() && i < static_cast<int>(q.size()); ++i) {
    const kin::ChainJoint& j = chain.joints()[i];
    if (q[i] < j.lower && q[i] >= j.lower - kJointLimitTolerance) q[i] = j.lower;
    if (q[i] > j.upper && q[i] <= j.upper + kJointLimitTolerance) q[i] = j.upper;
    if (q[i] < j.lower || q[i] > j.upper) {
      value_error(what + ": " + j.name + " = " + brief(q[i]) + " is outside its limits [" +
                  brief(j.lower) + ", " + brief(j.upper) + "] (value " + std::to_string(i + 1) +
                  " of " + std::to_string(chain.dof()) + "; `coplan robot info` lists the limits)");
    }
  }
}

// A seed outside the limits is clamped into them by the solver; say so.
void warn_clamped_seed(const kin::Chain& chain, const std::vector<double>& q) {
  for (int i = 0; i < chain.dof() && i < static_cast<int>(q.size()); ++i) {
    const kin::ChainJoint& j = chain.joints()[i];
    if (q[i] < j.lower || q[i] > j.upper) {
      std::cerr << "coplan robot ik: warning: --seed-joints: " << j.name << " = " << brief(q[i])
                << " is outside its limits [" << brief(j.lower) << ", " << brief(j.upper)
                << "]; the search starts from " << brief(std::clamp(q[i], j.lower, j.upper))
                << "\n";
    }
  }
}

std::string arm_json_fields(const Arm& arm) {
  std::string out = "\"robot\": " + json_string(arm.robot);
  if (!arm.side.empty()) out += ", \"arm\": " + json_string(arm.side);
  out += ", \"base\": " + json_string(arm.chain.base());
  return out;
}

// The chain to a named link: its joints must be the first joints of the arm.
kin::Chain chain_to_link(const Arm& arm, const std::string& link) {
  kin::Chain sub;
  try {
    sub = kin::Chain::extract(arm.model, arm.chain.base(), link);
  } catch (const kin::KinematicsError& e) {
    input_error(std::string("--link: ") + e.what());
  }
  bool prefix = sub.dof() <= arm.chain.dof();
  for (int i = 0; prefix && i < sub.dof(); ++i) {
    prefix = sub.joints()[i].name == arm.chain.joints()[i].name;
  }
  if (!prefix) {
    input_error("--link: link '" + link + "' does not hang off the chain " + arm.chain.base() +
                " -> " + arm.chain.tip());
  }
  return sub;
}

void print_pose(const Arm& arm, const std::string& link, const kin::Pose& pose, bool json) {
  const Eigen::Vector4d q = pose.quaternion_xyzw();
  if (json) {
    std::cout << "{" << arm_json_fields(arm) << ", \"link\": " << json_string(link)
              << ", \"tool_offset\": " << num(link == arm.chain.tip() ? arm.tool_offset : 0.0)
              << ", \"position\": " << json_numbers(pose.position.data(), 3)
              << ", \"quaternion\": " << json_numbers(q.data(), 4) << "}\n";
    return;
  }
  std::cout << "link: " << link << " (in frame " << arm.chain.base() << ")\n"
            << "position (m): " << text_numbers(pose.position.data(), 3, 9) << "\n"
            << "quaternion (x y z w): " << text_numbers(q.data(), 4, 9) << "\n";
}

int run_fk(Args args) {
  const Options o = parse_options(
      args, {"robot", "arm", "base", "tip", "tool-offset", "format", "joints", "link"});
  const bool json = json_format(o);
  const Arm arm = load_arm(o);
  std::vector<double> q = parse_joints(require(o, "joints"), "--joints", arm.chain.dof());
  check_limits(arm.chain, q, "--joints");
  const auto link = get(o, "link");
  if (!link || *link == arm.chain.tip()) {
    print_pose(arm, arm.chain.tip(), arm.chain.forward(q), json);
  } else {
    const kin::Chain sub = chain_to_link(arm, *link);
    print_pose(arm, *link, sub.forward(q.data()), json);
  }
  return kExitOk;
}

kin::Pose parse_target(const std::string& text) {
  const std::vector<double> v = parse_list(text, "--pose");
  if (v.size() != 7) {
    value_error("--pose: expected x,y,z,qx,qy,qz,qw (7 values), got " + std::to_string(v.size()));
  }
  const Eigen::Vector4d quat(v[3], v[4], v[5], v[6]);
  if (std::string problem = kin::unit_quaternion_problem(quat); !problem.empty())
    value_error("--pose: " + problem);
  return kin::Pose::from_position_quaternion({v[0], v[1], v[2]}, quat);
}

void print_ik(const Arm& arm, const kin::IkResult& r, bool json) {
  if (json) {
    std::cout << "{" << arm_json_fields(arm) << ", \"tip\": " << json_string(arm.chain.tip())
              << ", \"status\": " << json_string(kin::ik_status_name(r.status))
              << ", \"joint_names\": " << json_names(arm.chain)
              << ", \"joints\": " << json_numbers(r.joints.data(), r.joints.size())
              << ", \"position_error\": " << num(r.position_error)
              << ", \"orientation_error\": " << num(r.orientation_error)
              << ", \"iterations\": " << r.iterations << ", \"restarts\": " << r.restarts
              << ", \"elapsed_ms\": " << num(r.elapsed_ms)
              << ", \"message\": " << json_string(r.message) << "}\n";
    return;
  }
  if (!r.solved()) {
    std::cout << "no solution: " << r.message << "\n";
    return;
  }
  std::cout << "solved in " << fixed(r.elapsed_ms, 3) << " ms (" << r.iterations << " iterations, "
            << r.restarts << " restarts)\n";
  for (int i = 0; i < arm.chain.dof(); ++i) {
    std::cout << "  " << arm.chain.joints()[i].name << " " << fixed(r.joints[i], 9) << "\n";
  }
  std::cout << "joints: " << text_numbers(r.joints.data(), r.joints.size(), 9) << "\n"
            << "error: position " << r.position_error << " m, orientation " << r.orientation_error
            << " rad\n";
}

int run_ik(Args args) {
  const Options o = parse_options(args, {"robot", "arm", "base", "tip", "tool-offset", "format",
                                         "pose", "seed-joints", "timeout-ms", "seed"});
  const bool json = json_format(o);
  const Arm arm = load_arm(o);
  const kin::Pose target = parse_target(require(o, "pose"));
  kin::IkOptions options;
  if (auto t = get(o, "timeout-ms")) {
    options.timeout_ms = parse_number(*t, "--timeout-ms");
    if (options.timeout_ms <= 0) value_error("--timeout-ms must be positive");
  }
  if (auto s = get(o, "seed")) {
    const double seed = parse_number(*s, "--seed");
    if (seed < 0 || seed != std::floor(seed) || seed > 9007199254740992.0)
      value_error("--seed must be an integer from 0 to 2^53");
    options.seed = static_cast<std::uint64_t>(seed);
  }
  std::vector<double> seed_joints;
  if (auto s = get(o, "seed-joints")) {
    seed_joints = parse_joints(*s, "--seed-joints", arm.chain.dof());
    warn_clamped_seed(arm.chain, seed_joints);
  }
  const kin::IkSolver solver(arm.chain, options);
  const kin::IkResult r = solver.solve(target, seed_joints);
  print_ik(arm, r, json);
  return r.solved() ? kExitOk : kExitErrors;
}

int run_info(Args args) {
  const Options o = parse_options(args, {"robot", "arm", "base", "tip", "tool-offset", "format"});
  const bool json = json_format(o);
  const Arm arm = load_arm(o);
  const double reach = kin::IkSolver(arm.chain).reach();
  if (json) {
    std::cout << "{" << arm_json_fields(arm) << ", \"tip\": " << json_string(arm.chain.tip())
              << ", \"tool_offset\": " << num(arm.tool_offset) << ", \"reach\": " << num(reach)
              << ", \"joints\": [";
    for (int i = 0; i < arm.chain.dof(); ++i) {
      const kin::ChainJoint& j = arm.chain.joints()[i];
      std::cout << (i ? ", " : "") << "{\"name\": " << json_string(j.name)
                << ", \"type\": " << json_string(kin::joint_type_name(j.type))
                << ", \"lower\": " << (std::isfinite(j.lower) ? num(j.lower) : "null")
                << ", \"upper\": " << (std::isfinite(j.upper) ? num(j.upper) : "null")
                << ", \"velocity\": " << num(j.velocity) << "}";
    }
    std::cout << "]}\n";
    return kExitOk;
  }
  std::cout << "chain " << arm.chain.base() << " -> " << arm.chain.tip() << " (" << arm.chain.dof()
            << " joints, tool offset " << arm.tool_offset << " m, reach " << fixed(reach, 4)
            << " m)\n";
  for (const kin::ChainJoint& j : arm.chain.joints()) {
    std::cout << "  " << j.name << " " << kin::joint_type_name(j.type) << " [" << j.lower << ", "
              << j.upper << "] velocity " << j.velocity << "\n";
  }
  return kExitOk;
}

int run_move(Args args) {
  const Options o = parse_options(args, {"robot", "arm", "base", "tip", "tool-offset", "format",
                                         "from", "to", "speed-ratio", "acceleration", "samples"});
  const bool json = json_format(o);
  const Arm arm = load_arm(o);
  std::vector<double> from = parse_joints(require(o, "from"), "--from", arm.chain.dof());
  std::vector<double> to = parse_joints(require(o, "to"), "--to", arm.chain.dof());
  check_limits(arm.chain, from, "--from");
  check_limits(arm.chain, to, "--to");
  kin::MotionLimits limits = kin::MotionLimits::from_chain(arm.chain);
  if (auto r = get(o, "speed-ratio")) {
    limits.speed_ratio = parse_number(*r, "--speed-ratio");
    if (!(limits.speed_ratio > 0 && limits.speed_ratio <= 1))
      value_error("--speed-ratio must be in (0, 1], got " + *r);
  }
  if (auto a = get(o, "acceleration")) {
    limits.default_acceleration = parse_number(*a, "--acceleration");
    if (!(limits.default_acceleration > 0))
      value_error("--acceleration must be positive (rad/s^2), got " + *a);
  }
  int samples = 0;
  if (auto s = get(o, "samples")) {
    const double n = parse_number(*s, "--samples");
    if (n < 0 || n > 100000 || n != std::floor(n)) value_error("--samples must be 0..100000");
    samples = static_cast<int>(n);
  }
  kin::JointTrajectory t;
  try {
    t = kin::JointTrajectory::plan(from, to, limits);
  } catch (const kin::KinematicsError& e) {
    input_error(e.what());
  }
  std::vector<std::pair<double, std::vector<double>>> points;
  for (int k = 0; k < samples; ++k) {
    const double time = samples == 1 ? t.duration() : t.duration() * k / (samples - 1);
    points.emplace_back(time, t.position(time));
  }
  if (json) {
    std::cout << "{" << arm_json_fields(arm) << ", \"duration\": " << num(t.duration())
              << ", \"speed_ratio\": " << num(limits.speed_ratio)
              << ", \"profile\": " << json_string(t.has_cruise() ? "trapezoidal" : "triangular")
              << ", \"samples\": [";
    for (size_t k = 0; k < points.size(); ++k) {
      std::cout << (k ? ", " : "") << "{\"t\": " << num(points[k].first) << ", \"joints\": "
                << json_numbers(points[k].second.data(), points[k].second.size()) << "}";
    }
    std::cout << "]}\n";
    return kExitOk;
  }
  std::cout << "duration " << fixed(t.duration(), 4) << " s ("
            << (t.has_cruise() ? "trapezoidal" : "triangular") << " profile, speed ratio "
            << limits.speed_ratio << ")\n";
  for (const auto& [time, q] : points) {
    std::cout << fixed(time, 4) << "  " << text_numbers(q.data(), q.size()) << "\n";
  }
  return kExitOk;
}

const Command& robot_command();

int run_robot(Args args) {
  if (args.empty()) return usage_error(robot_command(), "missing subcommand (fk, ik, info, move)");
  const std::string& sub = args[0];
  const Args rest(args.data() + 1, args.size() - 1);
  try {
    if (sub == "fk") return run_fk(rest);
    if (sub == "ik") return run_ik(rest);
    if (sub == "info") return run_info(rest);
    if (sub == "move") return run_move(rest);
    return usage_error(robot_command(), "unknown subcommand '" + sub + "'");
  } catch (const RobotError& e) {
    if (e.code == kExitUsage && e.show_usage) return usage_error(robot_command(), e.message);
    std::cerr << "coplan robot " << sub << ": " << e.message << "\n";
    return e.code;
  }
}

const Command& robot_command() {
  static const Command command{"robot", "kinematics of a robot arm: fk, ik, info, move",
                               kRobotUsage, run_robot};
  return command;
}

}  // namespace
}  // namespace coplan::cli

COPLAN_COMMAND("robot", "kinematics of a robot arm: fk, ik, info, move", coplan::cli::kRobotUsage,
               coplan::cli::run_robot);
