// Bayesian-network engine benchmarks: compiled queries on the paper's models, general posterior
// queries on ALARM (fresh and cached plans, with percentiles), every posterior of a network from
// cold (read, plan, answer), BIF and UAI reading, and CSV learning throughput.
//
// ALARM is read from $COPLAN_BN_ALARM, else ../shared/data/bif/alarm.bif next to the sources;
// when absent, its benchmarks report an error saying so. The cold and reading benchmarks run on
// every .bif of ../shared/data/bif and of $COPLAN_BIF_DIR (one benchmark per file).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/compiled_query.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/junction_tree.hpp"
#include "runtime/bn/learning.hpp"
#include "runtime/bn/marginals.hpp"
#include "runtime/bn/paper_models.hpp"
#include "runtime/bn/uai.hpp"

namespace bn = coplan::bn;

namespace {

void BM_CompiledQueryRobot(benchmark::State& state) {
  bn::Network net = bn::robot_affordance_model();
  auto cq = bn::CompiledQuery::compile(net, "Action", {"ObjectId", "Effect"});
  int values[2] = {0, 0};
  int k = 0;
  for (auto _ : state) {
    values[0] = k & 3;
    values[1] = (k >> 2) & 3;
    ++k;
    benchmark::DoNotOptimize(cq->argmax(values, 0.5));
  }
}
BENCHMARK(BM_CompiledQueryRobot);

void BM_CompiledQueryHuman(benchmark::State& state) {
  bn::Network net = bn::human_affordance_model();
  auto cq = bn::CompiledQuery::compile(net, "Action", {"ObjectId", "ObjectPosition", "Effect"});
  int values[3] = {0, 0, 0};
  int k = 0;
  for (auto _ : state) {
    values[0] = k & 3;
    values[1] = (k >> 2) & 1;
    values[2] = (k >> 3) & 1;
    ++k;
    benchmark::DoNotOptimize(cq->posterior(values)[1]);
  }
}
BENCHMARK(BM_CompiledQueryHuman);

void BM_EngineQueryHuman(benchmark::State& state) {
  bn::Network net = bn::human_affordance_model();
  bn::Engine engine(net);
  bn::Evidence ev = {{0, 1}, {1, 1}, {2, 0}};
  std::vector<double> out(2);
  for (auto _ : state) benchmark::DoNotOptimize(engine.posterior(3, ev, out));
}
BENCHMARK(BM_EngineQueryHuman);

std::string alarm_path() {
  if (const char* env = std::getenv("COPLAN_BN_ALARM")) return env;
  return COPLAN_SOURCE_DIR "/../shared/data/bif/alarm.bif";
}

struct AlarmQuery {
  bn::NodeId target;
  bn::Evidence evidence;
};

// Random queries: a target and 3 other nodes observed at values sampled from the network, so that
// the evidence is possible.
std::vector<AlarmQuery> alarm_queries(const bn::Network& net, int count) {
  std::mt19937 rng(7);
  std::vector<AlarmQuery> out;
  std::vector<int> a(static_cast<std::size_t>(net.size()));
  while (static_cast<int>(out.size()) < count) {
    for (bn::NodeId n : net.topological_order()) {
      std::discrete_distribution<int> d(net.cpt(n) + net.row_of(n, a) * net.cardinality(n),
                                        net.cpt(n) + (net.row_of(n, a) + 1) * net.cardinality(n));
      a[static_cast<std::size_t>(n)] = d(rng);
    }
    std::vector<bn::NodeId> ids(static_cast<std::size_t>(net.size()));
    for (bn::NodeId i = 0; i < net.size(); ++i) ids[static_cast<std::size_t>(i)] = i;
    std::shuffle(ids.begin(), ids.end(), rng);
    AlarmQuery q{ids[0], {}};
    for (int k = 1; k <= 3; ++k)
      q.evidence.push_back({ids[static_cast<std::size_t>(k)],
                            a[static_cast<std::size_t>(ids[static_cast<std::size_t>(k)])]});
    out.push_back(q);
  }
  return out;
}

// range(0) = 1: every query reuses a cached plan (warm); 0: the plan cache is cleared first (cold).
void BM_AlarmPosterior(benchmark::State& state) {
  if (!std::filesystem::exists(alarm_path())) {
    state.SkipWithError(
        ("ALARM network not found at " + alarm_path() + " (set COPLAN_BN_ALARM)").c_str());
    return;
  }
  auto net = bn::read_bif_file(alarm_path());
  if (!net) {
    state.SkipWithError(net.error().describe().c_str());
    return;
  }
  const bool warm = state.range(0) == 1;
  auto queries = alarm_queries(*net, 256);
  bn::Engine engine(*net);
  std::vector<double> out(8);
  std::size_t k = 0;
  for (auto _ : state) {
    const AlarmQuery& q = queries[k++ % queries.size()];
    if (!warm) engine.clear_cache();
    benchmark::DoNotOptimize(engine.posterior(
        q.target, q.evidence,
        std::span<double>(out.data(), static_cast<std::size_t>(net->cardinality(q.target)))));
  }
}
BENCHMARK(BM_AlarmPosterior)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// Times each iteration on its own and reports percentiles (µs) as counters: p50, p90, p99 and max
// of the thread's CPU time (what the computation costs, without preemption on a shared
// machine), and wall_p50, wall_p99.
class Percentiles {
 public:
  void start() {
    wall_ = std::chrono::steady_clock::now();
    cpu_ = thread_cpu_us();
  }
  void stop() {
    cpu_samples_.push_back(thread_cpu_us() - cpu_);
    wall_samples_.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - wall_)
            .count());
  }
  void report(benchmark::State& state) {
    if (cpu_samples_.empty()) return;
    state.counters["p50_us"] = at(cpu_samples_, 0.50);
    state.counters["p90_us"] = at(cpu_samples_, 0.90);
    state.counters["p99_us"] = at(cpu_samples_, 0.99);
    state.counters["max_us"] = at(cpu_samples_, 1.0);
    state.counters["wall_p50_us"] = at(wall_samples_, 0.50);
    state.counters["wall_p99_us"] = at(wall_samples_, 0.99);
  }

 private:
  static double thread_cpu_us() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) / 1e3;
  }
  static double at(std::vector<double>& samples, double q) {
    std::sort(samples.begin(), samples.end());
    return samples[std::min(samples.size() - 1,
                            static_cast<std::size_t>(q * static_cast<double>(samples.size())))];
  }

  std::chrono::steady_clock::time_point wall_;
  double cpu_ = 0;
  std::vector<double> cpu_samples_, wall_samples_;
};

