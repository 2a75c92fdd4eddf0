// The coplan command line end to end: `check` (text, JSON, SARIF, --werror, --no-lints, exit
// codes for good, bad and unreadable inputs), `explain` and `fmt`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "compiler/diagnostics/codes.hpp"
#include "tests/support/cli_fixture.hpp"

namespace frontend_cli_test {

using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;
using coplan::testing_cli::spit;
using FrontendCli = coplan::testing_cli::CliTest;
namespace fs = std::filesystem;

const char* const kClean =
    "type Part;\nobject bolt : Part;\npredicate loose(p: Part);\ninit {\n  loose(bolt);\n}\n";
const char* const kError = "type Part;\npredicate loose(p: Prat);\n";
const char* const kWarning = "type Part;\ntype Spare;\nobject bolt : Part;\n";

TEST_F(FrontendCli, CheckCleanFileExitsZeroSilently) {
  Result r = coplan("check " + file("ok.task", kClean).string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST_F(FrontendCli, CheckErrorExitsOneWithCaretDiagnostic) {
  Result r = coplan("check --no-lints --color=never " + file("bad.task", kError).string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("bad.task:2:20: error[E0102]: unknown type 'Prat'"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("2 | predicate loose(p: Prat);\n  |                    ^^^^\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("= help: replace with `Part`"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 error, 0 warnings"), std::string::npos) << r.err;
}

TEST_F(FrontendCli, WarningsPassUnlessWerror) {
  auto path = file("warn.task", kWarning).string();
  Result plain = coplan("check " + path);
  EXPECT_EQ(plain.status, 0);
  EXPECT_NE(plain.err.find("warning[W0101]"), std::string::npos) << plain.err;
  EXPECT_NE(plain.err.find("0 errors, 1 warning"), std::string::npos) << plain.err;
  Result strict = coplan("check --werror " + path);
  EXPECT_EQ(strict.status, 1);
  EXPECT_NE(strict.err.find("error[W0101]"), std::string::npos) << strict.err;
  Result quiet = coplan("check --no-lints " + path);
  EXPECT_EQ(quiet.status, 0);
  EXPECT_EQ(quiet.err, "");
}

TEST_F(FrontendCli, UnreadableInputsExitTwo) {
  Result missing = coplan("check " + (dir_ / "nope.task").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("error[E0002]"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("no such file"), std::string::npos) << missing.err;
  // There is no source line to show, so no empty snippet under the message.
  EXPECT_EQ(missing.err.find(" | "), std::string::npos) << missing.err;
  fs::create_directories(dir_ / "folder.task");
  Result folder = coplan("check " + (dir_ / "folder.task").string());
  EXPECT_EQ(folder.status, 2);
  EXPECT_NE(folder.err.find("it is a directory"), std::string::npos) << folder.err;
}

TEST_F(FrontendCli, BinaryAndNonUtf8FilesAreErrors) {
  Result binary = coplan("check " + file("bin.task", std::string("type A;\0\x01", 9)).string());
  EXPECT_EQ(binary.status, 1);
  EXPECT_NE(binary.err.find("error[E0003]"), std::string::npos) << binary.err;
  EXPECT_NE(binary.err.find("binary file"), std::string::npos) << binary.err;
  Result latin1 = coplan("check " + file("l1.task", "type Caf\xE9;\n").string());
  EXPECT_EQ(latin1.status, 1);
  EXPECT_NE(latin1.err.find("l1.task:1:9: error[E0003]"), std::string::npos) << latin1.err;
}

TEST_F(FrontendCli, UsageErrorsExitTwo) {
  EXPECT_EQ(coplan("check").status, 2);
  Result bad_format = coplan("check --format=xml " + file("ok.task", kClean).string());
  EXPECT_EQ(bad_format.status, 2);
  EXPECT_NE(bad_format.err.find("unknown format 'xml'"), std::string::npos) << bad_format.err;
}

TEST_F(FrontendCli, JsonHasTheDocumentedFields) {
  Result r = coplan("check --no-lints --format=json " + file("bad.task", kError).string());
  EXPECT_EQ(r.status, 1);
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["errors"], 1);
  EXPECT_EQ(j["warnings"], 0);
  ASSERT_EQ(j["diagnostics"].size(), 1u);
  const auto& d = j["diagnostics"][0];
  EXPECT_EQ(d["code"], "E0102");
  EXPECT_EQ(d["severity"], "error");
  EXPECT_NE(d["file"].get<std::string>().find("bad.task"), std::string::npos);
  EXPECT_EQ(d["line"], 2);
  EXPECT_EQ(d["column"], 20);
  EXPECT_EQ(d["end_line"], 2);
  EXPECT_EQ(d["end_column"], 24);
  EXPECT_EQ(d["message"], "unknown type 'Prat'");
  ASSERT_EQ(d["notes"].size(), 1u);
  EXPECT_EQ(d["notes"][0]["message"], "did you mean 'Part'?");
  ASSERT_EQ(d["fixits"].size(), 1u);
  EXPECT_EQ(d["fixits"][0]["replacement"], "Part");
  EXPECT_EQ(d["fixits"][0]["column"], 20);
  EXPECT_EQ(d["fixits"][0]["end_column"], 24);
}

TEST_F(FrontendCli, JsonNotesWithSpansHavePositions) {
  Result r =
      coplan("check --no-lints --format=json " + file("dup.task", "type A;\ntype A;\n").string());
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["diagnostics"].size(), 1u);
  const auto& note = j["diagnostics"][0]["notes"].at(0);
  EXPECT_EQ(note["message"], "previous declaration is here");
  EXPECT_EQ(note["line"], 1);
  EXPECT_EQ(note["column"], 6);
}

TEST_F(FrontendCli, SarifIsVersion210WithRulesAndResults) {
  Result r = coplan("check --no-lints --format=sarif " + file("bad.task", kError).string());
  EXPECT_EQ(r.status, 1);
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["version"], "2.1.0");
  const auto& run = j["runs"].at(0);
  EXPECT_EQ(run["tool"]["driver"]["name"], "coplan");
  EXPECT_EQ(run["tool"]["driver"]["rules"].size(), coplan::all_diagnostic_codes().size());
  const auto& result = run["results"].at(0);
  EXPECT_EQ(result["ruleId"], "E0102");
  EXPECT_EQ(result["level"], "error");
  const auto& region = result["locations"][0]["physicalLocation"]["region"];
  EXPECT_EQ(region["startLine"], 2);
  EXPECT_EQ(region["startColumn"], 20);
  EXPECT_EQ(result["fixes"][0]["artifactChanges"][0]["replacements"][0]["insertedContent"]["text"],
            "Part");
}

TEST_F(FrontendCli, ExplainPrintsTheEmbeddedPage) {
  Result r = coplan("explain E0102");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, std::string(coplan::diagnostic_explanation("E0102")));
  EXPECT_EQ(r.out.rfind("# E0102: unknown name", 0), 0u) << r.out;
  EXPECT_EQ(coplan("explain w0101").out.rfind("# W0101:", 0), 0u);
  Result unknown = coplan("explain E9999");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("unknown code 'E9999'"), std::string::npos) << unknown.err;
}

