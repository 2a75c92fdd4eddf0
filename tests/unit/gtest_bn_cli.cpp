// `coplan bn` and `coplan train` from the command line: output formats and exit codes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "tests/support/piped_run.hpp"

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;

const std::string kCliData = COPLAN_SOURCE_DIR "/tests/data/bn/";

using CliRun = coplan::testing_cli::PipedRun;

CliRun coplan(const std::string& args) {
  return coplan::testing_cli::run_piped(args);
}

TEST(BnCli, QueryPrintsATableByDefault) {
  CliRun r = coplan("bn query " + kCliData + "sprinkler.bif --evidence Grass=wet Rain");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("Rain\n  yes  0.3"), std::string::npos) << r.out;
}

TEST(BnCli, QueryJsonHasFullPrecision) {
  CliRun r = coplan("bn query " + kCliData +
                    "sprinkler.bif --format json --evidence Sprinkler=on Rain Grass");
  ASSERT_EQ(r.code, 0) << r.out;
  auto doc = nlohmann::json::parse(r.out);
  // P(Rain=yes | Sprinkler=on) = 0.2*0.01 / (0.2*0.01 + 0.8*0.4)
  EXPECT_DOUBLE_EQ(doc["Rain"]["yes"].get<double>(), 0.002 / (0.002 + 0.32));
  EXPECT_EQ(doc["Grass"].size(), 2u);
}

TEST(BnCli, InputErrorsExitWithOne) {
  CliRun value = coplan("bn query " + kCliData + "sprinkler.bif --evidence Rain=maybe Grass");
  EXPECT_EQ(value.code, 1);
  EXPECT_NE(value.out.find("no value 'maybe'"), std::string::npos) << value.out;
  CliRun node = coplan("bn query " + kCliData + "sprinkler.bif Wind");
  EXPECT_EQ(node.code, 1);
  EXPECT_NE(node.out.find("unknown node 'Wind'"), std::string::npos);
  CliRun bif = coplan("bn query " + kCliData + "missing_row.bif --all");
  EXPECT_EQ(bif.code, 1);
  EXPECT_NE(bif.out.find("missing_row.bif:12:1:"), std::string::npos) << bif.out;
}

TEST(BnCli, UsageAndMissingFilesExitWithTwo) {
  EXPECT_EQ(coplan("bn").code, 2);
  EXPECT_EQ(coplan("bn frobnicate x.bif").code, 2);
  EXPECT_EQ(coplan("bn query " + kCliData + "sprinkler.bif --format xml").code, 2);
  CliRun missing = coplan("bn query /nonexistent/net.bif --all");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("cannot read"), std::string::npos);
}

struct BnCliFiles : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("coplan_bn_cli_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(BnCliFiles, TaskFileNetworksAreQueriedWithTheirImports) {
  const std::string stool = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/stool.task";
  CliRun r = coplan(
      "bn query " + stool +
      " --bn Human --evidence ObjectId=CF,ObjectPosition=table,Effect=Got --format json Action");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["Action"]["Support"].get<double>(), 23.0 / 25.0, 1e-12);
  EXPECT_NEAR(j["Action"]["Act"].get<double>(), 2.0 / 25.0, 1e-12);
}

TEST_F(BnCliFiles, BrokenTaskFileIsAnInputError) {
  std::ofstream(dir / "x.task") << "task\n";
  CliRun r = coplan("bn query " + (dir / "x.task").string() + " --bn Human Action");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("x.task:"), std::string::npos) << r.out;
}

TEST_F(BnCliFiles, ExportWritesBifThatReadsBack) {
  const std::string out = (dir / "out.bif").string();
  ASSERT_EQ(coplan("bn export " + kCliData + "sprinkler.bif -o " + out).code, 0);
  CliRun r = coplan("bn query " + out + " --format json Grass");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_GT(nlohmann::json::parse(r.out)["Grass"]["wet"].get<double>(), 0.0);
}

TEST_F(BnCliFiles, TrainWritesAModelThatQueriesUse) {
  const std::string model = (dir / "learned.json").string();
  CliRun r =
      coplan("train " + kCliData + "sprinkler.bif " + kCliData + "sprinkler.csv --mle -o " + model);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("log-likelihood -"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(model));
  CliRun q =
      coplan("bn query " + kCliData + "sprinkler.bif --model " + model + " --format json Rain");
  ASSERT_EQ(q.code, 0) << q.out;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(q.out)["Rain"]["yes"].get<double>(), 1.0 / 3.0);
}

TEST_F(BnCliFiles, TrainRejectsBadRowsUnlessSkipped) {
  const std::string model = (dir / "learned.json").string();
  CliRun rejected =
      coplan("train " + kCliData + "sprinkler.bif " + kCliData + "sprinkler_bad.csv -o " + model);
  EXPECT_EQ(rejected.code, 1);
  EXPECT_NE(rejected.out.find("sprinkler_bad.csv:3:7:"), std::string::npos) << rejected.out;
  EXPECT_FALSE(fs::exists(model));
  CliRun skipped = coplan("train " + kCliData + "sprinkler.bif " + kCliData +
                          "sprinkler_bad.csv --skip-bad -o " + model);
  EXPECT_EQ(skipped.code, 0) << skipped.out;
  EXPECT_NE(skipped.out.find("sprinkler_bad.csv:5:"), std::string::npos) << skipped.out;
  EXPECT_NE(skipped.out.find("from 3 rows (2 skipped)"), std::string::npos) << skipped.out;
  EXPECT_EQ(coplan("train " + kCliData + "sprinkler.bif --bn other " + kCliData +
                   "sprinkler.csv -o " + model)
                .code,
            1);
  EXPECT_EQ(coplan("train " + kCliData + "sprinkler.bif").code, 2);
}

}  // namespace
