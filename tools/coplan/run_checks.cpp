#include "tools/coplan/run_checks.hpp"

#include <algorithm>
#include <filesystem>

#include "runtime/executor/plan.hpp"
#include "runtime/planner/domain.hpp"
#include "runtime/planner/lower.hpp"

namespace coplan::cli {

namespace fs = std::filesystem;

std::optional<backends::ReplanDomain> replan_domain_of(const planner::CompileResult& compiled) {
  if (!compiled.graph) return std::nullopt;
  DiagnosticSink sink;
  int problem = planner::find_problem(compiled.front, compiled.graph->problem, sink);
  auto domain = problem < 0 ? nullptr : planner::lower_problem(compiled.front, problem, sink);
  if (!domain) return std::nullopt;
  return backends::replan_domain(*domain);
}

bool check_faults(const std::string& path, const std::string& text,
                  const session::RunConfig& config, const backends::ReplanDomain* replan,
                  CheckedFaults& out, std::ostream& err) {
  out.path = path;
  std::string error;
  std::vector<backends::ScriptIssue> issues;
  auto plan = exec::parse_plan(config.plan_text, error);
  if (config.backend == "sim") {
    out.sim = sim::parse_sim_faults(text, error, path);
    if (!out.sim) {
      err << error << "\n";
      return false;
    }
    out.script = out.sim->script;
    out.scene_path = sim::resolve_scene(out.sim->scene);
    auto scene = sim::load_scene(out.scene_path, error);
    if (!scene) {
      backends::TextPos pos = out.script->position("sim");
      err << path << ":" << pos.line << ":" << pos.col << ": error: sim.scene: " << error << "\n";
      return false;
    }
    out.scene_model = scene->human.model;
    if (plan) {
      auto more = sim::check_sim_faults(*out.sim, *plan, *scene, replan);
      issues.insert(issues.end(), more.begin(), more.end());
    }
  } else {
    out.script = backends::parse_fault_script(text, error, path);
    if (!out.script) {
      err << error << "\n";
      return false;
    }
    if (out.script->has_sim) {
      issues.push_back({false, "sim",
                        "only the simulator reads the sim object; with --backend " +
                            config.backend + " it has no effect (run with --backend sim)"});
    }
  }
  if (plan) {
    auto more = backends::check_fault_script(*out.script, *plan, replan);
    issues.insert(issues.begin(), more.begin(), more.end());
  }
  bool ok = true;
  for (const backends::ScriptIssue& i : issues) {
    err << backends::format_issue(path, out.script->position(i.where), i) << "\n";
    ok = ok && !i.error;
  }
  return ok;
}

std::vector<exec::RunInput> source_inputs(const FrontEndResult& front) {
  std::vector<exec::RunInput> out;
  if (!front.program) return out;
  const SourceManager& sources = front.program->sources;
  for (std::uint32_t i = 0; i < sources.size(); ++i) {
    const SourceFile& f = sources.file(i);
    std::error_code ec;
    fs::path abs = fs::absolute(f.path, ec);
    std::string path = (ec ? fs::path(f.path) : abs).lexically_normal().string();
    // A file may be registered more than once (a root is also an import's target): the text
    // the compiler read last is the one it used.
    auto same = std::find_if(out.begin(), out.end(),
                             [&](const exec::RunInput& in) { return in.path == path; });
    if (same != out.end()) out.erase(same);
    out.push_back({"task", path, exec::content_digest(f.text)});
  }
  return out;
}

std::vector<exec::RunInput> run_inputs(const session::RunConfig& config,
                                       const std::string& plan_file, const CheckedFaults& f) {
  std::vector<exec::RunInput> out;
  if (!plan_file.empty()) out.push_back(exec::digest_input("plan", plan_file));
  if (!f.path.empty()) out.push_back(exec::digest_input("fault script", f.path));
  std::string scene = f.scene_path, scene_model = f.scene_model;
  if (config.backend == "sim" && scene.empty()) {  // no fault script: the default scene
    scene = sim::resolve_scene("stool");
    std::string error;
    if (auto s = sim::load_scene(scene, error)) scene_model = s->human.model;
  }
  if (!scene.empty()) out.push_back(exec::digest_input("scene", scene));
  if (!scene_model.empty()) out.push_back(exec::digest_input("human model", scene_model));
  if (f.sim && !f.sim->human.model.empty()) {
    out.push_back(exec::digest_input("human model", f.sim->human.model));
  }
  if (!config.models_dir.empty()) {
    // The learned models the run starts from: every model file there, and the two the paper's
    // networks would be saved to, recorded as absent when they are not there yet.
    std::vector<std::string> names = {"human.json", "robot.json"};
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(config.models_dir, ec)) {
      std::string name = e.path().filename().string();
      if (e.is_regular_file() && e.path().extension() == ".json" &&
          std::find(names.begin(), names.end(), name) == names.end()) {
        names.push_back(name);
      }
    }
    std::sort(names.begin(), names.end());
    for (const std::string& n : names) {
      out.push_back(exec::digest_input("model", (fs::path(config.models_dir) / n).string()));
    }
  }
  return out;
}

void print_fault_summary(const CheckedFaults& f, const std::string& backend,
                         const std::string& trace, std::ostream& out) {
  if (!f.script) return;
  backends::RunRecord run = backends::run_record(trace);
  int entries = 0;
  auto unfired = backends::unfired_entries(*f.script, run, entries);
  if (f.sim && backend == "sim") {
    auto more = sim::unfired_sim_entries(*f.sim, run, entries);
    unfired.insert(unfired.end(), more.begin(), more.end());
  }
  if (entries == 0) return;
  if (unfired.empty()) {
    out << "fault script: " << entries << (entries == 1 ? " entry" : " entries") << ", all fired\n";
    return;
  }
  out << "fault script: " << unfired.size() << " of " << entries
      << (entries == 1 ? " entry" : " entries") << " never fired:\n";
  for (const backends::Unfired& u : unfired) {
    backends::TextPos pos = f.script->position(u.where);
    out << "  " << f.path << ":" << pos.line << ":" << pos.col << ": " << u.where << ": " << u.why
        << "\n";
  }
}

}  // namespace coplan::cli
