#include "runtime/kinematics/robot.hpp"

#include <cstdlib>
#include <system_error>

namespace coplan::kinematics {

namespace fs = std::filesystem;

namespace {

std::optional<fs::path> executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  return exe.parent_path();
}

bool is_stdlib(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "robots", ec);
}

}  // namespace

std::optional<fs::path> find_stdlib() {
  if (const char* env = std::getenv("COPLAN_STDLIB"); env && *env) {
    if (is_stdlib(env)) return fs::path(env);
  }
  if (auto dir = executable_dir()) {
    for (fs::path d = *dir; !d.empty(); d = d.parent_path()) {
      for (const fs::path& candidate : {d / "stdlib", d / "share" / "coplan" / "stdlib"}) {
        if (is_stdlib(candidate)) return candidate;
      }
      if (d == d.parent_path()) break;
    }
  }
  const fs::path source = fs::path(COPLAN_KINEMATICS_SOURCE_DIR) / "stdlib";
  if (is_stdlib(source)) return source;
  return std::nullopt;
}

fs::path resolve_robot_description(std::string_view name) {
  const bool shipped_name = name.find('/') == std::string_view::npos &&
                            name.find('.') == std::string_view::npos && !name.empty();
  if (shipped_name) {
    const auto stdlib = find_stdlib();
    if (!stdlib) {
      throw UrdfError(std::string(name), 0,
                      "cannot find Coplan's stdlib directory (set COPLAN_STDLIB)");
    }
    const fs::path urdf = *stdlib / "robots" / name / (std::string(name) + ".urdf");
    std::error_code ec;
    if (!fs::is_regular_file(urdf, ec)) {
      throw UrdfError(std::string(name), 0,
                      "unknown robot; expected " + urdf.string() + " or a path to a URDF file");
    }
    return urdf;
  }
  return fs::path(name);
}

std::optional<Side> parse_side(std::string_view text) {
  if (text == "left") return Side::Left;
  if (text == "right") return Side::Right;
  return std::nullopt;
}

std::string_view side_name(Side side) {
  return side == Side::Left ? "left" : "right";
}

BaxterArmLinks baxter_arm_links(Side side) {
  const std::string prefix(side_name(side));
  BaxterArmLinks links;
  links.hand = prefix + "_hand";
  links.endpoint = prefix + "_endpoint";
  return links;
}

Chain with_tool_offset(const Chain& chain, double tool_offset, std::string tip_name) {
  if (tool_offset == 0) return chain;
  return chain.with_tool(Pose::translation({0, 0, tool_offset}), std::move(tip_name));
}

Chain baxter_arm(const UrdfModel& model, Side side, double tool_offset) {
  const BaxterArmLinks links = baxter_arm_links(side);
  return with_tool_offset(Chain::extract(model, links.base, links.hand), tool_offset,
                          links.endpoint);
}

}  // namespace coplan::kinematics
