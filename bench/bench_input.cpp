// Reading input that users name: the bounded file reader against the iostream idiom it
// replaced, and the language server's message reader on valid and oversized messages.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "compiler/support/file_reader.hpp"
#include "tools/lsp/transport.hpp"

namespace {

namespace fs = std::filesystem;

std::string temp_file(std::size_t bytes) {
  fs::path p = fs::temp_directory_path() /
               ("coplan_bench_input_" + std::to_string(getpid()) + "_" + std::to_string(bytes));
  if (!fs::exists(p) || fs::file_size(p) != bytes) {
    std::ofstream out(p, std::ios::binary);
    std::string line = "predicate loose(p: Part); // a line of a task file\n";
    for (std::size_t n = 0; n < bytes; n += line.size()) {
      out.write(line.data(), static_cast<std::streamsize>(std::min(line.size(), bytes - n)));
    }
  }
  return p.string();
}

void BM_ReadRegularFile(benchmark::State& state) {
  auto bytes = static_cast<std::size_t>(state.range(0));
  std::string path = temp_file(bytes);
  for (auto _ : state) {
    coplan::FileReadError error;
    auto text = coplan::read_regular_file(path, coplan::kDefaultMaxFileBytes, error);
    benchmark::DoNotOptimize(text);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_ReadRegularFile)->Arg(64 << 10)->Arg(4 << 20)->Arg(64 << 20);

// What the loader did before: an ifstream copied through a stringstream.
void BM_ReadIfstream(benchmark::State& state) {
  auto bytes = static_cast<std::size_t>(state.range(0));
  std::string path = temp_file(bytes);
  for (auto _ : state) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream buffer;
    buffer << in.rdbuf();
    std::string text = buffer.str();
    benchmark::DoNotOptimize(text);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_ReadIfstream)->Arg(64 << 10)->Arg(4 << 20)->Arg(64 << 20);

std::string framed(const std::string& body) {
  return "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

// 1000 small requests, as an editor sends while typing.
void BM_MessageReaderSmall(benchmark::State& state) {
  std::string stream;
  for (int i = 0; i < 1000; ++i) {
    stream += framed(
        R"({"jsonrpc":"2.0","id":)" + std::to_string(i) +
        R"(,"method":"textDocument/hover","params":{"textDocument":{"uri":"file:///a.task"},"position":{"line":3,"character":7}}})");
  }
  for (auto _ : state) {
    std::istringstream in(stream);
    coplan::lsp::MessageReader reader(in, coplan::lsp::InputStyle::Standard);
    int n = 0;
    while (auto f = reader.next()) n += f->kind == coplan::lsp::Frame::Kind::message;
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * stream.size()));
}
BENCHMARK(BM_MessageReaderSmall);

// One didOpen of a large document (kept), or of one over the limit (discarded in chunks).
void BM_MessageReaderLarge(benchmark::State& state) {
  auto bytes = static_cast<std::size_t>(state.range(0));
  std::string stream =
      framed(R"({"jsonrpc":"2.0","method":"textDocument/didOpen","params":{"text":")" +
             std::string(bytes, 'x') + "\"}}");
  for (auto _ : state) {
    std::istringstream in(stream);
    coplan::lsp::MessageReader reader(in, coplan::lsp::InputStyle::Standard, 16 << 20);
    auto f = reader.next();
    benchmark::DoNotOptimize(f);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * stream.size()));
}
BENCHMARK(BM_MessageReaderLarge)->Arg(8 << 20)->Arg(64 << 20);

}  // namespace

BENCHMARK_MAIN();