std::optional<bn::Network> alarm_or_skip(benchmark::State& state) {
  if (!std::filesystem::exists(alarm_path())) {
    state.SkipWithError(
        ("ALARM network not found at " + alarm_path() + " (set COPLAN_BN_ALARM)").c_str());
    return std::nullopt;
  }
  auto net = bn::read_bif_file(alarm_path());
  if (!net) {
    state.SkipWithError(net.error().describe().c_str());
    return std::nullopt;
  }
  return std::move(*net);
}

// A fresh plan for every query (3 evidence), timed one by one.
void BM_AlarmFreshPlanPercentiles(benchmark::State& state) {
  auto net = alarm_or_skip(state);
  if (!net) return;
  auto queries = alarm_queries(*net, 256);
  bn::Engine engine(*net);
  std::vector<double> out(8);
  std::size_t k = 0;
  Percentiles p;
  for (auto _ : state) {
    const AlarmQuery& q = queries[k++ % queries.size()];
    engine.clear_cache();
    p.start();
    benchmark::DoNotOptimize(engine.posterior(
        q.target, q.evidence,
        std::span<double>(out.data(), static_cast<std::size_t>(net->cardinality(q.target)))));
    p.stop();
  }
  p.report(state);
}
BENCHMARK(BM_AlarmFreshPlanPercentiles)->Unit(benchmark::kMicrosecond);

