// The HTML report of a run (docs/report.md): a trace read back attempt by attempt, the page
// self-contained with a lane per agent and a bar per attempt, two runs compared, bad traces
// refused at their file and line (and never a crash, on generated damage), `coplan report` and
// `coplan run --report` as a user runs them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>

#include "runtime/report/html_report.hpp"
#include "runtime/report/run_record.hpp"
#include "tests/support/cli_fixture.hpp"
#include "tests/support/report_traces.hpp"

namespace coplan::report_tests {
namespace {

namespace fs = std::filesystem;
using testing_cli::slurp;
using testing_cli::spit;

const std::string kStool = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/";

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The timeline's SVG of a page.
std::string gantt(const std::string& html) {
  const std::size_t start = html.find("<svg id=\"gantt\"");
  return start == std::string::npos ? "" : html.substr(start, html.find("</svg>", start) - start);
}

// The header of a generated trace, for hand-written events after it.
std::string header() {
  std::string text = testing_report::generated_trace(10, 1).text;
  return text.substr(0, text.find('\n') + 1);
}

std::string summary_line(double makespan) {
  return "{\"t\":" + std::to_string(makespan) +
         ",\"event\":\"summary\",\"status\":\"completed\",\"makespan\":" +
         std::to_string(makespan) +
         ",\"utilisation\":{\"left_arm\":0.5},\"operators_done\":1,\"attempts\":3,"
         "\"failures\":1,\"retractions\":1,\"replans\":0,\"human_idle\":1}\n";
}

TEST(ReportRead, EachAttemptHasItsStartEndOutcomeAndMarks) {
  std::string text =
      header() +
      R"trace({"t":0,"event":"operator_started","op":0,"label":"get(left_arm, part0)","agents":["left_arm"],"attempt":1}
{"t":1.5,"event":"operator_failed","op":0,"label":"get(left_arm, part0)","attempt":1,"reason":"timeout","failures":1,"max_attempts":3}
{"t":1.5,"event":"operator_started","op":0,"label":"get(left_arm, part0)","agents":["left_arm"],"attempt":2,"variant":"GrabLeft"}
{"t":3,"event":"operator_succeeded","op":0,"label":"get(left_arm, part0)","attempt":2}
{"t":3.5,"event":"error_button","agent":"left_arm","op":0}
{"t":3.5,"event":"operator_retracted","op":0,"label":"get(left_arm, part0)","cause":0,"why":"reported wrong"}
{"t":4,"event":"operator_started","op":1,"label":"hand_over(left_arm, right_arm, part1)","agents":["left_arm","right_arm"],"attempt":1}
{"t":5,"event":"operator_cancelled","op":1,"label":"hand_over(left_arm, right_arm, part1)","why":"stop requested"}
{"t":5,"event":"replanned","op":1,"label":"x","task":"t(a)","reason":"r","dropped":1,"added":2}
)trace" +
      summary_line(5);
  std::string error;
  auto run = report::read_run(text, "t.jsonl", error);
  ASSERT_TRUE(run) << error;
  ASSERT_EQ(run->attempts.size(), 3u);
  const report::Attempt& first = run->attempts[0];
  EXPECT_EQ(first.start, 0);
  EXPECT_EQ(first.end, 1.5);
  EXPECT_EQ(first.outcome, report::Outcome::failed);
  EXPECT_EQ(first.reason, "timeout");
  EXPECT_EQ(first.line, 2u);
  EXPECT_EQ(first.end_line, 3u);
  const report::Attempt& second = run->attempts[1];
  EXPECT_EQ(second.attempt, 2);
  EXPECT_EQ(second.variant, "GrabLeft");
  EXPECT_EQ(second.outcome, report::Outcome::succeeded);
  EXPECT_TRUE(second.retracted);
  EXPECT_EQ(run->attempts[2].lanes, (std::vector<int>{0, 1}));
  EXPECT_EQ(run->attempts[2].outcome, report::Outcome::cancelled);
  std::vector<std::string> kinds;
  for (const auto& m : run->marks) kinds.push_back(report::to_string(m.kind));
  EXPECT_EQ(kinds, (std::vector<std::string>{"timeout", "error-button", "retraction", "replan"}));
  EXPECT_EQ(run->marks.back().lane, -1);
  EXPECT_EQ(run->summary.makespan, 5);

