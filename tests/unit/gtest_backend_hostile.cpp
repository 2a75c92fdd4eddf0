// The process backend against programs that misbehave, and the pieces that keep `coplan run`
// bounded: message decoding (exact cases and a seeded randomized check of mutated messages), the
// event loop's saturated times, the time options' ranges, and real `coplan run`s of hostile
// programs (tests/data/executor/hostile_robot.sh) that must each end within their timeouts,
// write their trace and name what the program did.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "runtime/backends/process.hpp"
#include "runtime/executor/event_loop.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan_builder.hpp"
#include "tests/support/cli_fixture.hpp"
#include "tests/support/sanitizers.hpp"

namespace coplan::backends::hostile_test {

using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;
const std::string kHostile = kSource + "/tests/data/executor/hostile_robot.sh";
const std::string kPlanFile = kSource + "/tests/data/executor/two_arms.json";

exec::Plan small_plan() {
  exec::PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  b.op("get", {"left_arm"}, {"CF"}, 0.01, {}, {"holding(left_arm, CF)"});
  b.op("get", {"right_arm"}, {"LL"}, 0.01);
  b.op("hold", {"left_arm"}, {"CF"}, 0.01, {"holding(left_arm, CF)"});
  return b.build();
}

// ---- decoding: exact cases
// -----------------------------------------------------------------------

DecodedMessage decode(const std::string& line) {
  static const exec::Plan plan = small_plan();
  return decode_backend_message(line, plan);
}

void expect_rejected(const std::string& line, const std::string& field, const std::string& text) {
  DecodedMessage d = decode(line);
  EXPECT_FALSE(d) << line;
  EXPECT_EQ(d.field, field) << line << ": " << d.error;
  EXPECT_NE(d.error.find(text), std::string::npos) << line << ": " << d.error;
}

TEST(BackendDecode, TheDocumentedFeedbackMessageKeepsItsGivenValues) {
  DecodedMessage d = decode(
      R"({"type":"feedback","network":"robot","node":"Action","given":{"ObjectId":"CF","Effect":"Held"},"preferred":"HoldSide"})");
  ASSERT_TRUE(d) << d.error;
  const exec::WorldEvent& w = d.message->world;
  EXPECT_EQ(w.kind, exec::WorldKind::preference);
  EXPECT_EQ(w.network, "robot");
  EXPECT_EQ(w.node, "Action");
  EXPECT_EQ(w.value, "HoldSide");
  std::vector<std::pair<std::string, std::string>> given = {{"Effect", "Held"}, {"ObjectId", "CF"}};
  EXPECT_EQ(w.given, given);
}

TEST(BackendDecode, NumbersAreWholeAndInRange) {
  ASSERT_TRUE(decode(R"({"type":"done","op":2,"attempt":1,"ok":true})"));
  expect_rejected(R"({"type":"done","op":2.9,"attempt":1,"ok":true})", "op", "got 2.9");
  expect_rejected(R"({"type":"done","op":1.0,"attempt":1,"ok":true})", "op", "whole number");
  expect_rejected(R"({"type":"done","op":4294967297,"attempt":1,"ok":true})", "op", "0 to 2");
  expect_rejected(R"({"type":"done","op":3,"attempt":1,"ok":true})", "op", "from 0 to 2");
  expect_rejected(R"({"type":"done","op":-1,"attempt":1,"ok":true})", "op", "got -1");
  expect_rejected(R"({"type":"done","op":1,"attempt":0,"ok":true})", "attempt", "from 1");
  expect_rejected(R"({"type":"done","op":1,"attempt":18446744073709551615,"ok":true})", "attempt",
                  "from 1");
  expect_rejected(R"({"type":"done","op":1,"attempt":"1","ok":true})", "attempt", "got \"1\"");
  expect_rejected(R"({"type":"done","op":1,"attempt":1,"ok":1})", "ok", "true or false");
  expect_rejected(R"({"type":"done","op":1,"attempt":1})", "ok", "missing");
  expect_rejected(R"({"type":"done","op":1,"attempt":1,"ok":false,"reason":7})", "reason",
                  "must be a non-empty string");
}

TEST(BackendDecode, FieldsNameThingsOfThePlan) {
  ASSERT_TRUE(decode(R"({"type":"error_button","agent":"left_arm","op":0})"));
  ASSERT_TRUE(decode(R"({"type":"error_button","agent":"left_arm"})"));
  expect_rejected(R"({"type":"error_button","agent":"leg"})", "agent",
                  "an agent of the plan (left_arm, right_arm)");
  expect_rejected(R"({"type":"error_button","agent":"left_arm","op":9})", "op", "0 to 2");
  expect_rejected(R"({"type":"force","agent":"right_arm"})", "pattern", "missing");
  expect_rejected(R"({"type":"feedback","network":"robot","node":"Action","preferred":"X",)"
                  R"("given":{"ObjectId":null}})",
                  "given.ObjectId", "got null");
  expect_rejected(R"({"type":"feedback","network":"robot","node":"Action","preferred":"X",)"
                  R"("given":["ObjectId"]})",
                  "given", "an object");
  expect_rejected(R"J({"type":"answer","task":"bring(LL)"})J", "value", "missing");
  expect_rejected(R"({"type":"note"})", "text", "missing");
  expect_rejected(R"({"type":"ready","protocol":2})", "protocol", "1");
  expect_rejected(R"({"type":"launch"})", "type", "'type' is 'launch', not a message type");
  expect_rejected(R"({"op":1})", "type", "missing");
  expect_rejected("[1,2]", "line", "malformed");
  expect_rejected("this is not json", "line", "this is not json");
  expect_rejected("{\"type\":\"note\",\"text\":\"\xff\"}", "line", "\\xff");
  ASSERT_TRUE(decode(R"({"type":"ready"})"));
  ASSERT_TRUE(decode(R"({"type":"note","text":""})"));
}

TEST(BackendDecode, OperatorsAddedByReplanningCount) {
  exec::Plan plan = small_plan();
  EXPECT_FALSE(decode_backend_message(R"({"type":"done","op":5,"attempt":1,"ok":true})", plan));
  EXPECT_TRUE(decode_backend_message(R"({"type":"done","op":5,"attempt":1,"ok":true})", plan, 6));
}

// ---- decoding: mutated messages
// ------------------------------------------------------------------

// The invariant: decoding never throws or crashes; an accepted message has every field the
// executor uses in range; a rejected one names a field, and its error quotes that field.
TEST(BackendDecode, MutatedMessagesAreAcceptedInRangeOrRejectedByField) {
  const exec::Plan plan = small_plan();
  const std::vector<std::string> valid = {
      R"({"type":"ready","protocol":1})",
      R"({"type":"done","op":1,"attempt":2,"ok":false,"reason":"ik-failed"})",
      R"({"type":"done","op":0,"attempt":1,"ok":true})",
      R"({"type":"error_button","agent":"left_arm","op":0})",
      R"({"type":"force","agent":"right_arm","pattern":"release"})",
      R"({"type":"feedback","network":"robot","node":"Action","given":{"ObjectId":"CF","Effect":"Held"},"preferred":"HoldSide"})",
      R"J({"type":"answer","task":"bring(LL)","value":"Support"})J",
      R"({"type":"note","text":"camera recalibrated"})",
  };
  const std::vector<json> replacements = {
      json(nullptr),  json(true),       json(2.9),          json(-1),
      json(0),        json(3),          json(4294967297LL), json(18446744073709551615ULL),
      json(""),       json("left_arm"), json("x"),          json::array(),
      json::object(), json({{"a", 1}}), json(1e300),        json(INT_MAX),
      json(INT_MIN)};
  std::mt19937_64 rng(20261217);
  int accepted = 0, rejected = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string line = valid[rng() % valid.size()];
    json j = json::parse(line);
    switch (rng() % 6) {
      case 0: {  // a field gets another value
        auto it = j.begin();
        std::advance(it, static_cast<long>(rng() % j.size()));
        *it = replacements[rng() % replacements.size()];
        line = j.dump();
        break;
      }
      case 1: {  // a field goes missing
        auto it = j.begin();
        std::advance(it, static_cast<long>(rng() % j.size()));
        j.erase(it.key());
        line = j.dump();
        break;
      }
      case 2:  // a field is added
        j["f" + std::to_string(rng() % 4)] = replacements[rng() % replacements.size()];
        line = j.dump();
        break;
      case 3:  // cut short
        line.resize(rng() % line.size());
        break;
      case 4:  // a byte changed
        line[rng() % line.size()] = static_cast<char>(rng() % 256);
        break;
      default:  // a nested value changed
        if (j.contains("given")) j["given"]["Effect"] = replacements[rng() % replacements.size()];
        line = j.dump();
    }
    DecodedMessage d;
    ASSERT_NO_THROW(d = decode_backend_message(line, plan)) << line;
    if (d) {
      ++accepted;
      EXPECT_TRUE(d.field.empty() && d.error.empty()) << line;
      const BackendMessage& m = *d.message;
      if (m.kind == BackendMessage::Kind::done) {
        EXPECT_GE(m.op, 0) << line;
        EXPECT_LT(m.op, static_cast<int>(plan.ops.size())) << line;
        EXPECT_GE(m.attempt, 1) << line;
      } else if (m.kind == BackendMessage::Kind::ready) {
        EXPECT_EQ(m.protocol, kProcessProtocol) << line;
      } else {
        const exec::WorldEvent& w = m.world;
        if (w.kind == exec::WorldKind::error_button || w.kind == exec::WorldKind::force) {
          EXPECT_GE(plan.find_agent(w.agent), 0) << line;
        }
        if (w.kind == exec::WorldKind::error_button) {
          EXPECT_GE(w.op, -1) << line;
          EXPECT_LT(w.op, static_cast<int>(plan.ops.size())) << line;
        }
        if (w.kind == exec::WorldKind::force || w.kind == exec::WorldKind::preference ||
            w.kind == exec::WorldKind::answer) {
          EXPECT_FALSE(w.value.empty()) << line;
        }
        if (w.kind == exec::WorldKind::answer) {
          EXPECT_FALSE(w.task.empty()) << line;
        }
        if (w.kind == exec::WorldKind::preference) {
          EXPECT_FALSE(w.network.empty() || w.node.empty()) << line;
        }
        for (const auto& [node, value] : w.given) EXPECT_FALSE(value.empty()) << line;
      }
    } else {
      ++rejected;
      EXPECT_FALSE(d.field.empty()) << line;
      if (d.field != "line") {
        EXPECT_NE(d.error.find("'" + d.field.substr(0, d.field.find('.'))), std::string::npos)
            << line << ": " << d.error;
      }
      EXPECT_LE(d.error.size(), 400u) << d.error;
    }
  }
  EXPECT_GT(accepted, 300);
  EXPECT_GT(rejected, 1000);
}

