// `coplan run`: executes a plan on a backend and writes the trace (docs/runtime.md).
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>
#include <tuple>

#include "compiler/diagnostics/render.hpp"
#include "runtime/session/session.hpp"
#include "runtime/backends/terminal_human.hpp"
#include "runtime/executor/file_io.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/planner/progress.hpp"
#include "runtime/report/html_report.hpp"
#include "runtime/sim/backend.hpp"
#include "tools/coplan/options.hpp"
#include "tools/coplan/run_checks.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage =
    "coplan run (PLAN.json | DOMAIN PROBLEM) [--backend scripted|process|sim] [--process CMD] "
    "[--seed N] [--faults F] [--trace OUT.jsonl] [--report OUT.html] [--clock virtual|real] "
    "[--on-exhausted fail|replan] [--timeout-factor X] [--min-timeout SECONDS] "
    "[--max-attempts N] [--models DIR] [--plans N] [--human scripted|terminal] "
    "[--process-ready-timeout SECONDS] [--process-grace SECONDS] [--time-limit SECONDS] [--quiet]";

// The ranges of the time options: an operator's timeout is at most its duration (at most 1e7 s,
// docs/plan-graph.md) times the factor, or the minimum.
constexpr double kMaxTimeoutFactor = 1000;
constexpr double kMaxSeconds = 1e7;
constexpr double kMaxProcessSeconds = 3600;
// --max-attempts overrides every operator's own limit (1 to 1000 in a task file); the larger
// bound lets a run retry far more often, which the executor's saturating clock can hold.
constexpr std::uint64_t kMaxAttemptsOverride = 1'000'000;

const Command kRun{"run", "", kUsage, nullptr};

// SIGINT is blocked in every thread and taken by one thread with sigwait, which asks the
// executor to stop; the run then cancels what is running and the trace is still written. A
// SIGINT before the executor exists (a process backend starting up) stops the wait for its ready
// message and stops the executor as soon as it is attached, so that Ctrl-C is always obeyed.
class InterruptGuard {
 public:
  InterruptGuard() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    pthread_sigmask(SIG_BLOCK, &set_, &old_);
    thread_ = std::thread([this] { wait(); });
  }
  ~InterruptGuard() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    pthread_kill(thread_.native_handle(), SIGINT);
    thread_.join();
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  void attach(exec::Executor* executor) {
    std::lock_guard lock(mutex_);
    executor_ = executor;
    if (executor_ && interrupted_) executor_->stop();
  }

 private:
  void wait() {
    for (;;) {
      int sig = 0;
      sigwait(&set_, &sig);
      std::lock_guard lock(mutex_);
      if (done_) return;
      interrupted_ = true;
      if (executor_) {
        executor_->stop();
      } else {
        backends::ProcessBackend::interrupt_start_up();
      }
    }
  }
  sigset_t set_, old_;
  std::thread thread_;
  std::mutex mutex_;
  exec::Executor* executor_ = nullptr;
  bool interrupted_ = false;
  bool done_ = false;
};

void print_summary(const session::SessionResult& r) {
  const exec::Summary& s = r.run.summary;
  std::cout << "status: " << exec::to_string(r.run.status) << "\n";
  if (!r.run.report.empty()) std::cout << "report: " << r.run.report << "\n";
  std::cout << "makespan: " << exec::format_seconds(s.makespan) << " s\n";
  for (const auto& a : s.agents) {
    std::cout << "  " << a.name << ": busy " << exec::format_seconds(a.busy) << " s ("
              << static_cast<int>(a.utilisation * 100 + 0.5) << "%)\n";
  }
  std::cout << "operators done: " << s.operators_done << ", attempts: " << s.attempts
            << ", failures: " << s.failures << ", retractions: " << s.retractions
            << ", replans: " << s.replans << "\n";
  std::cout << "human idle: " << exec::format_seconds(s.human_idle) << " s\n";
}