TEST_F(FrontendCli, ExplainListsEveryCode) {
  Result r = coplan("explain --list");
  EXPECT_EQ(r.status, 0);
  for (const auto& c : coplan::all_diagnostic_codes()) {
    EXPECT_NE(r.out.find(std::string(c.code) + "  " + std::string(c.title)), std::string::npos)
        << c.code;
  }
}

// Known bug: the parser cuts the token it quotes ("found '...'") after 40 bytes, which can split
// a UTF-8 sequence; the JSON renderer then throws on the invalid message and check exits 3 with
// "internal error". Enable when compiler/parser/parser.cpp (found_at) cuts on a code point.
TEST_F(FrontendCli, JsonSurvivesLongNonAsciiTokenInMessage) {
  std::string word = "a";
  for (int i = 0; i < 30; ++i) word += "\xC3\xA9";  // a followed by 30 times U+00E9
  Result r = coplan("check --format=json " + file("cut.task", word + ";\n").string());
  EXPECT_EQ(r.status, 1) << r.err;
  auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out << r.err;
  EXPECT_EQ(j["diagnostics"][0]["code"], "E0001");
}

const char* const kUgly = "type   Part ;type Tool;\n";
const char* const kCanonical = "type Part;\ntype Tool;\n";

TEST_F(FrontendCli, FmtCheckReportsUnformattedFiles) {
  Result good = coplan("fmt --check " + file("good.task", kCanonical).string());
  EXPECT_EQ(good.status, 0) << good.out << good.err;
  Result ugly = coplan("fmt --check " + file("ugly.task", kUgly).string());
  EXPECT_EQ(ugly.status, 1);
  EXPECT_NE(ugly.out.find("ugly.task: not formatted"), std::string::npos) << ugly.out;
  EXPECT_EQ(slurp(dir_ / "ugly.task"), kUgly) << "--check must not write";
}

TEST_F(FrontendCli, FmtRewritesInPlace) {
  auto path = file("ugly.task", kUgly);
  Result r = coplan("fmt " + path.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(path), kCanonical);
  EXPECT_FALSE(fs::exists(path.string() + ".coplan-fmt.tmp"));
  EXPECT_EQ(coplan("fmt --check " + path.string()).status, 0);
  Result stdout_run = coplan("fmt --stdout " + file("u2.task", kUgly).string());
  EXPECT_EQ(stdout_run.out, kCanonical);
  EXPECT_EQ(slurp(dir_ / "u2.task"), kUgly);
}

TEST_F(FrontendCli, FmtRefusesFilesWithSyntaxErrors) {
  auto path = file("broken.task", "type Part\n");
  Result r = coplan("fmt " + path.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("error[E0001]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fix the syntax errors first"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(path), "type Part\n");
  EXPECT_EQ(coplan("fmt " + (dir_ / "missing.task").string()).status, 2);
}

}  // namespace frontend_cli_test