// Shrunk from the randomized check: a "given" value that is not a string is named by its node.
TEST(BackendDecode, RegressionGivenValueThatIsNotAString) {
  expect_rejected(R"({"type":"feedback","network":"robot","node":"Action",)"
                  R"("given":{"ObjectId":"CF","Effect":2.9},"preferred":"HoldSide"})",
                  "given.Effect", "'given.Effect' must be a non-empty string");
}

// ---- the event loop's times
// ----------------------------------------------------------------------

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / 1e9;
}

TEST(EventLoopTimes, AdditionSaturates) {
  EXPECT_EQ(exec::saturating_add(5, 7), 12);
  EXPECT_EQ(exec::saturating_add(5, -7), 0);
  EXPECT_EQ(exec::saturating_add(1, LLONG_MAX), exec::kLatest);
  EXPECT_EQ(exec::saturating_add(LLONG_MAX, LLONG_MAX), exec::kLatest);
  EXPECT_EQ(exec::saturating_add(LLONG_MIN, LLONG_MIN), 0);
}

TEST(EventLoopTimes, AFarTimerOnTheRealClockIsWaitedForNotSpunOn) {
  for (exec::Micros far :
       {exec::Micros{10'000'000'000'000'000}, exec::Micros{LLONG_MAX}, exec::kLatest}) {
    exec::EventLoop loop(exec::ClockMode::real_time);
    exec::TimerId id = loop.post_after(far, exec::completion(0, 1, true));
    EXPECT_EQ(id.at, exec::kLatest);
    std::thread poster([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      loop.post(exec::completion(1, 1, true));
    });
    double cpu = thread_cpu_seconds();
    std::optional<exec::Event> e = loop.next();
    cpu = thread_cpu_seconds() - cpu;
    poster.join();
    ASSERT_TRUE(e);
    EXPECT_EQ(e->op, 1);
    EXPECT_LT(cpu, 0.1) << "next() spun for " << cpu << " s of CPU";
    loop.cancel(id);
    EXPECT_FALSE(loop.has_timers());
  }
}

TEST(EventLoopTimes, AFarTimerOnTheVirtualClockComesLast) {
  exec::EventLoop loop(exec::ClockMode::virtual_time);
  loop.post_after(LLONG_MAX, exec::completion(0, 1, true));
  loop.post_at(-5, exec::completion(1, 1, true));
  loop.post_after(LLONG_MIN, exec::completion(2, 1, true));
  EXPECT_EQ(loop.next()->op, 1);
  EXPECT_EQ(loop.next()->op, 2);
  EXPECT_EQ(loop.now(), 0);
  EXPECT_EQ(loop.next()->op, 0);
  EXPECT_EQ(loop.now(), exec::kLatest);
  loop.post_after(LLONG_MAX, exec::completion(3, 1, true));  // now + delay saturates
  EXPECT_EQ(loop.next()->op, 3);
  EXPECT_EQ(loop.now(), exec::kLatest);
}

// ---- the backend in process: handshake and messages
// -----------------------------------------------

struct InProcessRun {
  exec::RunResult result;
  std::string trace;
  double seconds = 0;
};

InProcessRun run_program(const std::string& command, ProcessOptions options = {},
                         exec::Micros min_timeout = 5'000'000) {
  auto t0 = std::chrono::steady_clock::now();
  exec::EventLoop loop(exec::ClockMode::real_time);
  exec::Plan plan = small_plan();
  ProcessBackend backend(command, options);
  EXPECT_EQ(backend.open(loop, plan), "");
  exec::Trace trace;
  exec::ExecutorOptions eo;
  eo.min_timeout = min_timeout;
  exec::Executor executor(plan, backend, loop, trace, eo);
  InProcessRun r;
  r.result = executor.run();
  backend.close();
  r.trace = trace.text();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// A program given as shell text: `script` runs after the ready message.
std::string program(const std::string& script, bool ready = true) {
  std::string path = ::testing::TempDir() + "coplan_hostile_" + std::to_string(getpid()) + "_" +
                     std::to_string(std::hash<std::string>{}(script)) + ".sh";
  std::ofstream(path) << "#!/bin/sh\n"
                      << (ready ? "echo '{\"type\":\"ready\"}'\n" : "") << script << "\n";
  return "sh " + path;
}

TEST(BackendProcessHostile, FeedbackFromTheDocsReachesTheExecutor) {
  std::string feedback =
      R"({"type":"feedback","network":"robot","node":"Action","given":{"ObjectId":"CF","Effect":"Held"},"preferred":"HoldSide"})";
  InProcessRun r = run_program(program(
      "echo '" + feedback +
      "'\nwhile read -r l; do case \"$l\" in *start*) "
      "op=$(echo \"$l\" | sed -E 's/.*\"op\":([0-9]+).*/\\1/'); "
      "echo \"{\\\"type\\\":\\\"done\\\",\\\"op\\\":$op,\\\"attempt\\\":1,\\\"ok\\\":true}\";; "
      "*shutdown*) exit 0;; esac; done"));
  EXPECT_EQ(r.result.status, exec::RunStatus::completed) << r.result.report << "\n" << r.trace;
  EXPECT_EQ(r.trace.find("backend_lost"), std::string::npos) << r.trace;
  EXPECT_NE(r.trace.find("\"feedback\""), std::string::npos) << r.trace;
}

TEST(BackendProcessHostile, AMessageBeforeReadyIsAnError) {
  InProcessRun r = run_program(program("echo '{\"type\":\"note\",\"text\":\"hi\"}'; cat", false));
  EXPECT_EQ(r.result.status, exec::RunStatus::failed);
  EXPECT_NE(r.trace.find("message 1: expected {\\\"type\\\":\\\"ready\\\"} first"),
            std::string::npos)
      << r.trace;
}

TEST(BackendProcessHostile, ABadFieldNamesTheMessageAndTheField) {
  InProcessRun r = run_program(
      program("read -r l; echo '{\"type\":\"done\",\"op\":2.9,\"attempt\":1,\"ok\":true}'; cat"));
  EXPECT_EQ(r.result.status, exec::RunStatus::failed);
  EXPECT_NE(r.trace.find("process backend: message 2: 'op' must be an operator id"),
            std::string::npos)
      << r.trace;
}

TEST(BackendProcessHostile, ANonexistentProgramIsLostBeforeReady) {
  InProcessRun r = run_program("/nonexistent/robot");
  EXPECT_EQ(r.result.status, exec::RunStatus::failed);
  EXPECT_NE(r.trace.find("exited with status 127 before it said"), std::string::npos) << r.trace;
  EXPECT_LT(r.seconds, 5 * coplan::testing_support::kSlowdown);
}

TEST(BackendProcessHostile, CloseKillsAStubbornProgramAndItsChildrenAfterTheGrace) {
  ProcessOptions o;
  o.kill_grace = 300'000;
  std::string pidfile = ::testing::TempDir() + "coplan_hostile_child_" + std::to_string(getpid());
  // A child in the background, then the program, which ignores shutdown and SIGTERM.
  ProcessBackend backend("sleep 60 & echo $! > " + pidfile + "; exec " + kHostile + " stubborn", o);
  exec::EventLoop loop(exec::ClockMode::real_time);
  exec::Plan plan = small_plan();
  ASSERT_EQ(backend.open(loop, plan), "");
  auto t0 = std::chrono::steady_clock::now();
  backend.close();
  double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(took, 0.25);
  EXPECT_LT(took, 2.0);
  std::ifstream in(pidfile);
  pid_t child = 0;
  in >> child;
  ASSERT_GT(child, 0);
  // The child was in the program's process group and is gone (reaped by init at some point:
  // allow it a moment).
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    gone = kill(child, 0) != 0;
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(gone) << "child " << child << " survived";
  std::remove(pidfile.c_str());
}

}  // namespace coplan::backends::hostile_test

// ---- `coplan run` with hostile programs
// ------------------------------------------------------------

namespace hostile_cli_test {

using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;
using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;
const std::string kHostile = kSource + "/tests/data/executor/hostile_robot.sh";
const std::string kPlanFile = kSource + "/tests/data/executor/two_arms.json";

class HostileRun : public coplan::testing_cli::CliTest {
 protected:
  struct Run {
    Result r;
    double seconds = 0;
    std::vector<json> trace;
    std::string lost;  // the backend_lost message, if any
  };

  Run run(const std::string& mode, const std::string& extra = "", double ready_timeout = 1,
          double min_timeout = 1) {
    Run out;
    std::string trace = (dir_ / "t.jsonl").string();
    auto t0 = std::chrono::steady_clock::now();
    out.r = coplan("run " + kPlanFile + " --backend process --process '" + kHostile + " " + mode +
                   "' --trace " + trace + " --min-timeout " + std::to_string(min_timeout) +
                   " --process-ready-timeout " + std::to_string(ready_timeout) +
                   " --process-grace 0.3 " + extra);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::istringstream in(slurp(trace));
    for (std::string l; std::getline(in, l);) {
      EXPECT_TRUE(json::accept(l)) << l;
      if (!json::accept(l)) continue;
      out.trace.push_back(json::parse(l));
      if (out.trace.back()["event"] == "backend_lost")
        out.lost = out.trace.back()["message"].get<std::string>();
    }
    return out;
  }

  // Bounded, failed, traced to its summary, and the loss named as `what`, in the trace and on
  // the terminal.
  void expect_lost(const Run& run, const std::string& what, double seconds = 10) {
    EXPECT_LT(run.seconds, seconds * coplan::testing_support::kSlowdown) << run.r.out << run.r.err;
    EXPECT_EQ(run.r.status, 1) << run.r.out << run.r.err;
    ASSERT_GE(run.trace.size(), 2u) << run.r.out << run.r.err;
    EXPECT_EQ(run.trace.front()["event"], "run");
    EXPECT_EQ(run.trace.back()["event"], "summary");
    EXPECT_EQ(run.lost.rfind("process backend: ", 0), 0u) << run.lost;
    EXPECT_NE(run.lost.find(what), std::string::npos) << run.lost;
    EXPECT_NE(run.r.out.find(what), std::string::npos) << run.r.out;
  }
};

TEST_F(HostileRun, ClosesStdoutButKeepsRunning) {
  expect_lost(run("close-stdout"), "the process closed its stdout but is still running");
}

TEST_F(HostileRun, ExitsLeavingAChildThatHoldsStdout) {
  expect_lost(run("orphan"), "exited with status 0; a process it started still holds its stdout");
}

TEST_F(HostileRun, StopsReadingStdinWhileTheExecutorFloodsIt) {
  expect_lost(run("no-read", "--max-attempts 40000 --quiet"),
              "the process does not read its stdin");
}

TEST_F(HostileRun, IsKilledMidRun) {
  expect_lost(run("crash"), "the process was killed by signal 9");
}

TEST_F(HostileRun, WritesHalfAMessageAndExits) {
  expect_lost(run("partial"),
              "exited with status 0, after an unfinished message of 20 bytes (no newline): "
              "{\"type\":\"done\",\"op\":");
}

TEST_F(HostileRun, ExitsEarly) {
  expect_lost(run("early-exit"), "the process exited with status 0");
}

TEST_F(HostileRun, WritesA64MiBLine) {
  expect_lost(run("huge-line"), "message 2: longer than 1048576 bytes");
}

TEST_F(HostileRun, NeverSaysReady) {
  Run r = run("never-ready");
  expect_lost(r, "the process did not say {\"type\":\"ready\"} within 1 s");
  EXPECT_GE(r.seconds, 1.0);
}

TEST_F(HostileRun, ASlowStartIsWaitedFor) {
  // The operators' timeouts are not what this is about: the backend answers at once once
  // ready, also in a sanitizer build on a loaded machine.
  Run r = run("slow-ready", "", 5, 2 * coplan::testing_support::kSlowdown);
  EXPECT_EQ(r.r.status, 0) << r.r.out << r.r.err;
  EXPECT_TRUE(r.lost.empty()) << r.lost;
  EXPECT_LT(r.seconds, 10 * coplan::testing_support::kSlowdown);
}

// Waits until `parent` has started a child process (coplan has set up its Ctrl-C handling by
// the time it starts the backend), for at most `seconds`.
bool wait_for_child(pid_t parent, double seconds) {
  auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
      std::ifstream stat(entry.path() / "stat");
      std::string line;
      if (!std::getline(stat, line)) continue;
      auto close = line.rfind(')');
      if (close == std::string::npos) continue;
      std::istringstream rest(line.substr(close + 2));
      char state = 0;
      pid_t ppid = 0;
      if (rest >> state >> ppid && ppid == parent) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST_F(HostileRun, CtrlCIsObeyedWhileWaitingForReady) {
  std::string trace = (dir_ / "t.jsonl").string();
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::string process = kHostile + " never-ready";
    execl(COPLAN_BINARY, COPLAN_BINARY, "run", kPlanFile.c_str(), "--backend", "process",
          "--process", process.c_str(), "--process-ready-timeout", "30", "--trace", trace.c_str(),
          "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  // A Ctrl-C before coplan has started is the shell's default (the process ends at once); this
  // one comes while it waits for the backend's ready line.
  ASSERT_TRUE(wait_for_child(pid, 10 * coplan::testing_support::kSlowdown));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(took, 5);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  std::string text = slurp(trace);
  EXPECT_NE(text.find("\"status\":\"interrupted\""), std::string::npos) << text;
}

TEST_F(HostileRun, CtrlCIsObeyedWhileTheProgramSaysNothing) {
  std::string trace = (dir_ / "t.jsonl").string();
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::string process = kHostile + " silent";
    execl(COPLAN_BINARY, COPLAN_BINARY, "run", kPlanFile.c_str(), "--backend", "process",
          "--process", process.c_str(), "--min-timeout", "100", "--trace", trace.c_str(), "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_TRUE(wait_for_child(pid, 10 * coplan::testing_support::kSlowdown));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(took, 5);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  std::string text = slurp(trace);
  EXPECT_NE(text.find("\"status\":\"interrupted\""), std::string::npos) << text;
}

TEST_F(HostileRun, TimeOptionsOutOfRangeAreUsageErrors) {
  struct Case {
    const char* args;
    const char* message;
  };
  for (Case c : {Case{"--min-timeout 1e10", "--min-timeout takes seconds from 0 to 10000000"},
                 Case{"--min-timeout nan", "got 'nan'"}, Case{"--min-timeout -1", "got '-1'"},
                 Case{"--min-timeout 2s", "got '2s'"},
                 Case{"--timeout-factor 1e300", "--timeout-factor takes a factor from 0 to 1000"},
                 Case{"--timeout-factor inf", "got 'inf'"},
                 Case{"--process-ready-timeout 0", "--process-ready-timeout takes seconds"},
                 Case{"--process-grace 1e9", "--process-grace takes seconds from 0 to 3600"}}) {
    auto t0 = std::chrono::steady_clock::now();
    Result r = coplan("run " + kPlanFile + " --clock real " + c.args);
    double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_LT(took, 5) << c.args;
  }
}

}  // namespace hostile_cli_test