// Every posterior of ALARM given 3 evidence, the engine warm: range(0) = 0, one cached
// variable-elimination plan per node; 1, the network's junction tree compiled once and
// calibrated per evidence.
void BM_AlarmAllPosteriorsPercentiles(benchmark::State& state) {
  auto net = alarm_or_skip(state);
  if (!net) return;
  auto queries = alarm_queries(*net, 256);
  bn::Engine engine(*net);
  auto tree = bn::JunctionTree::compile(*net);
  if (!tree) {
    state.SkipWithError(tree.error().describe().c_str());
    return;
  }
  std::vector<double> out(8);
  const bool use_tree = state.range(0) == 1;
  auto all = [&](const bn::Evidence& ev) {
    if (use_tree) {
      if (!tree->calibrate(ev)) return;
      for (bn::NodeId n = 0; n < net->size(); ++n)
        tree->posterior(
            n, std::span<double>(out.data(), static_cast<std::size_t>(net->cardinality(n))));
    } else {
      for (bn::NodeId n = 0; n < net->size(); ++n) {
        benchmark::DoNotOptimize(engine.posterior(
            n, ev, std::span<double>(out.data(), static_cast<std::size_t>(net->cardinality(n)))));
      }
    }
  };
  // Evidence of the same shape (the same 3 nodes), values varying: the cached case.
  for (const AlarmQuery& q : queries) all(q.evidence);
  std::size_t k = 0;
  Percentiles p;
  for (auto _ : state) {
    const AlarmQuery& q = queries[k++ % queries.size()];
    p.start();
    all(q.evidence);
    benchmark::DoNotOptimize(out.data());
    p.stop();
  }
  p.report(state);
}
BENCHMARK(BM_AlarmAllPosteriorsPercentiles)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// A CSV of `rows` complete observations of the human model.
std::string human_csv(int rows) {
  bn::Network net = bn::human_affordance_model();
  std::mt19937 rng(3);
  std::string csv = "ObjectId,ObjectPosition,Effect,Action\n";
  for (int r = 0; r < rows; ++r) {
    int part = static_cast<int>(rng() % 4), pos = static_cast<int>(rng() % 2),
        eff = static_cast<int>(rng() % 2);
    int act = (pos == 1) == (rng() % 10 != 0);
    csv += net.node(0).values[static_cast<std::size_t>(part)] + "," +
           net.node(1).values[static_cast<std::size_t>(pos)] + "," +
           net.node(2).values[static_cast<std::size_t>(eff)] + "," +
           net.node(3).values[static_cast<std::size_t>(act)] + "\n";
  }
  return csv;
}

void BM_LearnCsvHuman(benchmark::State& state) {
  const int rows = static_cast<int>(state.range(0));
  const std::string csv = human_csv(rows);
  bn::Network net = bn::human_affordance_model();
  for (auto _ : state) {
    auto report = bn::learn_from_csv(net, csv, {});
    benchmark::DoNotOptimize(report->log_likelihood);
  }
  state.SetItemsProcessed(state.iterations() * rows);
  state.SetBytesProcessed(state.iterations() * static_cast<long>(csv.size()));
}
BENCHMARK(BM_LearnCsvHuman)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every posterior without evidence from nothing: read the file, plan, answer, as `coplan bn query
// --all` does (posteriors(): per-node elimination or a junction tree, whichever costs less;
// counter `tree` = 1 when the tree answered). range: 1 forces the junction tree, for comparison.
void BM_ColdAllMarginals(benchmark::State& state, std::filesystem::path path, bool force_tree) {
  const std::string text = read_text(path);
  Percentiles p;
  for (auto _ : state) {
    p.start();
    auto net = bn::read_bif(text, path.string());
    if (!net) {
      state.SkipWithError(net.error().describe().c_str());
      return;
    }
    std::vector<bn::NodeId> nodes;
    for (bn::NodeId n = 0; n < net->size(); ++n) nodes.push_back(n);
    if (force_tree) {
      auto tree = bn::JunctionTree::compile(*net);
      if (!tree || !tree->calibrate({})) {
        state.SkipWithError("no junction tree within its budget");
        return;
      }
      std::vector<double> out;
      for (bn::NodeId n : nodes) {
        out.resize(static_cast<std::size_t>(net->cardinality(n)));
        tree->posterior(n, out);
      }
      benchmark::DoNotOptimize(out.data());
      state.counters["tree"] = 1;
    } else {
      auto answers = bn::posteriors(*net, nodes, {});
      if (!answers) {
        state.SkipWithError(answers.error().describe().c_str());
        return;
      }
      benchmark::DoNotOptimize(answers->posteriors.data());
      state.counters["tree"] = answers->method == bn::MarginalMethod::junction_tree;
    }
    p.stop();
  }
  p.report(state);
}

// The method chooser against both methods, on a network read beforehand, every posterior without
// evidence: each iteration answers once by posteriors() (the chooser), once by the junction tree
// (compile, calibrate, every posterior) and once by variable elimination (a new engine, a plan
// and a run per node), in turn, so that all three see the same load. Counters: the median CPU
// time of each (chooser_us, tree_us, elimination_us; tree_us is 0 when the tree is over its
// budget), `tree` = 1 when the chooser took the tree, and `ratio` = chooser / the faster method.
void BM_MarginalsChoice(benchmark::State& state, std::filesystem::path path) {
  auto net = bn::read_bif_file(path.string());
  if (!net) {
    state.SkipWithError(net.error().describe().c_str());
    return;
  }
  std::vector<bn::NodeId> nodes;
  for (bn::NodeId n = 0; n < net->size(); ++n) nodes.push_back(n);
  const bool has_tree = bn::JunctionTree::compile(*net).ok();
  std::vector<double> chooser, tree, elimination;
  auto cpu_us = [] {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) / 1e3;
  };
  bool took_tree = false;
  // Each method returns what posteriors() returns: one vector per node.
  std::vector<std::vector<double>> answer;
  auto by_chooser = [&] {
    auto answers = bn::posteriors(*net, nodes, {});
    if (!answers) return false;
    took_tree = answers->method == bn::MarginalMethod::junction_tree;
    answer = std::move(answers->posteriors);
    return true;
  };
  auto by_tree = [&] {
    auto jt = bn::JunctionTree::compile(*net);
    if (!jt || !jt->calibrate({})) return false;
    answer.clear();
    for (bn::NodeId n : nodes) answer.push_back(jt->posterior(n));
    return true;
  };
  auto by_elimination = [&] {
    bn::Engine engine(*net);
    answer.clear();
    for (bn::NodeId n : nodes) {
      auto post = engine.posterior(n, {});
      if (!post) return false;
      answer.push_back(std::move(*post));
    }
    return true;
  };
  std::size_t k = 0;
  for (auto _ : state) {
    // The three in turn, starting with a different one each time (no method always runs on the
    // caches another left).
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t which = (k + i) % 3;
      if (which == 1 && !has_tree) continue;
      const double t0 = cpu_us();
      const bool ok = which == 0 ? by_chooser() : which == 1 ? by_tree() : by_elimination();
      const double t = cpu_us() - t0;
      if (!ok) {
        state.SkipWithError("a method failed");
        return;
      }
      benchmark::DoNotOptimize(answer.data());
      (which == 0 ? chooser : which == 1 ? tree : elimination).push_back(t);
    }
    ++k;
  }
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double c = median(chooser), t = median(tree), e = median(elimination);
  state.counters["chooser_us"] = c;
  state.counters["tree_us"] = t;
  state.counters["elimination_us"] = e;
  state.counters["tree"] = took_tree;
  state.counters["ratio"] = c / (has_tree ? std::min(t, e) : e);
}

