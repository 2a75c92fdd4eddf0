// `coplan replay` on a trace with a NUL byte. The JSON library reads NUL as the end of its
// input, so a header cut by one would be read as a shorter header and the rest dropped.
// Invariant: replay refuses a trace with a NUL anywhere, at its line and column, and never
// replays it; without the NUL the same trace replays identically.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "runtime/session/session.hpp"
#include "tests/support/cli_fixture.hpp"

namespace replay_nul_test {

using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;

const std::string kPlan =
    std::string(COPLAN_SOURCE_DIR) + "/tests/data/executor/stool_test2_case1.json";

class ReplayNul : public coplan::testing_cli::CliTest {};

TEST_F(ReplayNul, ATraceWithANulAnywhereIsRefusedAtItsPlace) {
  std::string trace = (dir_ / "t.jsonl").string();
  ASSERT_EQ(coplan("run " + kPlan + " --quiet --trace " + trace).status, 0);
  const std::string text = slurp(trace);
  ASSERT_EQ(coplan("replay " + trace).status, 0);
  std::mt19937 rng(20261218);
  for (int i = 0; i < 12; ++i) {
    // Half of the cases in the header, where the JSON library would stop reading.
    std::size_t header = text.find('\n');
    std::size_t at =
        std::uniform_int_distribution<std::size_t>(0, i % 2 ? header : text.size() - 1)(rng);
    std::string bad = text;
    bad.insert(bad.begin() + static_cast<std::ptrdiff_t>(at), '\0');
    std::size_t line = 1, column = 1;
    for (std::size_t k = 0; k < at; ++k) {
      if (text[k] == '\n') {
        ++line, column = 1;
      } else if ((static_cast<unsigned char>(text[k]) & 0xC0) != 0x80) {
        ++column;
      }
    }
    std::string name = (dir_ / ("bad" + std::to_string(i) + ".jsonl")).string();
    file("bad" + std::to_string(i) + ".jsonl", bad);
    Result r = coplan("replay " + name);
    EXPECT_EQ(r.status, 1) << "NUL at " << at << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(name + ":" + std::to_string(line) + ":" + std::to_string(column) +
                         ": error: a NUL byte"),
              std::string::npos)
        << "NUL at " << at << ": " << r.err;
    EXPECT_EQ(r.out.find("identical"), std::string::npos) << r.out;
  }
}

TEST(ReplayNulHeader, TheHeaderReaderRefusesANul) {
  std::string error;
  std::string header = std::string(R"({"event":"run"})") + '\0' + "junk";
  EXPECT_FALSE(coplan::session::config_from_line(header, error));
  EXPECT_NE(error.find("NUL"), std::string::npos) << error;
  EXPECT_NE(error.find("column 16"), std::string::npos) << error;
}

}  // namespace replay_nul_test
