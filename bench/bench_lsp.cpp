// Language-server benchmarks, through the server's in-process API: the latency from a
// one-character change of a large task file to its publishDiagnostics, a burst of ten changes,
// and the requests that need only the syntax tree (documentSymbol).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "tools/lsp/client.hpp"

namespace {

// A valid domain of at least `bytes` bytes: one predicate pair and one operator per block of
// 11 lines. Line 12 holds the first operator's `  duration 2;`.
std::string generate_domain(std::size_t bytes) {
  std::string text = "type Part;\nkind Arm;\npredicate holding(a: Arm, p: Part);\n";
  for (int i = 0; text.size() < bytes; ++i) {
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

const std::string kUri = "file:///tmp/bench-lsp/big.task";

void set_counters(benchmark::State& state, const std::string& text) {
  state.counters["lines"] = static_cast<double>(std::count(text.begin(), text.end(), '\n'));
  state.counters["bytes"] = static_cast<double>(text.size());
}

// One keystroke (`duration 2;` <-> `duration 3;`) up to the publishDiagnostics it causes.
void BM_KeystrokeToDiagnostics(benchmark::State& state) {
  coplan::lsp::Client client;
  client.start();
  std::string text = generate_domain(static_cast<std::size_t>(state.range(0)));
  client.open(kUri, text);
  if (client.diagnostics(kUri).is_null()) state.SkipWithError("no diagnostics published");
  long long version = 1;
  for (auto _ : state) {
    std::size_t before = client.publish_count(kUri);
    const char* duration = version % 2 ? "3" : "2";
    ++version;
    client.change_range(kUri, 12, 11, 12, 12, duration, version);
    if (client.publish_count(kUri) != before + 1) state.SkipWithError("no publish after change");
    client.received().clear();
  }
  set_counters(state, text);
}
BENCHMARK(BM_KeystrokeToDiagnostics)
    ->Arg(1 << 20)
    ->Arg(256 << 10)
    ->Arg(32 << 10)
    ->Unit(benchmark::kMillisecond);

// Ten keystrokes sent together, up to the diagnostics of the last one; `publishes` counts the
// publishDiagnostics sent per burst.
void BM_BurstToDiagnostics(benchmark::State& state) {
  coplan::lsp::Client client;
  client.start();
  std::string text = generate_domain(static_cast<std::size_t>(state.range(0)));
  client.open(kUri, text);
  long long version = 1;
  std::size_t publishes = 0;
  for (auto _ : state) {
    std::size_t before = client.publish_count(kUri);
    for (int i = 0; i < 10; ++i) {
      const char* duration = version % 2 ? "3" : "2";
      ++version;
      client.change_range(kUri, 12, 11, 12, 12, duration, version);
    }
    publishes += client.publish_count(kUri) - before;
    client.received().clear();
  }
  state.counters["publishes"] =
      benchmark::Counter(static_cast<double>(publishes), benchmark::Counter::kAvgIterations);
  set_counters(state, text);
}
BENCHMARK(BM_BurstToDiagnostics)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

// textDocument/documentSymbol of a large file just changed; `json_bytes` is the size of the
// result as sent.
void BM_DocumentSymbol(benchmark::State& state) {
  coplan::lsp::Client client;
  client.start();
  std::string text = generate_domain(static_cast<std::size_t>(state.range(0)));
  client.open(kUri, text);
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto r = client.request("textDocument/documentSymbol", {{"textDocument", {{"uri", kUri}}}});
    bytes = r.dump().size();
    client.received().clear();
  }
  state.counters["json_bytes"] = static_cast<double>(bytes);
  set_counters(state, text);
}
BENCHMARK(BM_DocumentSymbol)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

// The same through a server whose messages are serialized as `coplan lsp` writes them (the
// cost a client sees, without the in-process client's copies of every message).
coplan::lsp::ServerOptions wire_options(std::size_t& publishes, std::size_t& bytes) {
  coplan::lsp::ServerOptions o;
  // As `coplan lsp` sets it: diagnostics written as text by the server.
  o.send_text = [&publishes, &bytes](std::string text) {
    bytes += text.size();
    ++publishes;
  };
  return o;
}

class WireServer {
 public:
  WireServer()
      : server_(
            [this](const nlohmann::json& m) {
              std::string text = m.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
              bytes_ += text.size();
              if (text.find("\"textDocument/publishDiagnostics\"") != std::string::npos) {
                ++publishes_;
              }
            },
            wire_options(publishes_, bytes_)) {}
  void send(const nlohmann::json& m) { server_.handle(m); }
  std::size_t publishes() const { return publishes_; }
  std::size_t bytes() const { return bytes_; }
  void reset_bytes() { bytes_ = 0; }
  coplan::lsp::Server& server() { return server_; }

 private:
  std::size_t publishes_ = 0;
  std::size_t bytes_ = 0;
  coplan::lsp::Server server_;
};

nlohmann::json change_message(long long version) {
  nlohmann::json range = {{"start", {{"line", 12}, {"character", 11}}},
                          {"end", {{"line", 12}, {"character", 12}}}};
  return {{"jsonrpc", "2.0"},
          {"method", "textDocument/didChange"},
          {"params",
           {{"textDocument", {{"uri", kUri}, {"version", version}}},
            {"contentChanges",
             nlohmann::json::array({{{"range", range}, {"text", version % 2 ? "3" : "2"}}})}}}};
}

void wire_start(WireServer& w, const std::string& text) {
  w.send({{"jsonrpc", "2.0"},
          {"id", 0},
          {"method", "initialize"},
          {"params", {{"capabilities", nlohmann::json::object()}}}});
  w.send({{"jsonrpc", "2.0"}, {"method", "initialized"}, {"params", nlohmann::json::object()}});
  w.send({{"jsonrpc", "2.0"},
          {"method", "textDocument/didOpen"},
          {"params",
           {{"textDocument",
             {{"uri", kUri}, {"languageId", "coplan"}, {"version", 1}, {"text", text}}}}}});
}

void BM_WireKeystrokeToDiagnostics(benchmark::State& state) {
  WireServer w;
  std::string text = generate_domain(static_cast<std::size_t>(state.range(0)));
  wire_start(w, text);
  long long version = 1;
  for (auto _ : state) {
    std::size_t before = w.publishes();
    w.send(change_message(++version));
    if (w.publishes() != before + 1) state.SkipWithError("no publish after change");
  }
  set_counters(state, text);
}
BENCHMARK(BM_WireKeystrokeToDiagnostics)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

// Ten keystrokes read while the server works, as `coplan lsp`'s reader thread posts them: the
// time until the last one's diagnostics are out, and how many publishes the burst cost.
void BM_WireBurstToDiagnostics(benchmark::State& state) {
  std::string text = generate_domain(static_cast<std::size_t>(state.range(0)));
  std::size_t publishes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto w = std::make_unique<WireServer>();
    wire_start(*w, text);
    std::size_t before = w->publishes();
    state.ResumeTiming();
    for (long long v = 2; v <= 11; ++v) {
      coplan::lsp::Frame f;
      f.body = change_message(v).dump();
      w->server().post(std::move(f));
    }
    w->server().end_of_input();
    w->server().run();
    publishes += w->publishes() - before;
    state.PauseTiming();
    w.reset();
    state.ResumeTiming();
  }
  state.counters["publishes"] =
      benchmark::Counter(static_cast<double>(publishes), benchmark::Counter::kAvgIterations);
  set_counters(state, text);
}
BENCHMARK(BM_WireBurstToDiagnostics)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

void BM_WireDocumentSymbol(benchmark::State& state) {
  WireServer w;
  std::string text = generate_domain(static_cast<std::size_t>(state.range(0)));
  wire_start(w, text);
  long long id = 1;
  for (auto _ : state) {
    w.reset_bytes();
    w.send({{"jsonrpc", "2.0"},
            {"id", id++},
            {"method", "textDocument/documentSymbol"},
            {"params", {{"textDocument", {{"uri", kUri}}}}}});
  }
  state.counters["json_bytes"] = static_cast<double>(w.bytes());
  set_counters(state, text);
}
BENCHMARK(BM_WireDocumentSymbol)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
