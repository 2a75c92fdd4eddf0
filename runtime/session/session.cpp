#include "runtime/session/session.hpp"

#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "compiler/ir/plan_graph.hpp"
#include "compiler/support/json_text.hpp"
#include "runtime/backends/process.hpp"
#include "runtime/session/replanner.hpp"
#include "runtime/backends/scripted.hpp"
#include "runtime/bn/model_file.hpp"
#include "runtime/executor/live_log.hpp"

namespace coplan::session {

using nlohmann::json;

namespace {

std::string clock_name(exec::ClockMode c) {
  return c == exec::ClockMode::virtual_time ? "virtual" : "real";
}

json options_json(const exec::ExecutorOptions& o) {
  return {{"timeout_factor", o.timeout_factor},
          {"min_timeout_us", o.min_timeout},
          {"max_attempts", o.max_attempts},
          {"on_exhausted", o.on_exhausted == exec::OnExhausted::replan ? "replan" : "fail"}};
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::map<std::string, BackendFactory>& backend_registry() {
  static std::map<std::string, BackendFactory> registry;
  return registry;
}

std::unique_ptr<exec::Backend> make_backend(const RunConfig& c, std::string& error) {
  if (auto it = backend_registry().find(c.backend); it != backend_registry().end()) {
    return it->second(c, error);
  }
  if (c.backend == "scripted") {
    backends::FaultScript script;
    if (!c.faults_text.empty()) {
      auto parsed = backends::parse_fault_script(c.faults_text, error);
      if (!parsed) return nullptr;
      script = *parsed;
    }
    return std::make_unique<backends::ScriptedBackend>(script, c.seed);
  }
  if (c.backend == "process") {
    if (c.process_command.empty()) {
      error = "the process backend needs a command (--process CMD)";
      return nullptr;
    }
    return std::make_unique<backends::ProcessBackend>(c.process_command, c.process_options);
  }
  std::string known = "scripted, process";
  for (const auto& [name, factory] : backend_registry()) known += ", " + name;
  error = "unknown backend '" + c.backend + "' (" + known + ")";
  return nullptr;
}

// The networks the run learns into (docs/runtime.md, "Preference models"): those the plan was
// made with, as the run knows them -- the task files' domain, the backend's (the simulator's
// sim.human), and for the networks a plan file names (variants, ask points) that neither knows,
// the whole network from DIR/<name>.json. Each is overlaid with DIR/<name>.json where that
// exists; a file there that cannot be read stops the run before it starts, as the first feedback
// would overwrite it.
std::string load_models(exec::PreferenceLearner& prefs, const RunConfig& config,
                        std::vector<bn::Network> known) {
  namespace fs = std::filesystem;
  const std::string& dir = config.models_dir;
  auto file_of = [&](const std::string& name) {
    return (fs::path(dir) / (lower(name) + ".json")).string();
  };
  auto cannot_use = [&](const std::string& path, const std::string& network, const bn::Error& e) {
    return "learned model " + path + " cannot be used for network '" + network +
           "': " + e.describe() + "; the run would overwrite it with the next feedback. " +
           "Move the file aside (or delete it) to start from the plan's tables, or pass another "
           "--models DIR";
  };
  auto is_known = [&](const std::string& name) {
    return std::any_of(known.begin(), known.end(),
                       [&](const bn::Network& k) { return lower(k.name()) == lower(name); });
  };
  if (!dir.empty()) {
    std::string error;
    auto graph = ir::read_plan_graph(config.plan_text, error);
    std::vector<std::string> named;
    if (graph) {
      for (const ir::PlanNode& n : graph->nodes) {
        if (n.variant) named.push_back(n.variant->network);
      }
      for (const ir::AskPoint& a : graph->ask_points) named.push_back(a.network);
    }
    for (const std::string& name : named) {
      const std::string path = file_of(name);
      if (is_known(name) || !fs::exists(path)) continue;
      auto net = bn::load_network_from_model(path);
      if (!net) return cannot_use(path, name, net.error());
      known.push_back(std::move(*net));
    }
  }
  std::vector<std::string> added;
  for (bn::Network net : known) {
    if (std::find(added.begin(), added.end(), lower(net.name())) != added.end()) continue;
    added.push_back(lower(net.name()));
    std::string path;
    if (!dir.empty()) {
      path = file_of(net.name());
      std::error_code ec;
      if (fs::exists(path, ec)) {
        if (auto s = bn::load_model(net, path); !s) return cannot_use(path, net.name(), s.error());
      } else if (ec) {
        return "cannot look up " + path + ": " + ec.message();
      }
    }
    prefs.add(std::move(net), path);
  }
  return "";
}

// A copy of a models directory's model files in a fresh directory, removed with it.
class ScratchModels {
 public:
  ~ScratchModels() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  // "" or why the copy could not be made.
  std::string copy_from(const std::string& dir) {
    namespace fs = std::filesystem;
    std::string tmpl = (fs::temp_directory_path() / "coplan-models-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) return "cannot make a scratch copy of --models " + dir;
    path_ = tmpl;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().extension() != ".json" || !e.is_regular_file(ec)) continue;
      fs::copy_file(e.path(), path_ / e.path().filename(), ec);
      if (ec) return "cannot copy " + e.path().string() + ": " + ec.message();
    }
    return ec ? "cannot list " + dir + ": " + ec.message() : "";
  }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace

std::string config_line(const RunConfig& c) {
  json plan = json::parse(c.plan_text, nullptr, false);
  json faults =
      c.faults_text.empty() ? json(nullptr) : json::parse(c.faults_text, nullptr, false, true);
  json j = {{"t", 0},
            {"event", "run"},
            {"backend", c.backend},
            {"process", c.process_command},
            {"seed", c.seed},
            {"clock", clock_name(c.clock)},
            {"options", options_json(c.options)},
            {"models", c.models_dir},
            {"plan", plan},
            {"faults", faults}};
  if (!c.task_files.empty()) j["tasks"] = c.task_files;
  if (!c.inputs.empty()) j["inputs"] = json::parse(exec::inputs_json(c.inputs));
  return j.dump() + "\n";
}

std::optional<RunConfig> config_from_line(const std::string& line, std::string& error) {
  if (std::size_t nul = json_nul_offset(line); nul != std::string::npos) {
    error = json_nul_message() + " (column " + std::to_string(text_position(line, nul).column) +
            ")";
    return std::nullopt;
  }
  json j = json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("event", "") != "run") {
    error = "the first line is not a run header";
    return std::nullopt;
  }
  try {
    RunConfig c;
    c.backend = j.at("backend").get<std::string>();
    c.process_command = j.value("process", "");
    c.seed = j.at("seed").get<std::uint64_t>();
    c.clock = j.at("clock") == "real" ? exec::ClockMode::real_time : exec::ClockMode::virtual_time;
    const json& o = j.at("options");
    c.options.timeout_factor = o.at("timeout_factor").get<double>();
    c.options.min_timeout = o.at("min_timeout_us").get<exec::Micros>();
    c.options.max_attempts = o.at("max_attempts").get<int>();
    c.options.on_exhausted =
        o.at("on_exhausted") == "replan" ? exec::OnExhausted::replan : exec::OnExhausted::fail;
    c.models_dir = j.value("models", "");
    c.save_models = false;
    c.plan_text = j.at("plan").dump();
    c.faults_text = j.at("faults").is_null() ? "" : j.at("faults").dump();
    if (j.contains("tasks")) c.task_files = j.at("tasks").get<std::vector<std::string>>();
    if (j.contains("inputs")) {
      std::string bad;
      c.inputs = exec::inputs_from_json(j.at("inputs").dump(), bad);
      if (!bad.empty()) throw std::runtime_error(bad);
    }
    return c;
  } catch (const std::exception& e) {
    error = std::string("bad run header: ") + e.what();
    return std::nullopt;
  }
}

// The task files lowered as the plan was made: with the models the run starts from.
static std::optional<planner::LoweredFiles> lower_task_files(const RunConfig& config,
                                                             planner::PlanOptions& options,
                                                             std::string& error) {
  options.models_dir = config.models_dir;
  planner::LoweredFiles files = planner::lower_files(config.task_files, options);
  if (!files.domain) {
    error = "cannot load the task files for re-planning";
    for (const Diagnostic& d : files.front.diagnostics.diagnostics()) {
      if (d.severity == Severity::Error) {
        error += ": " + d.message;
        break;
      }
    }
    return std::nullopt;
  }
  return files;
}

SessionResult run_session(const RunConfig& config, exec::Replanner* replanner,
                          const std::function<void(exec::Executor*)>& on_executor,
                          const BackendWrapper& wrap, std::ostream* live) {
  SessionResult out;
  auto plan = exec::parse_plan(config.plan_text, out.error);
  if (!plan) {
    out.error = "plan: " + out.error;
    return out;
  }
  // The models the run reads and writes: models_dir, or for a replay a scratch copy of it.
  RunConfig effective = config;
  ScratchModels scratch;
  if (!config.save_models && !config.models_dir.empty()) {
    out.error = scratch.copy_from(config.models_dir);
    if (!out.error.empty()) return out;
    effective.models_dir = scratch.path();
  }
  std::unique_ptr<PlannerReplanner> planner_replanner;
  std::vector<bn::Network> networks;  // the domain's, when the run has its task files
  if (!config.task_files.empty()) {
    planner::PlanOptions options;
    auto files = lower_task_files(effective, options, out.error);
    if (!files) return out;
    networks = files->domain->networks;
    if (!replanner) {
      planner_replanner = std::make_unique<PlannerReplanner>(std::move(*files), options);
      replanner = planner_replanner.get();
    }
  }
  auto backend = make_backend(config, out.error);
  if (!backend) return out;
  if (wrap) backend = wrap(std::move(backend));
  if (config.clock == exec::ClockMode::virtual_time && !backend->supports_virtual_clock()) {
    out.error = "the " + backend->name() + " backend needs the real clock (--clock real)";
    return out;
  }
  exec::PreferenceLearner prefs;
  for (bn::Network& net : backend->preference_models()) networks.push_back(std::move(net));
  out.error = load_models(prefs, effective, std::move(networks));
  if (!out.error.empty()) return out;
  exec::EventLoop loop(config.clock);
  out.error = backend->open(loop, *plan);
  if (!out.error.empty()) return out;
  exec::Trace trace;
  std::optional<exec::LiveLog> log;
  if (live) {
    log.emplace(*live);
    trace.set_listener([&](std::string_view l) { log->add(l); });
  }
  {
    exec::Executor executor(*plan, *backend, loop, trace, config.options);
    executor.set_replanner(replanner);
    executor.set_preferences(&prefs);
    if (on_executor) on_executor(&executor);
    out.run = executor.run();
    if (on_executor) on_executor(nullptr);
  }
  backend->close();
  out.trace = config_line(config) + trace.text();
  return out;
}

void register_backend(const std::string& name, BackendFactory factory) {
  backend_registry()[name] = std::move(factory);
}

}  // namespace coplan::session
