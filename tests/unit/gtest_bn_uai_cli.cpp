// `coplan bn convert` between BIF and UAI, `coplan bn query` on .uai files and with UAI evidence,
// and `--all` answered by one junction tree: the same posteriors as one query per node.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "tests/support/piped_run.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kData = COPLAN_SOURCE_DIR "/tests/data/bn/";

coplan::testing_cli::PipedRun coplan(const std::string& args) {
  return coplan::testing_cli::run_piped(args);
}

struct BnUaiCli : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("coplan_bn_uai_cli_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

TEST_F(BnUaiCli, ConvertToUaiAndBackKeepsThePosteriors) {
  ASSERT_EQ(coplan("bn convert " + kData + "sprinkler.bif -o " + path("s.uai")).code, 0);
  ASSERT_EQ(coplan("bn convert " + path("s.uai") + " -o " + path("s.bif")).code, 0);
  // Rain = X0, Sprinkler = X1, Grass = X2; values by index.
  auto from_bif =
      coplan("bn query " + kData + "sprinkler.bif --evidence Grass=wet --format json Rain");
  auto from_uai = coplan("bn query " + path("s.uai") + " --evidence X2=0 --format json X0");
  auto back = coplan("bn query " + path("s.bif") + " --evidence X2=0 --format json X0");
  ASSERT_EQ(from_bif.code, 0) << from_bif.out;
  ASSERT_EQ(from_uai.code, 0) << from_uai.out;
  ASSERT_EQ(back.code, 0) << back.out;
  const double want = nlohmann::json::parse(from_bif.out)["Rain"]["yes"].get<double>();
  EXPECT_EQ(nlohmann::json::parse(from_uai.out)["X0"]["0"].get<double>(), want);
  EXPECT_EQ(nlohmann::json::parse(back.out)["X0"]["0"].get<double>(), want);
}

TEST_F(BnUaiCli, EvidenceFilesAndTheirErrors) {
  ASSERT_EQ(coplan("bn convert " + kData + "sprinkler.bif -o " + path("s.uai")).code, 0);
  std::ofstream(path("s.uai.evid")) << "1 2 0\n";
  auto r =
      coplan("bn query " + path("s.uai") + " --evid " + path("s.uai.evid") + " --format json X0");
  ASSERT_EQ(r.code, 0) << r.out;
  auto named = coplan("bn query " + kData + "sprinkler.bif --evid " + path("s.uai.evid") +
                      " --format json Rain");
  ASSERT_EQ(named.code, 0) << named.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["X0"]["0"],
            nlohmann::json::parse(named.out)["Rain"]["yes"]);
  std::ofstream(path("bad.evid")) << "1 2 7\n";
  auto bad = coplan("bn query " + path("s.uai") + " --evid " + path("bad.evid") + " X0");
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find("bad.evid:1:5: variable 2 has no value 7 (its values: 0 to 1)"),
            std::string::npos)
      << bad.out;
  auto clash =
      coplan("bn query " + path("s.uai") + " --evidence X2=1 --evid " + path("s.uai.evid") + " X0");
  EXPECT_EQ(clash.code, 1) << clash.out;
  auto missing = coplan("bn query " + path("s.uai") + " --evid " + path("none.evid") + " X0");
  EXPECT_EQ(missing.code, 2) << missing.out;
}

TEST_F(BnUaiCli, BadUaiFilesAreLocatedInputErrors) {
  std::ofstream(path("bad.uai")) << "BAYES\n1\n2\n1\n1 0\n2\n0.5 0.4\n";
  auto r = coplan("bn query " + path("bad.uai") + " X0");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("bad.uai:7:1: row 0 of function 0 sums to 0.9, not 1"), std::string::npos)
      << r.out;
  std::ofstream(path("m.uai")) << "MARKOV\n1\n2\n1\n1 0\n2\n1 1\n";
  EXPECT_EQ(coplan("bn query " + path("m.uai") + " X0").code, 1);
}

TEST_F(BnUaiCli, ConvertNeedsAnOutputOfAKnownFormat) {
  EXPECT_EQ(coplan("bn convert " + kData + "sprinkler.bif").code, 2);
  EXPECT_EQ(coplan("bn convert " + kData + "sprinkler.bif -o " + path("x.txt")).code, 2);
  EXPECT_FALSE(fs::exists(path("x.txt")));
}

TEST_F(BnUaiCli, AllPosteriorsFromOneTreeEqualOneQueryPerNode) {
  const std::string alarm = COPLAN_SOURCE_DIR "/../shared/data/bif/alarm.bif";
  const std::string net = fs::exists(alarm) ? alarm : kData + "sprinkler.bif";
  auto all = coplan("bn query " + net + " --all --format json");
  ASSERT_EQ(all.code, 0) << all.out;
  const auto everything = nlohmann::json::parse(all.out.substr(all.out.find('{')));
  int checked = 0;
  for (auto& [node, want] : everything.items()) {
    if (++checked > 6) break;
    auto one = coplan("bn query " + net + " --format json " + node);
    ASSERT_EQ(one.code, 0) << one.out;
    const auto got = nlohmann::json::parse(one.out.substr(one.out.find('{')))[node];
    for (auto& [value, p] : want.items())
      EXPECT_NEAR(got[value].get<double>(), p.get<double>(), 1e-6) << node << " = " << value;
  }
  EXPECT_GT(checked, 1);
}

}  // namespace