bool parse_options(OptionParser& opts, session::RunConfig& c, bool& terminal, std::string& error) {
  c.backend = opts.value("--backend").value_or("scripted");
  c.process_command = opts.value("--process").value_or("");
  std::string human = opts.value("--human").value_or("scripted");
  terminal = human == "terminal";
  if (human != "scripted" && human != "terminal") {
    error = "unknown --human '" + human + "' (scripted, terminal)";
  }
  std::string clock =
      opts.value("--clock").value_or(c.backend == "process" || terminal ? "real" : "virtual");
  if (terminal && clock == "virtual") error = "--human terminal needs the real clock";
  std::string exhausted = opts.value("--on-exhausted").value_or("fail");
  std::uint64_t seed = 1, max_attempts = 0;  // 0: each operator's own attempts
  for (auto [option, max, out] :
       {std::tuple{"--seed", UINT64_MAX, &seed},
        std::tuple{"--max-attempts", kMaxAttemptsOverride, &max_attempts}}) {
    std::string bad;
    auto text = opts.value(option);
    if (text && !parse_whole_in_range(option, *text, 0, max, *out, bad) && error.empty())
      error = bad;
  }
  c.seed = seed;
  c.options.max_attempts = static_cast<int>(max_attempts);
  // Times are checked here, so that the executor's arithmetic never sees a value it cannot hold.
  double factor = 3, min_timeout = 2;
  double ready = static_cast<double>(c.process_options.ready_timeout) / 1e6;
  double grace = static_cast<double>(c.process_options.kill_grace) / 1e6;
  // Every option is taken off the command line, even after a bad one; the first error is kept.
  auto number = [&](const char* option, double lo, double hi, const char* unit, double& out) {
    std::string bad;
    auto text = opts.value(option);
    if (text && !parse_number_in_range(option, *text, lo, hi, unit, out, bad) && error.empty())
      error = bad;
  };
  number("--timeout-factor", 0, kMaxTimeoutFactor, "a factor", factor);
  number("--min-timeout", 0, kMaxSeconds, "seconds", min_timeout);
  number("--process-ready-timeout", 0.001, kMaxProcessSeconds, "seconds", ready);
  number("--process-grace", 0, kMaxProcessSeconds, "seconds", grace);
  c.options.timeout_factor = factor;
  c.options.min_timeout = static_cast<exec::Micros>(std::llround(min_timeout * 1e6));
  c.process_options.ready_timeout = static_cast<exec::Micros>(std::llround(ready * 1e6));
  c.process_options.kill_grace = static_cast<exec::Micros>(std::llround(grace * 1e6));
  if (clock != "virtual" && clock != "real") error = "unknown --clock '" + clock + "'";
  if (exhausted != "fail" && exhausted != "replan")
    error = "unknown --on-exhausted '" + exhausted + "'";
  c.clock = clock == "real" ? exec::ClockMode::real_time : exec::ClockMode::virtual_time;
  c.options.on_exhausted =
      exhausted == "replan" ? exec::OnExhausted::replan : exec::OnExhausted::fail;
  c.models_dir = opts.value("--models").value_or("");
  if (!c.models_dir.empty() && !std::filesystem::is_directory(c.models_dir)) {
    error = "--models " + c.models_dir +
            " is not a directory (create it first; learned models are saved there)";
  }
  return error.empty();
}

// The Baxter simulator sits above the backends layer, so it is registered from here.
const bool kSimRegistered = [] {
  session::register_backend("sim", [](const session::RunConfig& c, std::string& error) {
    return sim::make_sim_backend(c.faults_text, c.seed, error);
  });
  return true;
}();

// Planned from task files, the simulated human gets the domain's networks and the plan's choice
// points through the fault script, so the run header holds them for replay. Returns "" when the
// backend is not the simulator.
std::string sim_human(const planner::CompileResult& compiled, const session::RunConfig& config,
                      std::string& error) {
  if (config.backend != "sim") return "";
  return sim::human_model_text(compiled.front, *compiled.graph, error);
}

bool add_sim_human(const std::string& human, session::RunConfig& config, std::string& error) {
  if (human.empty()) return error.empty();
  config.faults_text = sim::add_human_model(config.faults_text, human, error);
  return error.empty();
}

// Checked before the run, so that its trace is not lost at the end: "" or why `path` cannot be
// written (its directory is missing or not writable, or it is a directory).
std::string check_writable(const std::string& path) {
  if (path.empty()) return "";
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "--trace " + path + " is a directory";
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec))
    return "--trace " + path + ": the directory " + dir.string() + " does not exist";
  if (::access(dir.c_str(), W_OK) != 0) {
    return "--trace " + path + ": the directory " + dir.string() + " is not writable";
  }
  return "";
}

