// Bayesian-network engine benchmarks: compiled queries on the paper's models, general posterior
// queries on ALARM, and CSV learning throughput.
//
// ALARM is read from $COPLAN_BN_ALARM, else ../shared/data/bif/alarm.bif next to the sources;
// when absent, its benchmark reports an error saying so.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/compiled_query.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/learning.hpp"
#include "runtime/bn/paper_models.hpp"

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

}  // namespace

BENCHMARK_MAIN();
