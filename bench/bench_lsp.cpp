// Language-server benchmarks: the latency from a one-character change of a 10,000-line task
// file to its publishDiagnostics, through the server's in-process API.
#include <benchmark/benchmark.h>

#include <string>

#include "tools/lsp/client.hpp"

namespace {

// A valid domain of about `lines` lines: one predicate pair and one operator per block.
std::string generate_domain(int lines) {
  std::string text = "type Part;\nkind Arm;\npredicate holding(a: Arm, p: Part);\n";
  for (int i = 0; 3 + 11 * i < lines; ++i) {
    std::string n = std::to_string(i);
    text += "/// Step " + n + ".\n";
    text += "predicate ready_" + n + "(p: Part);\n";
    text += "predicate done_" + n + "(p: Part);\n";
    text += "operator step_" + n + "(a: Arm, p: Part) by a {\n";
    text += "  pre ready_" + n + "(p) and holding(a, p);\n";
    text += "  effect {\n    done_" + n + "(p);\n    not ready_" + n + "(p);\n  }\n";
    text += "  duration 2;\n}\n";
  }
  return text;
}

void BM_ChangeToDiagnostics(benchmark::State& state) {
  coplan::lsp::Client client;
  client.start();
  const std::string uri = "file:///tmp/bench-lsp/big.task";
  std::string text = generate_domain(static_cast<int>(state.range(0)));
  client.open(uri, text);
  if (client.diagnostics(uri).is_null()) state.SkipWithError("no diagnostics published");
  long long version = 1;
  for (auto _ : state) {
    // Toggle the duration of the first operator: `duration 2;` <-> `duration 3;`.
    std::size_t before = client.publish_count(uri);
    const char* duration = version % 2 ? "3" : "2";
    ++version;
    client.change_range(uri, 12, 11, 12, 12, duration, version);
    if (client.publish_count(uri) != before + 1) state.SkipWithError("no publish after change");
    client.received().clear();
  }
  state.counters["lines"] = static_cast<double>(std::count(text.begin(), text.end(), '\n'));
}
BENCHMARK(BM_ChangeToDiagnostics)->Arg(10'000)->Arg(1'000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
