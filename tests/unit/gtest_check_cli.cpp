// `coplan check` over many files, as a user runs it: each file given is a root checked with
// what it imports, modules shared between roots are loaded once, a file reached by two paths
// is one module, and each diagnostic is reported once. Also the command-line conventions:
// colours, "did you mean", per-command help, standard input and SARIF's invocations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "tests/support/cli_fixture.hpp"

namespace check_cli_test {

using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;
using coplan::testing_cli::spit;
using CheckCli = coplan::testing_cli::CliTest;
namespace fs = std::filesystem;

const std::string kSource = COPLAN_SOURCE_DIR;

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

// Every .task file under the source tree's domains/ and stdlib/, sorted.
std::vector<fs::path> shipped_task_files() {
  std::vector<fs::path> out;
  for (const char* dir : {"domains", "stdlib"}) {
    for (const auto& e : fs::recursive_directory_iterator(fs::path(kSource) / dir)) {
      if (e.is_regular_file() && e.path().extension() == ".task") out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Runs a shell command line; returns what it wrote to standard output and error.
std::string shell_output(const fs::path& dir, const std::string& command) {
  std::string cmd = command + " >" + (dir / "shell.out").string() + " 2>&1 </dev/null";
  if (std::system(cmd.c_str()) == -1) return "";
  return slurp(dir / "shell.out");
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST_F(CheckCli, TwoUnrelatedDomainsAreEachCheckedOnTheirOwn) {
  // Merged into one program they collide (13 errors); each alone is clean.
  Result r = coplan("check --color=never " + kSource + "/domains/blocks/blocks.task " + kSource +
                    "/domains/stool/stool.task");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
}

TEST_F(CheckCli, EveryShippedTaskFileInOneCallIsClean) {
  std::string args;
  for (const auto& p : shipped_task_files()) args += " " + quoted(p);
  ASSERT_FALSE(args.empty());
  Result r = coplan("check --format=json" + args);
  EXPECT_EQ(r.status, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["errors"], 0) << r.out;
}

TEST_F(CheckCli, StandardLibraryGivenByPathIsTheModuleImportedAsStd) {
  // stdlib/agents.task named on the command line and imported as "std/agents" is one module,
  // also when the standard library is reached through hard links or a symbolic link.
  std::string stool;
  for (const auto& p : fs::directory_iterator(kSource + "/domains/stool")) {
    if (p.path().extension() == ".task") stool += " " + quoted(p.path());
  }
  fs::create_directories(dir_ / "hard");
  std::string lib;
  for (const auto& p : fs::directory_iterator(kSource + "/stdlib")) {
    if (p.path().extension() != ".task") continue;
    fs::create_hard_link(p.path(), dir_ / "hard" / p.path().filename());
    lib += " " + quoted(p.path());
  }
  fs::create_directory_symlink(kSource + "/stdlib", dir_ / "link");
  for (const std::string& stdlib : {(dir_ / "hard").string(), (dir_ / "link").string()}) {
    Result r = coplan("check --format=json" + stool + lib);
    EXPECT_EQ(r.status, 0) << r.out;
    setenv("COPLAN_STDLIB", stdlib.c_str(), 1);
    Result linked = coplan("check --format=json" + stool + lib);
    unsetenv("COPLAN_STDLIB");
    EXPECT_EQ(linked.status, 0) << stdlib << "\n" << linked.out;
    EXPECT_EQ(nlohmann::json::parse(linked.out)["errors"], 0) << stdlib;
  }
}

TEST_F(CheckCli, DiagnosticInASharedModuleIsReportedOnce) {
  file("lib.task", "type Part;\npredicate loose(p: Prat);\n");
  auto a = file("a.task", "import \"lib.task\";\nobject bolt : Part;\n");
  auto b = file("b.task", "import \"lib.task\";\nobject nut : Part;\n");
  Result r = coplan("check --no-lints --color=never " + a.string() + " " + b.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(count(r.err, "error[E0102]"), 1u) << r.err;
  EXPECT_NE(r.err.find("1 error, 0 warnings"), std::string::npos) << r.err;
  // The same file given twice, by two spellings, is one root.
  Result twice = coplan("check --no-lints --color=never " + a.string() + " " +
                        (dir_ / "." / "a.task").string() + " " + a.string());
  EXPECT_EQ(count(twice.err, "error[E0102]"), 1u) << twice.err;
}

TEST_F(CheckCli, ProblemAndItsDomainBelongTogether) {
  // `used` is used only by the problem: given with its domain, it is not reported unused, as
  // when the problem is checked alone.
  auto domain = file("dom.task", "type Part;\npredicate used(p: Part);\n");
  auto problem =
      file("prob.task", "import \"dom.task\";\nobject bolt : Part;\ninit {\n  used(bolt);\n}\n");
  Result both = coplan("check --color=never " + domain.string() + " " + problem.string());
  EXPECT_EQ(both.status, 0) << both.err;
  EXPECT_EQ(both.err.find("'used' is never used"), std::string::npos) << both.err;
  Result alone = coplan("check --color=never " + domain.string());
  EXPECT_NE(alone.err.find("'used' is never used"), std::string::npos) << alone.err;
}

TEST_F(CheckCli, UnrelatedFilesDoNotSeeEachOthersNames) {
  // Two files declaring the same type are no duplicate, and one cannot use the other's name.
  auto a = file("a.task", "type Part;\nobject bolt : Part;\n");
  auto b = file("b.task", "type Part;\nobject nut : Part;\n");
  Result r = coplan("check --no-lints --color=never " + a.string() + " " + b.string());
  EXPECT_EQ(r.status, 0) << r.err;
  auto c = file("c.task", "object screw : Part;\n");
  Result unknown = coplan("check --no-lints --color=never " + a.string() + " " + c.string());
  EXPECT_EQ(unknown.status, 1);
  EXPECT_NE(unknown.err.find("c.task:1:16: error[E0102]"), std::string::npos) << unknown.err;
}

// ---- conventions -------------------------------------------------------------------------

TEST_F(CheckCli, UnknownCommandSuggestsTheClosestAndShowsUsageOnly) {
  Result r = coplan("chek x.task");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown command 'chek'; did you mean `check`?"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("usage: coplan COMMAND"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("commands:"), std::string::npos) << "the whole help:\n" << r.err;
  Result far = coplan("zzzzzz");
  EXPECT_EQ(far.status, 2);
  EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << far.err;
}

TEST_F(CheckCli, UnknownOptionSuggestsTheClosestAndShowsTheCommandsUsage) {
  auto ok = file("ok.task", "type Part;\nobject bolt : Part;\n");
  Result r = coplan("check --wrror " + ok.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown option '--wrror'; did you mean `--werror`?"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("usage: coplan check "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("commands:"), std::string::npos) << r.err;
  Result value = coplan("check --formt=json " + ok.string());
  EXPECT_NE(value.err.find("did you mean `--format`?"), std::string::npos) << value.err;
  // Every command's parser suggests from its own options.
  Result plan = coplan("plan --max-dept 3 " + ok.string());
  EXPECT_EQ(plan.status, 2);
  EXPECT_NE(plan.err.find("did you mean `--max-depth`?"), std::string::npos) << plan.err;
}

TEST_F(CheckCli, HelpOfACommandListsItsOptionsAndExitCodes) {
  Result help = coplan("help check");
  Result flag = coplan("check --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_EQ(flag.status, 0);
  EXPECT_EQ(help.out, flag.out);
  for (const char* line :
       {"\n  --format=text|json|sarif ", "\n  --werror ", "\n  --no-lints ",
        "\n  --color=auto|always|never ", "\n  --stdin-filename=NAME ", "\nexit status:\n",
        "\n  0  no errors", "\n  1  at least one error", "\n  2  usage error"}) {
    EXPECT_NE(help.out.find(line), std::string::npos) << line << "\n" << help.out;
  }
  Result unknown = coplan("help chekc");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("did you mean `check`?"), std::string::npos) << unknown.err;
}

TEST_F(CheckCli, EveryCommandHasHelpWithExitCodes) {
  Result overview = coplan("help");
  ASSERT_EQ(overview.status, 0);
  std::regex line(R"(\n  ([a-z][a-z-]*) +\S)");
  std::size_t commands = 0;
  for (std::sregex_iterator it(overview.out.begin(), overview.out.end(), line), end; it != end;
       ++it) {
    std::string name = (*it)[1];
    Result r = coplan(name + " --help");
    EXPECT_EQ(r.status, 0) << name;
    EXPECT_EQ(r.out.rfind("usage: coplan " + name, 0), 0u) << name << "\n" << r.out;
    EXPECT_NE(r.out.find("\nexit status:\n  0  "), std::string::npos) << name << "\n" << r.out;
    ++commands;
  }
  EXPECT_GE(commands, 10u) << overview.out;
}

TEST_F(CheckCli, ColourFollowsTheFlagNoColorAndTerm) {
  auto bad = file("bad.task", "type Part;\npredicate loose(p: Prat);\n");
  Result always = coplan("check --no-lints --color=always " + bad.string());
  EXPECT_NE(always.err.find("\033[1;31merror[E0102]:\033[0m"), std::string::npos) << always.err;
  EXPECT_NE(always.err.find("\033[1;32m^^^^"), std::string::npos) << always.err;
  EXPECT_NE(always.err.find("bad.task:2:20:\033[0m \033[1;31m"), std::string::npos) << always.err;
  EXPECT_EQ(always.err.rfind("\033[1m", 0), 0u) << always.err;
  Result never = coplan("check --no-lints --color=never " + bad.string());
  EXPECT_EQ(never.err.find('\033'), std::string::npos) << never.err;
  // auto colours a terminal only: run under script(1), which gives the command a terminal.
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1)";
  auto on_terminal = [&](const std::string& env, const std::string& flags) {
    std::string cmd = "env -u NO_COLOR " + env + " script -qec \"" + std::string(COPLAN_BINARY) +
                      " check --no-lints " + flags + " " + bad.string() + "\" /dev/null";
    return shell_output(dir_, cmd);
  };
  EXPECT_NE(on_terminal("TERM=xterm", "").find("\033[1;31m"), std::string::npos);
  EXPECT_EQ(on_terminal("TERM=xterm NO_COLOR=1", "").find("\033[1;31m"), std::string::npos);
  EXPECT_EQ(on_terminal("TERM=dumb", "").find("\033[1;31m"), std::string::npos);
  EXPECT_NE(on_terminal("TERM=dumb NO_COLOR=1", "--color=always").find("\033[1;31m"),
            std::string::npos);
}

TEST_F(CheckCli, DashReadsStandardInputUnderTheGivenName) {
  const std::string bad = "type Part;\npredicate loose(p: Prat);\n";
  Result r = coplan("check --no-lints --color=never --stdin-filename=edited.task -", bad);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("edited.task:2:20: error[E0102]: unknown type 'Prat'"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("2 | predicate loose(p: Prat);"), std::string::npos) << r.err;
  Result unnamed = coplan("check --no-lints --color=never -", bad);
  EXPECT_NE(unnamed.err.find("<stdin>:2:20: error[E0102]"), std::string::npos) << unnamed.err;
  Result clean = coplan("check --no-lints -", "type Part;\nobject bolt : Part;\n");
  EXPECT_EQ(clean.status, 0) << clean.err;
  // Imports resolve from the named file's directory, and the text stands for that file.
  file("dom.task", "type Part;\n");
  auto problem = file("prob.task", "import \"dom.task\";\nobject bolt : Prat;\n");
  Result shadow = coplan("check --no-lints --stdin-filename " + problem.string() + " -",
                         "import \"dom.task\";\nobject bolt : Part;\n");
  EXPECT_EQ(shadow.status, 0) << shadow.err;
  Result twice = coplan("check - -", bad);
  EXPECT_EQ(twice.status, 2);
  EXPECT_NE(twice.err.find("more than once"), std::string::npos) << twice.err;
  Result name_only = coplan("check --stdin-filename=x.task " + problem.string());
  EXPECT_EQ(name_only.status, 2);
  Result json = coplan("check --no-lints --format=json --stdin-filename=edited.task -", bad);
  EXPECT_EQ(nlohmann::json::parse(json.out)["diagnostics"][0]["file"], "edited.task");
}

TEST_F(CheckCli, SarifRecordsTheInvocation) {
  auto bad = file("bad task.task", "type Part;\npredicate loose(p: Prat);\n");
  Result r = coplan("check --no-lints --format=sarif '" + bad.string() + "'");
  EXPECT_EQ(r.status, 1);
  auto j = nlohmann::json::parse(r.out);
  const auto& inv = j["runs"][0]["invocations"].at(0);
  EXPECT_EQ(inv["exitCode"], 1);
  EXPECT_EQ(inv["executionSuccessful"], true);
  EXPECT_EQ(inv["arguments"].back(), bad.string());
  EXPECT_NE(inv["commandLine"].get<std::string>().find("coplan check --no-lints --format=sarif '"),
            std::string::npos)
      << inv["commandLine"];
  std::regex time(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)");
  EXPECT_TRUE(std::regex_match(inv["startTimeUtc"].get<std::string>(), time)) << inv;
  EXPECT_TRUE(std::regex_match(inv["endTimeUtc"].get<std::string>(), time)) << inv;
  EXPECT_LE(inv["startTimeUtc"].get<std::string>(), inv["endTimeUtc"].get<std::string>());
  // The artifact is a URI: the space is percent-encoded.
  std::string uri =
      j["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["artifactLocation"]["uri"];
  EXPECT_EQ(uri.find(' '), std::string::npos) << uri;
  EXPECT_NE(uri.find("bad%20task.task"), std::string::npos) << uri;
  // An absolute path is a file URI; a relative one (under the current directory) stays relative.
  EXPECT_TRUE(uri.rfind("file:///", 0) == 0 || uri.find(':') == std::string::npos) << uri;
  // helpUri names a page that exists on this machine.
  std::string help = j["runs"][0]["tool"]["driver"]["rules"][0]["helpUri"];
  ASSERT_EQ(help.rfind("file://", 0), 0u) << help;
  EXPECT_TRUE(fs::is_regular_file(help.substr(7))) << help;
  Result usage = coplan("check --no-lints --format=sarif " + (dir_ / "missing.task").string());
  EXPECT_EQ(usage.status, 2);
  EXPECT_EQ(nlohmann::json::parse(usage.out)["runs"][0]["invocations"][0]["executionSuccessful"],
            false);
}

TEST_F(CheckCli, CompletionsCompleteTheCommandTable) {
  Result bash = coplan("completions bash");
  ASSERT_EQ(bash.status, 0) << bash.err;
  spit(dir_ / "coplan.bash", bash.out);
  auto complete = [&](const std::string& words, int cword) {
    return shell_output(dir_, "bash -c 'source \"$0\"; COMP_WORDS=(" + words + "); COMP_CWORD=" +
                                  std::to_string(cword) + "; _coplan; echo \"${COMPREPLY[*]}\"' " +
                                  quoted(dir_ / "coplan.bash"));
  };
  EXPECT_EQ(complete("coplan ch", 1), "check\n");
  EXPECT_EQ(complete("coplan check --wer", 2), "--werror\n");
  EXPECT_EQ(complete("coplan check --format s", 3), "sarif\n");
  EXPECT_EQ(complete("coplan check --color = n", 4), "never\n");
  EXPECT_EQ(complete("coplan explain E040", 2),
            "E0401 E0402 E0403 E0404 E0405 E0406 E0407 E0408 E0409\n");
  EXPECT_EQ(complete("coplan help chec", 2), "check\n");
  Result bad = coplan("completions tcsh");
  EXPECT_EQ(bad.status, 2);
  Result close = coplan("completions bsh");
  EXPECT_NE(close.err.find("did you mean `bash`?"), std::string::npos) << close.err;
  // zsh and fish: the scripts parse, and fish completes from them (where they are installed).
  Result zsh = coplan("completions zsh");
  EXPECT_EQ(zsh.out.rfind("#compdef coplan\n", 0), 0u);
  spit(dir_ / "_coplan", zsh.out);
  if (std::system("command -v zsh >/dev/null 2>&1") == 0) {
    EXPECT_EQ(shell_output(dir_, "zsh -n " + quoted(dir_ / "_coplan") + " && echo ok"), "ok\n");
  }
  Result fish = coplan("completions fish");
  spit(dir_ / "coplan.fish", fish.out);
  if (std::system("command -v fish >/dev/null 2>&1") == 0) {
    EXPECT_EQ(shell_output(dir_, "fish -n " + quoted(dir_ / "coplan.fish") + " && echo ok"),
              "ok\n");
    std::string out = shell_output(dir_, "HOME=" + quoted(dir_) + " fish -c 'source " +
                                             (dir_ / "coplan.fish").string() +
                                             "; complete -C \"coplan check --format=\"'");
    EXPECT_NE(out.find("--format=sarif"), std::string::npos) << out;
  }
}

TEST_F(CheckCli, ManPagesAreGeneratedForEveryCommand) {
  Result r = coplan("help --man " + quoted(dir_ / "man"));
  ASSERT_EQ(r.status, 0) << r.err;
  Result overview = coplan("help");
  std::regex line(R"(\n  ([a-z][a-z-]*) +\S)");
  std::size_t pages = 0;
  for (std::sregex_iterator it(overview.out.begin(), overview.out.end(), line), end; it != end;
       ++it) {
    fs::path page = dir_ / "man" / ("coplan-" + std::string((*it)[1]) + ".1");
    ASSERT_TRUE(fs::is_regular_file(page)) << page;
    std::string text = slurp(page);
    EXPECT_NE(text.find(".SH EXIT STATUS"), std::string::npos) << page;
    ++pages;
  }
  EXPECT_GE(pages, 10u);
  std::string check = slurp(dir_ / "man" / "coplan-check.1");
  EXPECT_NE(check.find(".B \\-\\-format=text|json|sarif\n"), std::string::npos) << check;
  if (std::system("command -v groff >/dev/null 2>&1") == 0) {
    EXPECT_EQ(shell_output(dir_, "groff -man -Tutf8 -ww -z " +
                                     quoted(dir_ / "man" / "coplan-check.1") + " && echo ok"),
              "ok\n");
  }
}

TEST_F(CheckCli, SarifValidatesAgainstTheSchema) {
  // The OASIS schema ships in an npm package (tests/sarif/package.json), installed as the
  // editor tests install theirs; without node or the package the test is skipped.
  if (std::system("command -v node >/dev/null 2>&1") != 0) GTEST_SKIP() << "node is not installed";
  const fs::path pkg = fs::path(kSource) / "tests" / "sarif";
  if (!fs::exists(pkg / "node_modules" / "@microsoft" / "jest-sarif" / "package.json")) {
    std::string install =
        "cd '" + pkg.string() + "' && npm ci --no-audit --no-fund >/dev/null 2>&1";
    if (std::system("command -v npm >/dev/null 2>&1") != 0 || std::system(install.c_str()) != 0) {
      GTEST_SKIP() << "the SARIF schema package cannot be installed";
    }
  }
  std::vector<std::string> logs;
  auto sarif = [&](const std::string& name, const std::string& args, const std::string& input) {
    Result r = coplan("check --format=sarif " + args, input);
    spit(dir_ / name, r.out);
    logs.push_back((dir_ / name).string());
  };
  sarif("clean.sarif", kSource + "/domains/stool/test1_case1.task", "");
  sarif("errors.sarif",
        "'" +
            file("bad file.task", "type Part;\npredicate loose(p: Prat);\ntype A;\ntype A;\n")
                .string() +
            "'",
        "");
  sarif("warnings.sarif", "--werror " + file("w.task", "type Part;\ntype Spare;\n").string(), "");
  sarif("stdin.sarif", "--stdin-filename=x.task -", "type Part;\nobject b : Prat;\n");
  sarif("unreadable.sarif", (dir_ / "missing.task").string(), "");
  std::string cmd = "node '" + (pkg / "validate.js").string() + "'";
  for (const auto& l : logs) cmd += " '" + l + "'";
  std::string out = shell_output(dir_, cmd + "; echo status=$?");
  if (out.find("status=77") != std::string::npos) GTEST_SKIP() << out;
  EXPECT_NE(out.find("status=0"), std::string::npos) << out;
}

}  // namespace check_cli_test
