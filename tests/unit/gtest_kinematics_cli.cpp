// `coplan robot`: output, exit codes and messages of the fk/ik/info/move subcommands.
#include <gtest/gtest.h>

#include "tests/support/piped_run.hpp"

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace coplan::kinematics::cli_test {
namespace {

using CliRun = coplan::testing_cli::PipedRun;

CliRun run_robot(const std::string& args) {
  return coplan::testing_cli::run_piped("robot " + args);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(KinematicsCli, FkPrintsToolPose) {
  const CliRun r =
      run_robot("fk --robot baxter --arm left --joints 0,0,0,0,0,0,0 --tool-offset 0.025");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "0.815139432 1.010142336 0.320976000")) << r.out;
  const CliRun json =
      run_robot("fk --arm right --joints 0,0,0,0,0,0,0 --link right_gripper --format json");
  EXPECT_EQ(json.code, 0) << json.out;
  EXPECT_TRUE(contains(json.out, "\"link\": \"right_gripper\"")) << json.out;
  EXPECT_TRUE(contains(json.out, "\"position\": [0.8151394320")) << json.out;
  EXPECT_TRUE(contains(json.out, "\"quaternion\": [")) << json.out;
}

TEST(KinematicsCli, IkSolvesAndExplainsFailures) {
  const CliRun ok =
      run_robot("ik --arm left --pose 0.7,0.3,0.1,0,1,0,0 --timeout-ms 50 --format json");
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(contains(ok.out, "\"status\": \"solved\"")) << ok.out;
  const CliRun far = run_robot("ik --arm left --pose 3,0.3,0.1,0,1,0,0");
  EXPECT_EQ(far.code, 1) << far.out;
  EXPECT_TRUE(contains(far.out, "unreachable")) << far.out;
  const CliRun stuck = run_robot("ik --arm left --pose -0.6,-0.5,0,0,0,0,1 --timeout-ms 2");
  EXPECT_EQ(stuck.code, 1) << stuck.out;
  EXPECT_TRUE(contains(stuck.out, "timed out")) << stuck.out;
}

TEST(KinematicsCli, BadInput) {
  CliRun r = run_robot("fk --arm left --joints 0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "expected 7 joint values, got 3")) << r.out;
  r = run_robot("fk --arm left --joints 0,x,0,0,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "'x' is not a number")) << r.out;
  r = run_robot("fk --arm left --joints 0,0,0,0,0,0,0 --link nowhere");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.out, "unknown link 'nowhere'")) << r.out;
  r = run_robot("fk --arm up --joints 0");
  EXPECT_EQ(r.code, 2);
  r = run_robot("fk --arm left --joints 0,0,0,0,0,0,0 --bogus 1");
  EXPECT_EQ(r.code, 2);
  r = run_robot("jump");
  EXPECT_EQ(r.code, 2);
  r = run_robot("fk --robot /nonexistent/robot.urdf --tip a --joints 0");
  EXPECT_EQ(r.code, 2);
}

TEST(KinematicsCli, MalformedUrdfNamesTheLine) {
  const auto path = std::filesystem::temp_directory_path() / "coplan_kinematics_cli_bad.urdf";
  std::ofstream(path)
      << "<robot>\n<link name=\"a\"/>\n<link name=\"b\"/>\n"
         "<joint name=\"j\" type=\"revolute\">\n<parent link=\"a\"/>\n"
         "<child link=\"b\"/>\n<limit lower=\"0\" upper=\"one\"/>\n</joint>\n</robot>\n";
  const CliRun r = run_robot("fk --robot " + path.string() + " --tip b --joints 0");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.out, "coplan_kinematics_cli_bad.urdf:7:")) << r.out;
  std::filesystem::remove(path);
}

TEST(KinematicsCli, AnyUrdfWithBaseAndTip) {
  const auto path = std::filesystem::temp_directory_path() / "coplan_kinematics_cli_two.urdf";
  std::ofstream(path) << R"(<robot name="two">
    <link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/>
      <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
  </robot>)";
  const CliRun r = run_robot("fk --robot " + path.string() +
                             " --base a --tip c --joints 1.5707963267948966,0 "
                             "--tool-offset 0 --format json");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "\"position\": [6.1")) << r.out;  // x ~ 0
  EXPECT_TRUE(contains(r.out, ", 1, 0]")) << r.out;
  const CliRun info = run_robot("info --robot " + path.string() + " --tip c");
  EXPECT_EQ(info.code, 0) << info.out;
  EXPECT_TRUE(contains(info.out, "2 joints")) << info.out;
  std::filesystem::remove(path);
}

TEST(KinematicsCli, MoveReportsDuration) {
  const CliRun r =
      run_robot("move --arm left --from 0,0,0,0,0,0,0 --to 1,0.5,0,0,0,0,0 --format json");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "\"duration\": 2.44")) << r.out;
  EXPECT_TRUE(contains(r.out, "\"profile\": \"trapezoidal\"")) << r.out;
}

}  // namespace
}  // namespace coplan::kinematics::cli_test
