// `coplan replay`: re-runs a recorded virtual-clock trace and reports the first divergence.
#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>

#include "compiler/support/file_reader.hpp"
#include "compiler/support/json_text.hpp"
#include "runtime/executor/trace.hpp"
#include "runtime/session/session.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage = "coplan replay TRACE.jsonl [--allow-changed]";
const Command kReplay{"replay", "", kUsage, nullptr};

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The inputs of the run (the header's "inputs") that differ now, one line each.
void print_changed(const std::vector<std::string>& changed, std::ostream& out) {
  for (const std::string& c : changed) out << "replay: " << c << "\n";
}

int run_replay(Args args) {
  OptionParser opts(args);
  bool allow_changed = opts.flag("--allow-changed");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kReplay, opts.error());
  if (files.size() != 1) return usage_error(kReplay, "expected one trace file");
  FileReadError failure;
  auto content = read_regular_file(files[0], kDefaultMaxFileBytes, failure);
  if (!content) {
    return usage_error(kReplay, files[0] + ": cannot read: " + read_error_reason(failure));
  }
  // A trace is JSON lines: a NUL byte would end the header's JSON early and hide the rest.
  if (std::size_t nul = json_nul_offset(*content); nul != std::string::npos) {
    TextPosition at = text_position(*content, nul);
    std::cerr << files[0] << ":" << at.line << ":" << at.column << ": error: " << json_nul_message()
              << "\n";
    return kExitErrors;
  }
  std::vector<std::string> recorded = split_lines(*content);
  if (recorded.empty()) return usage_error(kReplay, files[0] + ": empty trace");
  std::string error;
  auto config = session::config_from_line(recorded[0], error);
  if (!config) return usage_error(kReplay, files[0] + ":1: " + error);
  if (config->clock != exec::ClockMode::virtual_time) {
    std::cerr << "coplan replay: warning: the trace was recorded on the real clock; times will "
                 "differ\n";
  }
  // A replay re-runs what the header records, but the task files (re-planning), the scene, the
  // person's model files and the learned models are read from disk again: when one of them
  // changed, the replay would not be the run. It refuses, unless --allow-changed.
  std::vector<std::string> changed = exec::changed_inputs(config->inputs);
  bool models_changed = std::any_of(changed.begin(), changed.end(),
                                    [](const std::string& c) { return c.starts_with("model "); });
  if (!changed.empty()) {
    print_changed(changed, std::cerr);
    if (models_changed) {
      std::cerr << "replay: a run saves what it learns under --models " << config->models_dir
                << ", so replay with a copy of the models as they were before the run\n";
    }
    if (!allow_changed) {
      std::cerr << "coplan replay: " << changed.size()
                << (changed.size() == 1 ? " input" : " inputs")
                << " of the run changed; not replaying (--allow-changed replays anyway and "
                   "reports the divergence)\n";
      return kExitErrors;
    }
  }
  session::SessionResult result = session::run_session(*config);
  if (!result.error.empty()) {
    std::cerr << "coplan replay: " << result.error << "\n";
    return kExitUsage;
  }
  std::vector<std::string> replayed = split_lines(result.trace);
  std::size_t n = std::min(recorded.size(), replayed.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (recorded[i] == replayed[i]) continue;
    std::cout << files[0] << ":" << i + 1 << ": first divergence\n  recorded: " << recorded[i]
              << "\n  replayed: " << replayed[i] << "\n";
    print_changed(changed, std::cout);
    return kExitErrors;
  }
  if (recorded.size() != replayed.size()) {
    std::cout << files[0] << ":" << n + 1 << ": first divergence: the "
              << (recorded.size() > replayed.size() ? "recorded" : "replayed")
              << " trace has more lines (" << recorded.size() << " recorded, " << replayed.size()
              << " replayed)\n";
    print_changed(changed, std::cout);
    return kExitErrors;
  }
  std::cout << files[0] << ": identical (" << recorded.size() << " lines)\n";
  return kExitOk;
}

COPLAN_COMMAND("replay", "re-run a recorded trace and report the first divergence", kUsage,
               run_replay);

}  // namespace
}  // namespace coplan::cli
