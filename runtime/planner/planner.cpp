#include "runtime/planner/planner.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "runtime/bn/model_file.hpp"

#include "runtime/planner/lower.hpp"
#include "runtime/planner/search.hpp"

namespace coplan::planner {

namespace {

// Ground atoms are packed into 64-bit keys (objects as digits); refuse what does not fit.
bool keys_fit(const Domain& d, DiagnosticSink& sink) {
  const double bits = std::log2(std::max<double>(2, static_cast<double>(d.objects.size())));
  for (const auto& p : d.predicates) {
    if (p.arity * bits > 63.0) {
      sink.report("E0605", d.problem_range,
                  "predicate '" + p.name + "' has too many ground atoms for this planner (" +
                      std::to_string(p.arity) + " arguments over " +
                      std::to_string(d.objects.size()) + " objects)");
      return false;
    }
  }
  return true;
}

CompileResult finish(CompileResult r, const PlanOptions& options) {
  auto& sink = r.front.diagnostics;
  if (r.front.io_error || sink.has_errors()) return r;
  int problem = find_problem(r.front, options.problem, sink);
  if (problem < 0) return r;
  auto domain = lower_for_planning(r.front, problem, options, sink);
  if (domain) r.graph = plan(*domain, options, sink);
  return r;
}

std::string lower_case(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Overlays DIR/<network>.json where it exists and recompiles the queries on changed networks.
bool apply_models(Domain& d, const std::string& dir, DiagnosticSink& sink) {
  std::vector<bool> changed(d.networks.size(), false);
  for (std::size_t i = 0; i < d.networks.size(); ++i) {
    bn::Network& net = d.networks[i];
    const std::string path =
        (std::filesystem::path(dir) / (lower_case(net.name()) + ".json")).string();
    if (!std::filesystem::exists(path)) continue;
    if (auto s = bn::load_model(net, path); !s) {
      sink.report("E0607", d.network_ranges[i],
                  "learned model " + path + " cannot be used for network '" + net.name() +
                      "': " + s.error().describe())
          .note("delete the file to plan with the tables in the task file, or retrain it");
      return false;
    }
    changed[i] = true;
  }
  for (std::size_t q = 0; q < d.queries.size(); ++q) {
    const auto net = static_cast<std::size_t>(d.query_networks[q]);
    if (changed[net]) (void)d.queries[q].refresh(d.networks[net]);
  }
  return true;
}

}  // namespace

std::unique_ptr<Domain> lower_for_planning(const FrontEndResult& front, int problem,
                                           const PlanOptions& options, DiagnosticSink& sink) {
  auto domain = lower_problem(front, problem, sink, options.default_threshold);
  if (domain && !options.models_dir.empty() && !apply_models(*domain, options.models_dir, sink))
    return nullptr;
  return domain;
}

std::optional<ir::PlanGraph> plan(const Domain& domain, const PlanOptions& options,
                                  DiagnosticSink& sink) {
  if (!keys_fit(domain, sink)) return std::nullopt;
  auto result = search(domain, options, sink);
  if (!result) return std::nullopt;
  ir::PlanGraph graph = build_graph(domain, *result);
  // The plan must be one the plan-file reader and the executor accept (docs/plan-graph.md).
  if (std::string error = ir::validate(graph); !error.empty()) {
    sink.report("E0608", domain.problem_range, "the plan cannot be run: " + error)
        .note(
            "the executor counts time in microseconds; plans are bounded so that it never "
            "overflows (see 'Numbers' in docs/language.md)");
    return std::nullopt;
  }
  return graph;
}

CompileResult compile_files(const std::vector<std::string>& paths, const PlanOptions& options) {
  CompileResult r;
  FrontEndOptions fe;
  fe.lints = false;
  r.front = run_front_end(paths, fe);
  return finish(std::move(r), options);
}

CompileResult compile_texts(const std::vector<std::pair<std::string, std::string>>& files,
                            const PlanOptions& options) {
  CompileResult r;
  FrontEndOptions fe;
  fe.lints = false;
  r.front = run_front_end_texts(files, fe);
  return finish(std::move(r), options);
}

int default_max_depth(const Domain& domain) {
  const double size = static_cast<double>(domain.objects.size() + domain.init.size());
  return static_cast<int>(std::clamp(16 * size, 10'000.0, 100'000'000.0));
}

std::optional<Ambiguity> parse_ambiguity(const std::string& text) {
  if (text == "ask") return Ambiguity::ask;
  if (text == "best") return Ambiguity::best;
  if (text == "fail") return Ambiguity::fail;
  return std::nullopt;
}

}  // namespace coplan::planner
