// `coplan run`'s whole-number options: --seed and --max-attempts take decimal digits only, in
// range; anything else is a usage error (exit 2) naming the option, before anything runs.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "tests/support/cli_fixture.hpp"

namespace run_options_cli_test {

const std::string kTask = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/test1_case1.task";

class RunWholeOptions : public coplan::testing_cli::CliTest {};

TEST_F(RunWholeOptions, TrailingCharactersSignsAndFractionsAreRefused) {
  for (const char* bad : {"3abc", "-1", "2.5", "1e3", "", " 4", "0x10", "18446744073709551616"}) {
    auto r = coplan("run " + kTask + " --quiet --seed '" + std::string(bad) + "'");
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find("--seed takes a whole number from 0 to 18446744073709551615"),
              std::string::npos)
        << bad << "\n"
        << r.err;
  }
  for (const char* bad : {"1000001", "3x", "-2"}) {
    auto r = coplan("run " + kTask + " --quiet --max-attempts '" + std::string(bad) + "'");
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find("--max-attempts takes a whole number from 0 to 1000000"),
              std::string::npos)
        << bad << "\n"
        << r.err;
  }
}

TEST_F(RunWholeOptions, TheLargestValuesAreAccepted) {
  auto r = coplan("run " + kTask + " --quiet --seed 18446744073709551615 --max-attempts 1000000");
  EXPECT_EQ(r.status, 0) << r.err;
}

// Random texts: digits-only texts in range run; every other text is refused with exit 2.
TEST_F(RunWholeOptions, RandomTextsAreRunOrRefused) {
  std::mt19937 rng(20261217);
  const std::string alphabet = "0123456789+-.eax ";
  for (int i = 0; i < 40; ++i) {
    std::string text;
    for (int n = 1 + static_cast<int>(rng() % 4); n > 0; --n)
      text += alphabet[rng() % alphabet.size()];
    bool whole = text.find_first_not_of("0123456789") == std::string::npos;
    bool in_range = whole && std::stoul(text) <= 1000000;
    auto r = coplan("run " + kTask + " --quiet --max-attempts '" + text + "'");
    EXPECT_EQ(r.status, in_range ? 0 : 2) << "'" << text << "'\n" << r.err;
  }
}

}  // namespace run_options_cli_test
