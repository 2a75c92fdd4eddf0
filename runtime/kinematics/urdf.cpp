#include "runtime/kinematics/urdf.hpp"

#include "compiler/support/file_reader.hpp"

#include <tinyxml2.h>

#include <cctype>
#include <charconv>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_map>

namespace coplan::kinematics {

UrdfError::UrdfError(const std::string& source, int line, const std::string& message)
    : std::runtime_error(source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                         message),
      line_(line) {}

std::string_view joint_type_name(JointType type) {
  switch (type) {
    case JointType::Fixed:
      return "fixed";
    case JointType::Revolute:
      return "revolute";
    case JointType::Continuous:
      return "continuous";
    case JointType::Prismatic:
      return "prismatic";
    case JointType::Floating:
      return "floating";
    case JointType::Planar:
      return "planar";
  }
  return "?";
}

bool UrdfModel::has_link(std::string_view link) const {
  for (const std::string& l : links) {
    if (l == link) return true;
  }
  return false;
}

const UrdfJoint* UrdfModel::parent_joint(std::string_view link) const {
  for (const UrdfJoint& j : joints) {
    if (j.child == link) return &j;
  }
  return nullptr;
}

const UrdfJoint* UrdfModel::joint(std::string_view name) const {
  for (const UrdfJoint& j : joints) {
    if (j.name == name) return &j;
  }
  return nullptr;
}

namespace {

class UrdfReader {
 public:
  explicit UrdfReader(std::string source) : source_(std::move(source)) {}

  UrdfModel read(std::string_view xml);

 private:
  [[noreturn]] void fail(const tinyxml2::XMLElement* at, const std::string& message) const {
    throw UrdfError(source_, at ? at->GetLineNum() : 0, message);
  }
  std::string required(const tinyxml2::XMLElement* e, const char* attr) const;
  double number(const tinyxml2::XMLElement* e, const char* attr, double fallback) const;
  Eigen::Vector3d vector3(const tinyxml2::XMLElement* e, const char* attr) const;
  UrdfJoint read_joint(const tinyxml2::XMLElement* e) const;
  void read_limits(const tinyxml2::XMLElement* e, UrdfJoint& joint) const;
  void check_tree(const UrdfModel& model, const tinyxml2::XMLElement* root) const;

  std::string source_;
};

bool parse_double(std::string_view text, double& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

std::string UrdfReader::required(const tinyxml2::XMLElement* e, const char* attr) const {
  const char* value = e->Attribute(attr);
  if (!value) fail(e, std::string("<") + e->Name() + "> needs attribute '" + attr + "'");
  return value;
}

double UrdfReader::number(const tinyxml2::XMLElement* e, const char* attr, double fallback) const {
  const char* value = e->Attribute(attr);
  if (!value) return fallback;
  std::string_view text(value);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front())))
    text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
    text.remove_suffix(1);
  double out = 0;
  if (!parse_double(text, out)) {
    fail(e, std::string("attribute '") + attr + "' is not a number: '" + value + "'");
  }
  return out;
}

Eigen::Vector3d UrdfReader::vector3(const tinyxml2::XMLElement* e, const char* attr) const {
  const char* value = e->Attribute(attr);
  if (!value) return Eigen::Vector3d::Zero();
  std::istringstream in(value);
  std::string word;
  Eigen::Vector3d v;
  int count = 0;
  while (in >> word) {
    double x = 0;
    if (count >= 3 || !parse_double(word, x)) {
      fail(e, std::string("attribute '") + attr + "' must be three numbers, got '" + value + "'");
    }
    v[count++] = x;
  }
  if (count != 3) {
    fail(e, std::string("attribute '") + attr + "' must be three numbers, got '" + value + "'");
  }
  return v;
}

JointType joint_type_from(std::string_view name, bool& ok) {
  ok = true;
  if (name == "fixed") return JointType::Fixed;
  if (name == "revolute") return JointType::Revolute;
  if (name == "continuous") return JointType::Continuous;
  if (name == "prismatic") return JointType::Prismatic;
  if (name == "floating") return JointType::Floating;
  if (name == "planar") return JointType::Planar;
  ok = false;
  return JointType::Fixed;
}