  const std::string html = report::html_report({*run});
  EXPECT_EQ(count(html, "<rect class=\"bar "), 4u);  // the hand-over is on two lanes
  EXPECT_NE(html.find("class=\"bar k"), std::string::npos);
  EXPECT_EQ(count(gantt(html), "<path class=\"mark timeout\""), 1u);
  EXPECT_EQ(count(gantt(html), "<path class=\"mark retraction\""), 1u);
  EXPECT_EQ(count(gantt(html), "<line class=\"mark replan\""), 1u);
  EXPECT_NE(html.find("data-start=\"1.5\" data-end=\"3\""), std::string::npos);
  EXPECT_NE(html.find(" succeeded retracted\""), std::string::npos);
}

TEST(ReportRead, BadTracesAreRefusedAtTheirLine) {
  const std::string good = header() + summary_line(1);
  std::string error;
  ASSERT_TRUE(report::read_run(good, "t.jsonl", error)) << error;
  struct Case {
    std::string text, message;
  } cases[] = {
      {"", "t.jsonl:1: empty file"},
      {"{\"format\":\"coplan-plan-graph\"}\n", "t.jsonl:1: the first line is not a run header"},
      {"hello\n", "t.jsonl:1:"},
      {header().substr(0, 60), "t.jsonl:1: the only line is cut short"},
      {header() + "{\"t\":1,\"event\":\"operator_sta", "t.jsonl:2: the last line is cut short"},
      {header() + "{\"t\":1,\"event\":\"note\",\"text\":\"a\"}\n",
       "t.jsonl:2: the trace ends "
       "without its summary line"},
      {header() + "not json\n" + summary_line(1), "t.jsonl:2: not a JSON event line"},
      {header() +
           "{\"t\":1,\"event\":\"operator_started\",\"op\":\"x\",\"label\":\"a\","
           "\"agents\":[],\"attempt\":1}\n" +
           summary_line(1),
       "t.jsonl:2: operator_started: 'op' must be a whole number"},
      {header() + "{\"t\":-1,\"event\":\"note\"}\n" + summary_line(1),
       "t.jsonl:2: note: 't' must be 0 or more seconds"},
      {header() + summary_line(1) + summary_line(1), "t.jsonl:3: summary after the summary"},
      {header() + "{\"t\":1,\"event\":\"no" + std::string(1, '\0') + "te\"}\n" + summary_line(1),
       "t.jsonl:2: a NUL byte"},
  };
  for (const Case& c : cases) {
    error.clear();
    EXPECT_FALSE(report::read_run(c.text, "t.jsonl", error)) << c.text;
    EXPECT_EQ(error.rfind(c.message, 0), 0u) << error << "\nfor: " << c.text;
  }
}

// Invariant: a damaged trace (cut anywhere, bytes changed, lines dropped or repeated) is either
// read, and then reported as a complete page, or refused with "FILE:LINE: " naming a line of
// the file; a trace cut before its end is always refused. Seeded; COPLAN_REPORT_CASES runs more.
TEST(ReportRead, GeneratedDamageIsReadOrRefusedAtALineNeverACrash) {
  const char* env = std::getenv("COPLAN_REPORT_CASES");
  const int cases = env ? std::atoi(env) : 300;
  const std::string good = testing_report::generated_trace(120, 7).text;
  const std::size_t lines = static_cast<std::size_t>(std::count(good.begin(), good.end(), '\n'));
  std::mt19937 rng(4242);
  const std::regex located("^t\\.jsonl:([0-9]+): .+");
  for (int c = 0; c < cases; ++c) {
    std::string text = good;
    const int how = c % 4;
    std::uniform_int_distribution<std::size_t> offset(0, good.size() - 2);
    if (how == 0) {
      text.resize(offset(rng));  // cut before the last newline
    } else if (how == 1) {
      for (int k = 0; k < 3; ++k) text[offset(rng)] = static_cast<char>(rng() % 256);
    } else {
      std::vector<std::string> split;
      std::istringstream in(good);
      for (std::string l; std::getline(in, l);) split.push_back(l + "\n");
      std::uniform_int_distribution<std::size_t> pick(0, split.size() - 1);
      const std::size_t at = pick(rng);
      if (how == 2) {
        split.erase(split.begin() + static_cast<long>(at));
      } else {
        split.insert(split.begin() + static_cast<long>(at), split[pick(rng)]);
      }
      text.clear();
      for (const auto& l : split) text += l;
    }
    std::string error;
    auto run = report::read_run(text, "t.jsonl", error);
    if (how == 0) {
      EXPECT_FALSE(run) << "case " << c << ": a cut trace was read";
    }
    if (run) {
      const std::string html = report::html_report({*run}, {false});
      EXPECT_EQ(html.substr(html.size() - 8), "</html>\n") << "case " << c;
      continue;
    }
    std::smatch m;
    ASSERT_TRUE(std::regex_match(error, m, located)) << "case " << c << ": " << error;
    const std::size_t line = std::stoul(m[1]);
    EXPECT_GE(line, 1u) << "case " << c;
    EXPECT_LE(line, lines + 1) << "case " << c << ": " << error;
  }
}

TEST(ReportHtml, AreportIsSelfContained) {
  std::string error;
  auto run = report::read_run(testing_report::generated_trace(300, 3).text, "g.jsonl", error);
  ASSERT_TRUE(run) << error;
  const std::string html = report::html_report({*run});
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  for (const char* external : {"<link", " src=", "@import", "url(http", "fetch(", "https://"}) {
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  }
  // The only address is SVG's namespace name, which nothing loads.
  std::string rest =
      std::regex_replace(html, std::regex("http://www\\.w3\\.org/[0-9]+/[a-z]+"), "");
  EXPECT_EQ(rest.find("http://"), std::string::npos);
  EXPECT_NE(html.find("<svg id=\"gantt\""), std::string::npos);
  EXPECT_NE(html.find("class=\"plan-graph\""), std::string::npos);
}

TEST(ReportHtml, ALargeRunIsCoarseAtFullZoomWithEveryAttemptInItsData) {
  const auto generated = testing_report::generated_trace(5000, 5);
  std::string error;
  auto run = report::read_run(generated.text, "big.jsonl", error);
  ASSERT_TRUE(run) << error;
  EXPECT_EQ(run->attempts.size(), generated.attempts);
  report::ReportOptions options;
  options.detail_limit = 100;
  const std::string html = report::html_report({*run}, options);
  EXPECT_EQ(count(html, "<rect class=\"bar "), 0u);
  EXPECT_GT(count(html, "<rect class=\"coarse\""), 0u);
  EXPECT_LE(count(html, "<rect class=\"coarse\""), 3 * 1000u);  // at most one per pixel
  const std::size_t data = html.find("id=\"timeline-data\">");
  ASSERT_NE(data, std::string::npos);
  auto j = nlohmann::json::parse(html.substr(data + 19, html.find("</script>", data) - data - 19));
  EXPECT_EQ(j["bars"].size(), generated.attempts);
  EXPECT_EQ(j["limit"], 100);
  options.detail_limit = 100000;
  EXPECT_EQ(count(report::html_report({*run}, options), "<rect class=\"bar "), generated.attempts);
}

TEST(ReportHtml, TwoRunsShareOneAxisWithTheMakespanDifference) {
  std::string error;
  auto a = report::read_run(testing_report::generated_trace(200, 1).text, "a.jsonl", error);
  auto b = report::read_run(testing_report::generated_trace(260, 2).text, "b.jsonl", error);
  ASSERT_TRUE(a && b) << error;
  const std::string html = report::html_report({*a, *b});
  const double d = b->summary.makespan - a->summary.makespan;
  char expected[64];
  std::snprintf(expected, sizeof expected, "Makespan difference (B − A): %s%g", d > 0 ? "+" : "",
                d);
  EXPECT_NE(html.find(std::string(expected).substr(0, 40)), std::string::npos) << expected;
  EXPECT_EQ(count(html, "<g class=\"lane"), a->lanes.size() + b->lanes.size());
  EXPECT_NE(html.find("data-run=\"1\""), std::string::npos);
  EXPECT_NE(html.find("A: a.jsonl"), std::string::npos);
  EXPECT_NE(html.find("B: b.jsonl"), std::string::npos);
}

class ReportCli : public testing_cli::CliTest {};

TEST_F(ReportCli, RunWritesTheReportOfItsTrace) {
  auto r =
      coplan("run " + kStool + "test2_case1.task --backend sim --quiet --faults " +
             std::string(COPLAN_SOURCE_DIR) + "/tests/scenario/case2_broken_frame.json" +
             " --trace " + (dir_ / "t.jsonl").string() + " --report " + (dir_ / "r.html").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = slurp(dir_ / "r.html");
  std::string error;
  auto run = report::read_run(slurp(dir_ / "t.jsonl"), (dir_ / "t.jsonl").string(), error);
  ASSERT_TRUE(run) << error;
  EXPECT_EQ(html, report::html_report({*run}));
  std::size_t drawn = 0;
  for (const auto& a : run->attempts) drawn += a.lanes.size();
  EXPECT_EQ(count(html, "<rect class=\"bar "), drawn);
  EXPECT_EQ(static_cast<long long>(run->attempts.size()), run->summary.attempts);
  EXPECT_GE(count(gantt(html), "<path class=\"mark retraction\""), 1u);
  EXPECT_GE(count(gantt(html), "<path class=\"mark failure\""), 1u);
  for (const char* agent : {"left_arm", "right_arm", "human"}) {
    EXPECT_NE(html.find("data-agent=\"" + std::string(agent) + "\""), std::string::npos);
  }
  // `coplan report` writes the same page from the trace file.
  r = coplan("report " + (dir_ / "t.jsonl").string() + " -o " + (dir_ / "again.html").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(dir_ / "again.html"), html);
}

TEST_F(ReportCli, BadInputIsAnErrorWithFileAndLine) {
  fs::path plan = dir_ / "plan.json";
  ASSERT_EQ(coplan("compile " + kStool + "test1_case1.task -o " + plan.string()).status, 0);
  auto r = coplan("report " + plan.string() + " -o " + (dir_ / "r.html").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(plan.string() + ":1: the first line is not a run header"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "r.html"));
  const std::string trace = testing_report::generated_trace(50, 1).text;
  fs::path cut = file("cut.jsonl", trace.substr(0, trace.size() - 30));
  r = coplan("report " + cut.string() + " -o " + (dir_ / "r.html").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cut.jsonl:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cut short"), std::string::npos) << r.err;
  r = coplan("report " + cut.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("-o REPORT.html"), std::string::npos) << r.err;
  r = coplan("report " + (dir_ / "missing.jsonl").string() + " -o x.html");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing.jsonl"), std::string::npos) << r.err;
}

TEST_F(ReportCli, TwoTracesAreCompared) {
  fs::path a = file("a.jsonl", testing_report::generated_trace(100, 1).text);
  fs::path b = file("b.jsonl", testing_report::generated_trace(140, 2).text);
  auto r =
      coplan("report " + a.string() + " " + b.string() + " -o " + (dir_ / "compare.html").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(slurp(dir_ / "compare.html").find("class=\"makespan-difference\""), std::string::npos);
}

}  // namespace
}  // namespace coplan::report_tests