int run_run(Args args) {
  OptionParser opts(args);
  bool quiet = opts.flag("--quiet");
  session::RunConfig config;
  std::string error;
  bool terminal = false;
  bool ok = parse_options(opts, config, terminal, error);
  std::string faults = opts.value("--faults").value_or("");
  std::string trace_path = opts.value("--trace").value_or("");
  std::string report_path = opts.value("--report").value_or("");
  std::string plans = opts.value("--plans").value_or("1");
  std::optional<std::string> time_limit = opts.value("--time-limit");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kRun, opts.error());
  if (!ok) return usage_error(kRun, error);
  double search_seconds = 0;
  if (std::string bad; !parse_time_limit(time_limit, search_seconds, bad))
    return usage_error(kRun, bad);
  if (std::string e = check_writable(trace_path); !e.empty()) return usage_error(kRun, e);
  bool task_files =
      !files.empty() && std::all_of(files.begin(), files.end(), [](const std::string& f) {
        return f.size() > 5 && f.compare(f.size() - 5, 5, ".task") == 0;
      });
  std::string human;  // the simulated human's model (sim backend only)
  // What a re-plan could add to the plan (task files, when the run can re-plan).
  std::optional<backends::ReplanDomain> replan;
  if (task_files) {
    // Plan on the fly: the same compile as `coplan compile`, then run its plan graph.
    // Plans with what earlier runs learned (--models DIR), as the executor's feedback saves it.
    planner::PlanOptions plan_options;
    plan_options.models_dir = config.models_dir;
    char* end = nullptr;
    const long n = std::strtol(plans.c_str(), &end, 10);
    if (plans.empty() || *end != '\0' || n < 1 || n > 1'000'000)
      return usage_error(kRun, "--plans takes a whole number from 1 to 1000000");
    plan_options.plans = static_cast<int>(n);
    plan_options.time_limit = search_seconds;
    planner::ProgressLine line(std::cerr, planner::show_progress(isatty(STDERR_FILENO), quiet));
    plan_options.progress = [&](const planner::SearchProgress& p) { line(p); };
    auto compiled = planner::compile_files(files, plan_options);
    render_text(compiled.front.program->sources, compiled.front.diagnostics, std::cerr);
    if (compiled.front.io_error) return kExitUsage;
    if (!compiled.graph) return kExitErrors;
    config.plan_text = ir::write_plan_graph(*compiled.graph);
    human = sim_human(compiled, config, error);
    for (const auto& f : files) config.task_files.push_back(std::filesystem::absolute(f).string());
    config.inputs = source_inputs(compiled.front);
    if (config.options.on_exhausted == exec::OnExhausted::replan ||
        !compiled.graph->ask_points.empty()) {
      replan = replan_domain_of(compiled);
    }
  } else {
    if (files.size() != 1)
      return usage_error(kRun, "expected one plan file, or task files to plan");
    if (time_limit) {
      return usage_error(kRun, "--time-limit bounds the planner's search: pass the task files "
                               "(coplan run PROBLEM.task ...) instead of the plan file " +
                                   files[0]);
    }
    if (config.options.on_exhausted == exec::OnExhausted::replan) {
      return usage_error(kRun,
                         "--on-exhausted replan needs the domain to plan with: pass the task files "
                         "(coplan run PROBLEM.task ...) instead of the plan file " +
                             files[0]);
    }
    auto plan = exec::read_text_file(files[0], error);
    if (!plan) return usage_error(kRun, error);
    config.plan_text = std::move(*plan);
  }
  if (!faults.empty()) {
    auto script = exec::read_text_file(faults, error);
    if (!script) return usage_error(kRun, error);
    config.faults_text = std::move(*script);
  }
  // The fault script is checked input, matched against the plan before anything runs.
  CheckedFaults checked;
  if (!faults.empty() && !check_faults(faults, config.faults_text, config,
                                       replan ? &*replan : nullptr, checked, std::cerr)) {
    return kExitUsage;
  }
  auto inputs = run_inputs(config, task_files ? "" : files[0], checked);
  config.inputs.insert(config.inputs.end(), inputs.begin(), inputs.end());
  if (!add_sim_human(human, config, error)) return usage_error(kRun, error);
  session::BackendWrapper wrap;
  if (terminal) {
    wrap = [](std::unique_ptr<exec::Backend> robot) -> std::unique_ptr<exec::Backend> {
      return std::make_unique<backends::TerminalHuman>(std::move(robot), 0, std::cout);
    };
  }
  session::SessionResult result;
  {
    InterruptGuard guard;
    result = session::run_session(
        config, nullptr, [&](exec::Executor* e) { guard.attach(e); }, wrap,
        quiet ? nullptr : &std::cout);
  }
  if (!result.error.empty()) {
    std::cerr << "coplan run: " << result.error << "\n";
    return kExitUsage;
  }
  std::string trace_error;
  if (!trace_path.empty()) trace_error = write_file_atomic(trace_path, result.trace);
  print_summary(result);
  print_fault_summary(checked, config.backend, result.trace, std::cout);
  if (!trace_error.empty()) {
    std::cerr << "coplan run: the trace was not written: " << trace_error << "\n";
    return kExitUsage;
  }
  if (!report_path.empty()) {
    if (std::string e = report::write_report(result.trace, trace_path.empty() ? "run" : trace_path,
                                             report_path);
        !e.empty()) {
      std::cerr << "coplan run: the report was not written: " << e << "\n";
      return kExitUsage;
    }
  }
  if (result.run.status == exec::RunStatus::interrupted) return 130;
  return result.run.status == exec::RunStatus::completed ? kExitOk : kExitErrors;
}

COPLAN_COMMAND("run", "execute a plan on a backend (scripted or process) and write its trace",
               kUsage, run_run);

}  // namespace
}  // namespace coplan::cli
