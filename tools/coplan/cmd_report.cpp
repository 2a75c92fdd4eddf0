// `coplan report`: the HTML report of a run's trace, or of two runs side by side
// (docs/report.md).
#include <iostream>
#include <string>

#include "compiler/support/file_io.hpp"
#include "compiler/support/file_reader.hpp"
#include "runtime/report/html_report.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {
namespace {

constexpr std::string_view kUsage =
    "coplan report TRACE.jsonl [TRACE2.jsonl] -o REPORT.html [--no-plan-graph]";

constexpr OptionInfo kOptions[] = {
    {"-o", "REPORT.html", "write the report there (atomically); - writes it to standard output"},
    {"--no-plan-graph", "", "leave the plan graph out (a very large plan)"},
};

constexpr ExitInfo kExits[] = {
    {kExitOk, "the report was written"},
    {kExitErrors, "a trace is not valid (the message names its file and line)"},
    {kExitUsage, "usage error: an unknown option, a missing argument or an unreadable file"},
    {kExitInternal, "internal error of coplan"},
};

const Command kReport{"report", "", kUsage, nullptr};

int run_report(Args args) {
  OptionParser opts(args);
  std::optional<std::string> out = opts.value("-o");
  report::ReportOptions options;
  options.plan_graph = !opts.flag("--no-plan-graph");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kReport, opts.error());
  if (files.empty() || files.size() > 2) {
    return usage_error(kReport, "give one trace, or two to compare");
  }
  if (!out) return usage_error(kReport, "give the report's file with -o REPORT.html");
  std::vector<report::Run> runs;
  for (const std::string& file : files) {
    FileReadError failure;
    auto content = read_regular_file(file, kDefaultMaxFileBytes, failure);
    if (!content) {
      std::cerr << "coplan report: cannot read " << file << ": " << read_error_reason(failure)
                << "\n";
      return kExitUsage;
    }
    std::string error;
    auto run = report::read_run(*content, file, error);
    if (!run) {
      std::cerr << error << "\n";
      return kExitErrors;
    }
    runs.push_back(std::move(*run));
  }
  std::string html = report::html_report(runs, options);
  if (*out == "-") {
    std::cout << html << std::flush;
    return kExitOk;
  }
  if (std::string e = write_file_atomic(*out, html); !e.empty()) {
    std::cerr << "coplan report: " << e << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

COPLAN_COMMAND("report", "write the HTML report of a run's trace, or compare two runs", kUsage,
               run_report, kOptions, kExits);

}  // namespace
}  // namespace coplan::cli
