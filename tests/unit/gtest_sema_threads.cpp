// Semantic analysis checks operators, methods and networks on several threads when there are
// many. The diagnostics, in their order, and the model must be exactly those of one thread:
// checked on every task file of the tree, a generated domain and seeded mutants of them, with
// the work split into ranges of a single declaration.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench/task_generator.hpp"
#include "compiler/driver/loader.hpp"
#include "compiler/sema/model.hpp"

namespace coplan {
namespace {

namespace fs = std::filesystem;

std::string list(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += std::to_string(x) + ',';
  return s;
}

// The diagnostics in the order they were reported, and the model's resolved facts and flags.
std::string analysis(const Program& program, int threads) {
  DiagnosticSink sink;
  sema::AnalyzeOptions options;
  options.threads = threads;
  options.min_items_per_thread = 1;
  sema::Model m = sema::analyze(program, sink, options);
  std::ostringstream out;
  for (const auto& d : sink.diagnostics()) {
    out << d.code << ' ' << d.range.file << ':' << d.range.begin << ' ' << d.message << '\n';
    for (const auto& n : d.notes) out << "  note " << n.message << '\n';
  }
  for (const auto& t : m.types) out << "type " << t.name << ' ' << t.used << '\n';
  for (const auto& p : m.predicates)
    out << "pred " << p.name << ' ' << list(p.params) << ' ' << p.used << p.added << '\n';
  for (const auto& o : m.operators)
    out << "op " << list(o.param_types) << ' ' << list(o.performers) << ' ' << o.reached << '\n';
  for (const auto& t : m.tasks) out << "task " << list(t.methods) << ' ' << t.choose_node << '\n';
  for (const auto& n : m.networks) {
    for (const auto& b : n.nodes) {
      out << "node " << b.name << ' ' << b.values.size() << ' ' << list(b.parents) << ' '
          << (b.cpt != nullptr) << b.queried << '\n';
    }
  }
  return out.str();
}

// Returns the one-thread analysis.
std::string expect_same_analysis(const std::string& path, const std::string& text) {
  Program program;
  DiagnosticSink load_sink;
  LoadOptions options;
  options.stdlib_dir = std::string(COPLAN_SOURCE_DIR) + "/stdlib";
  Loader loader(program, load_sink, options);
  loader.load_text(path, text);
  loader.finish();
  std::string one = analysis(program, 1);
  EXPECT_EQ(one, analysis(program, 4)) << path;
  EXPECT_EQ(one, analysis(program, 8)) << path;
  return one;
}

std::string read_task_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SemaThreads, EveryTaskFileIsCheckedAsOnOneThread) {
  std::vector<fs::path> files;
  for (const char* dir : {"stdlib", "domains", "tests/golden"}) {
    for (const auto& e : fs::recursive_directory_iterator(fs::path(COPLAN_SOURCE_DIR) / dir)) {
      if (e.path().extension() == ".task") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  ASSERT_GT(files.size(), 40u);
  for (const auto& p : files) expect_same_analysis(p.string(), read_task_file(p));
}

TEST(SemaThreads, AGeneratedDomainIsCheckedAsOnOneThread) {
  std::string text = bench::generate_task_file(200 << 10);
  Program program;
  DiagnosticSink sink;
  LoadOptions options;
  options.stdlib_dir = std::string(COPLAN_SOURCE_DIR) + "/stdlib";
  Loader loader(program, sink, options);
  loader.load_text("generated.task", text);
  loader.finish();
  std::string one = analysis(program, 1);
  EXPECT_NE(one.find("op "), std::string::npos);
  EXPECT_EQ(one, analysis(program, 2));
  EXPECT_EQ(one, analysis(program, 8));
}

// Mutants make errors and warnings everywhere: unknown names, wrong arities, broken tables.
TEST(SemaThreads, MutantsAreCheckedAsOnOneThread) {
  std::string base = bench::generate_task_file(24 << 10);
  const std::vector<std::string> words = {"P1a", "done3", "op2", "N4", "Y", "x9", "p", "a", "0.7"};
  std::mt19937 rng(20261217u);
  int with_errors = 0;
  for (int i = 0; i < 60; ++i) {
    std::string t = base;
    for (int edits = 1 + static_cast<int>(rng() % 6); edits > 0; --edits) {
      std::size_t at = rng() % t.size();
      while (at < t.size() && !std::isalnum(static_cast<unsigned char>(t[at]))) ++at;
      std::size_t end = at;
      while (end < t.size() && std::isalnum(static_cast<unsigned char>(t[end]))) ++end;
      t.replace(at, end - at, words[rng() % words.size()]);
    }
    with_errors += expect_same_analysis("mutant.task", t).find("E0") != std::string::npos;
    if (HasFailure()) break;
  }
  EXPECT_GT(with_errors, 30);
}

}  // namespace
}  // namespace coplan
