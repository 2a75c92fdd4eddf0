// `coplan verify`: checks a hierarchical plan (IPC 2020 format) against an HDDL domain and
// problem, independently of the planner.
#include <unistd.h>

#include <iostream>

#include "compiler/diagnostics/render.hpp"
#include "compiler/hddl/parser.hpp"
#include "compiler/hddl/verify.hpp"
#include "tools/coplan/hddl_input.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage = "coplan verify DOMAIN.hddl PROBLEM.hddl PLAN";

int run_verify(Args args);
const Command kVerify{"verify", "", kUsage, nullptr};

constexpr ExitInfo kExits[] = {
    {kExitOk, "the plan is valid"},
    {kExitErrors, "the plan does not verify, is malformed, or the HDDL input has errors"},
    {kExitUsage, "usage error, or a file that cannot be read"},
    {kExitInternal, "internal error of coplan"},
};

int run_verify(Args args) {
  OptionParser opts(args);
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kVerify, opts.error());
  if (files.size() != 3) return usage_error(kVerify, "give DOMAIN.hddl, PROBLEM.hddl and PLAN");
  SourceManager sources;
  DiagnosticSink sink;
  uint32_t df = 0, pf = 0, plan = 0;
  bool ok = hddl::read_hddl_file(files[0], sources, sink, df);
  ok = hddl::read_hddl_file(files[1], sources, sink, pf) && ok;
  ok = hddl::read_hddl_file(files[2], sources, sink, plan) && ok;
  auto finish = [&](int code) {
    sink.sort();
    render_text(sources, sink, std::cerr, TextStyle{isatty(STDERR_FILENO) != 0});
    return code;
  };
  if (!ok) {
    bool unreadable = false;
    for (const auto& d : sink.diagnostics()) unreadable |= d.code == "E0002";
    return finish(unreadable ? kExitUsage : kExitErrors);
  }
  auto domain = hddl::parse_domain(sources, df, sink);
  auto problem = hddl::parse_problem(sources, pf, sink);
  if (!domain || !problem) return finish(kExitErrors);
  auto r = hddl::verify_plan(*domain, *problem, sources, plan, sink);
  if (!r.valid) return finish(kExitErrors);
  finish(kExitOk);
  std::cout << "valid: " << r.actions << " actions, " << r.tasks << " decomposed tasks\n";
  return kExitOk;
}

COPLAN_COMMAND("verify", "check a hierarchical plan (IPC 2020 format) against HDDL input", kUsage,
               run_verify, {}, kExits);

}  // namespace
}  // namespace coplan::cli
