// The atomic writer (compiler/support/file_io.hpp): the cost of one write of a learned model
// (about 2 KB; temporary, two fsyncs, rename), and how the clean-up of stale temporaries (one scan
// of the target's directory per write) grows with the number of files in that directory.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "compiler/support/file_io.hpp"

namespace {

namespace fs = std::filesystem;

// A directory holding `others` unrelated files besides the target.
struct Dir {
  explicit Dir(int others) {
    path = fs::temp_directory_path() /
           ("coplan_bench_file_io_" + std::to_string(::getpid()) + "_" + std::to_string(others));
    fs::create_directories(path);
    for (int i = 0; i < others; ++i) std::ofstream(path / ("other" + std::to_string(i) + ".task"));
  }
  ~Dir() { fs::remove_all(path); }
  fs::path path;
};

// Writes a 2 KB model over itself; Arg: files beside it in the directory.
void BM_WriteModel(benchmark::State& state) {
  Dir dir(static_cast<int>(state.range(0)));
  const std::string target = (dir.path / "robot.json").string();
  const std::string data(2048, 'x');
  for (auto _ : state) {
    std::string error = coplan::write_file_atomic(target, data);
    if (!error.empty()) state.SkipWithError(error.c_str());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2048);
}
BENCHMARK(BM_WriteModel)->Arg(0)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// The clean-up scan alone (no stale temporaries present); Arg: files in the directory.
void BM_ScanForStaleTemporaries(benchmark::State& state) {
  Dir dir(static_cast<int>(state.range(0)));
  const std::string target = (dir.path / "robot.json").string();
  for (auto _ : state) benchmark::DoNotOptimize(coplan::remove_stale_temporaries(target));
}
BENCHMARK(BM_ScanForStaleTemporaries)->Arg(0)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
