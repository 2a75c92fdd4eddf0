// `cmake --install` of the build tree into a temporary prefix, then the installed coplan run as
// a user of the installation would: from a copy of the prefix elsewhere (so nothing can refer
// to where it was installed), from another directory, with no COPLAN_STDLIB. The installed
// binary must find its standard library, scenes and robot descriptions relative to itself,
// and the docs SARIF's helpUri names must be in the prefix; COPLAN_STDLIB still overrides.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/cli_fixture.hpp"

namespace install_cli_test {

using coplan::testing_cli::slurp;
namespace fs = std::filesystem;

struct Outcome {
  int status = -1;
  std::string out;
  std::string err;
};

class InstallCli : public coplan::testing_cli::CliTest {
 protected:
  // Runs a shell command line in `cwd` with COPLAN_STDLIB unset (plus `env`).
  Outcome sh(const std::string& command, const fs::path& cwd, const std::string& env = "") {
    std::string cmd = "cd '" + cwd.string() + "' && env -u COPLAN_STDLIB " + env + " " + command +
                      " >'" + (dir_ / "o").string() + "' 2>'" + (dir_ / "e").string() + "'";
    int raw = std::system(cmd.c_str());
    Outcome r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(dir_ / "o");
    r.err = slurp(dir_ / "e");
    return r;
  }
};

// The build tree the tests' coplan was built in.
fs::path build_tree() {
  for (fs::path d = fs::path(COPLAN_BINARY).parent_path(); !d.empty(); d = d.parent_path()) {
    if (fs::exists(d / "CMakeCache.txt")) return d;
    if (d == d.parent_path()) break;
  }
  return {};
}

TEST_F(InstallCli, InstalledPrefixRunsOnItsOwn) {
  if (std::system("command -v cmake >/dev/null 2>&1") != 0) GTEST_SKIP() << "no cmake";
  fs::path build = build_tree();
  ASSERT_FALSE(build.empty()) << "no CMakeCache.txt above " << COPLAN_BINARY;
  fs::path prefix = dir_ / "prefix";
  Outcome install =
      sh("cmake --install '" + build.string() + "' --prefix '" + prefix.string() + "'", dir_);
  ASSERT_EQ(install.status, 0) << install.out << install.err;
  // Move the installation: it must not depend on its install path either.
  fs::path moved = dir_ / "elsewhere" / "coplan";
  fs::create_directories(moved.parent_path());
  ASSERT_EQ(std::system(("cp -a '" + prefix.string() + "' '" + moved.string() + "'").c_str()), 0);
  fs::remove_all(prefix);
  fs::path work = dir_ / "work";
  fs::create_directories(work);
  const std::string bin = "'" + (moved / "bin" / "coplan").string() + "'";
  const fs::path share = moved / "share";
  for (const fs::path& p :
       {share / "coplan" / "stdlib" / "agents.task",
        share / "coplan" / "domains" / "stool" / "stool.task",
        share / "doc" / "coplan" / "errors" / "E0102.md", share / "man" / "man1" / "coplan.1",
        share / "man" / "man1" / "coplan-check.1",
        share / "bash-completion" / "completions" / "coplan",
        share / "zsh" / "vendor-completions" / "_coplan",
        share / "fish" / "vendor_completions.d" / "coplan.fish"}) {
    EXPECT_TRUE(fs::is_regular_file(p)) << p;
  }
  const fs::path stool = share / "coplan" / "domains" / "stool";

  // check: the stdlib is found next to the binary.
  std::string all;
  for (const auto& e : fs::directory_iterator(stool)) {
    if (e.path().extension() == ".task") all += " '" + e.path().string() + "'";
  }
  Outcome check = sh(bin + " check" + all, work);
  EXPECT_EQ(check.status, 0) << check.err;
  // helpUri names the installed page, which exists.
  Outcome sarif = sh(bin + " check --format=sarif '" + (stool / "stool.task").string() + "'", work);
  ASSERT_EQ(sarif.status, 0) << sarif.err;
  std::string help =
      nlohmann::json::parse(sarif.out)["runs"][0]["tool"]["driver"]["rules"][0]["helpUri"];
  EXPECT_EQ(help, "file://" + (share / "doc" / "coplan" / "errors" / "E0001.md").string());
  // plan and run, with the scene and the robot from the installed stdlib.
  Outcome plan = sh(bin + " plan '" + (stool / "test1_case1.task").string() + "'", work);
  EXPECT_EQ(plan.status, 0) << plan.err;
  EXPECT_FALSE(plan.out.empty());
  Outcome run = sh(bin + " run '" + (stool / "test2_case1.task").string() +
                       "' --backend sim --trace run.jsonl --quiet",
                   work);
  EXPECT_EQ(run.status, 0) << run.out << run.err;
  EXPECT_TRUE(fs::is_regular_file(work / "run.jsonl"));
  Outcome fk = sh(bin + " robot fk --robot baxter --arm left --joints 0,0,0,0,0,0,0", work);
  EXPECT_EQ(fk.status, 0) << fk.err;
  // COPLAN_STDLIB overrides where the standard library is.
  Outcome other = sh(bin + " check '" + (stool / "stool.task").string() + "'", work,
                     "COPLAN_STDLIB='" + (dir_ / "nowhere").string() + "'");
  EXPECT_EQ(other.status, 1) << other.err;
  EXPECT_NE(other.err.find("the standard library is " + (dir_ / "nowhere").string()),
            std::string::npos)
      << other.err;
  // The man pages are well-formed roff (groff warns about anything it does not understand).
  if (std::system("command -v groff >/dev/null 2>&1") == 0) {
    for (const char* page : {"coplan.1", "coplan-check.1", "coplan-run.1"}) {
      Outcome man =
          sh("groff -man -Tutf8 -ww -z '" + (share / "man" / "man1" / page).string() + "'", work);
      EXPECT_EQ(man.status, 0) << page;
      EXPECT_EQ(man.err, "") << page;
    }
  }
  // The completion script for bash completes the command table.
  Outcome complete =
      sh("bash -c 'source \"$0\"; COMP_WORDS=(coplan ch); COMP_CWORD=1; _coplan; "
         "echo \"${COMPREPLY[*]}\"' '" +
             (share / "bash-completion" / "completions" / "coplan").string() + "'",
         work);
  EXPECT_EQ(complete.out, "check\n") << complete.err;
}

}  // namespace install_cli_test