void BM_ReadBif(benchmark::State& state, std::filesystem::path path) {
  const std::string text = read_text(path);
  for (auto _ : state) benchmark::DoNotOptimize(bn::read_bif(text, path.string()));
  state.SetBytesProcessed(state.iterations() * static_cast<long>(text.size()));
}

void BM_ReadUai(benchmark::State& state, std::filesystem::path path) {
  auto net = bn::read_bif_file(path.string());
  if (!net) {
    state.SkipWithError(net.error().describe().c_str());
    return;
  }
  const std::string text = bn::write_uai(*net);
  for (auto _ : state) benchmark::DoNotOptimize(bn::read_uai(text, "x.uai"));
  state.SetBytesProcessed(state.iterations() * static_cast<long>(text.size()));
}

void register_network_benchmarks() {
  std::vector<std::filesystem::path> dirs{COPLAN_SOURCE_DIR "/../shared/data/bif"};
  if (const char* env = std::getenv("COPLAN_BIF_DIR")) dirs.emplace_back(env);
  std::vector<std::filesystem::path> files;
  for (const auto& dir : dirs) {
    if (!std::filesystem::is_directory(dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() == ".bif") files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) {
    return a.stem() != b.stem() ? a.stem() < b.stem() : a < b;
  });
  for (const auto& f : files) {
    const std::string name = f.stem().string();
    benchmark::RegisterBenchmark(("BM_ColdAllMarginals/" + name).c_str(), BM_ColdAllMarginals, f,
                                 false)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_ColdAllMarginalsTree/" + name).c_str(), BM_ColdAllMarginals,
                                 f, true)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_MarginalsChoice/" + name).c_str(), BM_MarginalsChoice, f)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_ReadBif/" + name).c_str(), BM_ReadBif, f)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_ReadUai/" + name).c_str(), BM_ReadUai, f)
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_network_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
