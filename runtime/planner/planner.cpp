#include "runtime/planner/planner.hpp"

#include <cmath>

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
  auto domain = lower_problem(r.front, problem, sink, options.default_threshold);
  if (domain) r.graph = plan(*domain, options, sink);
  return r;
}

}  // namespace

std::optional<ir::PlanGraph> plan(const Domain& domain, const PlanOptions& options,
                                  DiagnosticSink& sink) {
  if (!keys_fit(domain, sink)) return std::nullopt;
  auto result = search(domain, options, sink);
  if (!result) return std::nullopt;
  return build_graph(domain, *result);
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

std::optional<Ambiguity> parse_ambiguity(const std::string& text) {
  if (text == "ask") return Ambiguity::ask;
  if (text == "best") return Ambiguity::best;
  if (text == "fail") return Ambiguity::fail;
  return std::nullopt;
}

}  // namespace coplan::planner