void UrdfReader::read_limits(const tinyxml2::XMLElement* e, UrdfJoint& joint) const {
  const tinyxml2::XMLElement* limit = e->FirstChildElement("limit");
  const bool needs_limits = joint.type == JointType::Revolute || joint.type == JointType::Prismatic;
  if (!limit) {
    if (needs_limits) fail(e, "joint '" + joint.name + "' needs a <limit> element");
    return;
  }
  joint.velocity = number(limit, "velocity", 0);
  if (!needs_limits) return;
  joint.has_limits = true;
  joint.lower = number(limit, "lower", 0);
  joint.upper = number(limit, "upper", 0);
  if (joint.lower > joint.upper) {
    fail(limit, "joint '" + joint.name + "' has lower limit above upper limit");
  }
}

UrdfJoint UrdfReader::read_joint(const tinyxml2::XMLElement* e) const {
  UrdfJoint joint;
  joint.line = e->GetLineNum();
  joint.name = required(e, "name");
  const std::string type = required(e, "type");
  bool ok = false;
  joint.type = joint_type_from(type, ok);
  if (!ok) fail(e, "joint '" + joint.name + "' has unknown type '" + type + "'");
  const tinyxml2::XMLElement* parent = e->FirstChildElement("parent");
  const tinyxml2::XMLElement* child = e->FirstChildElement("child");
  if (!parent || !child) fail(e, "joint '" + joint.name + "' needs <parent> and <child>");
  joint.parent = required(parent, "link");
  joint.child = required(child, "link");
  if (const tinyxml2::XMLElement* origin = e->FirstChildElement("origin")) {
    joint.origin = Pose::from_xyz_rpy(vector3(origin, "xyz"), vector3(origin, "rpy"));
  }
  if (const tinyxml2::XMLElement* axis = e->FirstChildElement("axis")) {
    if (axis->Attribute("xyz")) joint.axis = vector3(axis, "xyz");
    if (joint.axis.norm() < 1e-12) fail(axis, "joint '" + joint.name + "' has a zero axis");
    joint.axis.normalize();
  }
  read_limits(e, joint);
  return joint;
}

void UrdfReader::check_tree(const UrdfModel& model, const tinyxml2::XMLElement* root) const {
  std::set<std::string> children;
  for (const UrdfJoint& j : model.joints) {
    for (const std::string* link : {&j.parent, &j.child}) {
      if (!model.has_link(*link)) {
        throw UrdfError(source_, j.line,
                        "joint '" + j.name + "' refers to unknown link '" + *link + "'");
      }
    }
    if (!children.insert(j.child).second) {
      throw UrdfError(source_, j.line, "link '" + j.child + "' has more than one parent joint");
    }
  }
  int roots = 0;
  for (const std::string& l : model.links) roots += children.count(l) ? 0 : 1;
  if (roots != 1)
    fail(root, "the links must form one tree (found " + std::to_string(roots) + " roots)");
}

UrdfModel UrdfReader::read(std::string_view xml) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    const char* detail = doc.ErrorStr();
    throw UrdfError(source_, doc.ErrorLineNum(),
                    std::string("malformed XML: ") + (detail ? detail : "parse error"));
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "robot") {
    fail(root, "the root element must be <robot>");
  }
  UrdfModel model;
  model.source = source_;
  model.name = root->Attribute("name") ? root->Attribute("name") : "";
  std::set<std::string> link_names, joint_names;
  for (auto* e = root->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    std::string name = required(e, "name");
    if (!link_names.insert(name).second) fail(e, "duplicate link '" + name + "'");
    model.links.push_back(std::move(name));
  }
  for (auto* e = root->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    UrdfJoint joint = read_joint(e);
    if (!joint_names.insert(joint.name).second) fail(e, "duplicate joint '" + joint.name + "'");
    model.joints.push_back(std::move(joint));
  }
  if (model.links.empty()) fail(root, "the robot has no links");
  check_tree(model, root);
  return model;
}

}  // namespace

UrdfModel parse_urdf(std::string_view xml, const std::string& source) {
  return UrdfReader(source).read(xml);
}

UrdfModel load_urdf(const std::filesystem::path& path) {
  coplan::FileReadError failure;
  auto text = coplan::read_regular_file(path.string(), coplan::kDefaultMaxFileBytes, failure);
  if (!text) {
    throw UrdfError(path.string(), 0,
                    "cannot read the file: " + coplan::read_error_reason(failure));
  }
  return parse_urdf(*text, path.string());
}

}  // namespace coplan::kinematics
