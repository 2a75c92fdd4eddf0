// `coplan bn query` on input that used to be accepted silently or to crash: empty networks, a
// query without nodes, unknown evidence, oversized tables and oversized eliminations.
#include <gtest/gtest.h>

#include "tests/support/piped_run.hpp"

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace bn_input_cli {
namespace {

namespace fs = std::filesystem;

const std::string kData = COPLAN_SOURCE_DIR "/tests/data/bn/";

using CliRun = coplan::testing_cli::PipedRun;

CliRun coplan(const std::string& args) {
  return coplan::testing_cli::run_piped(args);
}

bool has(const CliRun& r, const std::string& text) {
  return r.out.find(text) != std::string::npos;
}

struct BnInputCli : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("coplan_bn_input_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream((dir / name).string()) << text;
    return (dir / name).string();
  }
};

TEST_F(BnInputCli, EmptyFileAndEmptyNetworkAreErrors) {
  const std::string empty = write("empty.bif", "");
  CliRun r = coplan("bn query " + empty + " --all");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r, "empty.bif:1:1: the file declares no variables")) << r.out;
  EXPECT_FALSE(has(r, "{}")) << r.out;
  const std::string braces = write("braces.bif", "network x {}\n");
  r = coplan("bn query " + braces + " --all --format json");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r, "braces.bif:1:1: network 'x' declares no variables")) << r.out;
}

TEST_F(BnInputCli, AQueryNamesItsNodesOrAll) {
  CliRun none = coplan("bn query " + kData + "sprinkler.bif");
  EXPECT_EQ(none.code, 2) << none.out;
  EXPECT_TRUE(has(none, "missing NODE")) << none.out;
  EXPECT_TRUE(has(none, "--all")) << none.out;
  CliRun all = coplan("bn query " + kData + "sprinkler.bif --all --format json");
  EXPECT_EQ(all.code, 0) << all.out;
  EXPECT_TRUE(has(all, "\"Grass\"")) << all.out;
  EXPECT_TRUE(has(all, "\"Rain\"")) << all.out;
  EXPECT_EQ(coplan("bn query " + kData + "sprinkler.bif --all Rain").code, 2);
  EXPECT_EQ(coplan("bn query " + kData + "sprinkler.bif ''").code, 2);
  CliRun empty_evidence = coplan("bn query " + kData + "sprinkler.bif --evidence '' Rain");
  EXPECT_EQ(empty_evidence.code, 2) << empty_evidence.out;
  EXPECT_TRUE(has(empty_evidence, "--evidence needs NODE=VALUE")) << empty_evidence.out;
}

TEST_F(BnInputCli, UnknownEvidenceAndQueryNodesListWhatExists) {
  CliRun node = coplan("bn query " + kData + "sprinkler.bif --evidence a=x Rain");
  EXPECT_EQ(node.code, 1) << node.out;
  EXPECT_TRUE(has(node, "unknown node 'a' (the network's nodes: Rain, Sprinkler, Grass)"))
      << node.out;
  CliRun value = coplan("bn query " + kData + "sprinkler.bif --evidence Rain=x Grass");
  EXPECT_EQ(value.code, 1) << value.out;
  EXPECT_TRUE(has(value, "node 'Rain' has no value 'x' (its values: yes, no)")) << value.out;
  CliRun query = coplan("bn query " + kData + "sprinkler.bif Wind");
  EXPECT_EQ(query.code, 1) << query.out;
  EXPECT_TRUE(has(query, "query: unknown node 'Wind' (the network's nodes:")) << query.out;
}

TEST_F(BnInputCli, OversizedTablesAreLocatedErrors) {
  CliRun r = coplan("bn query " + kData + "thirty_parents.bif C");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r, "thirty_parents.bif:65:1: the table of 'C' would have 2147483648 (2^31)"))
      << r.out;
}

TEST_F(BnInputCli, OversizedEliminationIsAnErrorNamingTheFactor) {
  // 26 roots and one observed child per pair of roots: small tables, a 2^26-entry elimination.
  std::string text = "network pairs {\n}\n";
  std::string evidence;
  for (int i = 0; i < 26; ++i) {
    text += "variable R" + std::to_string(i) + " { type discrete [ 2 ] { a, b }; }\n";
    text += "probability ( R" + std::to_string(i) + " ) { table 0.5, 0.5; }\n";
  }
  for (int i = 0; i < 26; ++i) {
    for (int j = i + 1; j < 26; ++j) {
      const std::string c = "C" + std::to_string(i) + "_" + std::to_string(j);
      text += "variable " + c + " { type discrete [ 2 ] { y, n }; }\n";
      text += "probability ( " + c + " | R" + std::to_string(i) + ", R" + std::to_string(j) +
              " ) { (a, a) 0.9, 0.1; (a, b) 0.4, 0.6; (b, a) 0.3, 0.7; (b, b) 0.2, 0.8; }\n";
      evidence += (evidence.empty() ? "" : ",") + c + "=y";
    }
  }
  const std::string file = write("pairs.bif", text);
  CliRun r = coplan("bn query " + file + " --evidence " + evidence + " R0");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r, "intermediate factor of 67108864 (2^26) entries")) << r.out;
  EXPECT_TRUE(has(r, "over the limit of 16777216 (2^24)")) << r.out;
  CliRun prior = coplan("bn query " + file + " R0");
  EXPECT_EQ(prior.code, 0) << prior.out;
}

}  // namespace
}  // namespace bn_input_cli
