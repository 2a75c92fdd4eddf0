#include "compiler/driver/frontend.hpp"

#include <algorithm>
#include <set>
#include <tuple>

namespace coplan {

namespace {

LoadOptions load_options(const FrontEndOptions& options) {
  LoadOptions load = options.load;
  load.parse.threads = options.threads;
  return load;
}

void analyse(FrontEndResult& r, const FrontEndOptions& options) {
  sema::AnalyzeOptions analyze;
  analyze.lints = options.lints;
  analyze.threads = options.threads;
  r.model = sema::analyze(*r.program, r.diagnostics, analyze);
  r.diagnostics.sort();
}

// The roots that stand for themselves: those no other root imports. Of roots that import each
// other (an import cycle, reported by the loader), the first given stands for the others.
std::vector<uint32_t> representative_roots(const Program& program) {
  std::vector<uint32_t> roots;
  for (std::size_t i = 0; i < program.roots.size(); ++i) {
    if (program.failed_roots[i]) continue;
    uint32_t r = program.roots[i];
    if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
  }
  std::vector<uint32_t> out;
  for (std::size_t i = 0; i < roots.size(); ++i) {
    bool covered = false;
    for (std::size_t j = 0; j < roots.size() && !covered; ++j) {
      if (i == j || !program.visible[roots[j]][roots[i]]) continue;
      covered = !program.visible[roots[i]][roots[j]] || j < i;
    }
    if (!covered) out.push_back(roots[i]);
  }
  return out;
}

// What makes two diagnostics the same: the code, the place and the message. Two roots' programs
// may add different notes to one problem of a shared module (a duplicate of a declaration in
// each root): it is still reported once, with the notes of the first root that reports it.
using DiagnosticKey = std::tuple<std::string, uint32_t, uint32_t, uint32_t, std::string>;

DiagnosticKey key_of(const Diagnostic& d) {
  return {d.code, d.range.file, d.range.begin, d.range.end, d.message};
}

// Analyses the program of one representative root: the modules it reaches, moved out of the
// shared program for the time of the analysis (file ids stay as they are) and moved back.
void analyse_root(Program& shared, uint32_t root, const FrontEndOptions& options,
                  DiagnosticSink& out) {
  // The modules in the order loading the root alone would load them (the root, then each
  // import depth first, in the order written), so that what depends on the order, such as
  // which of two duplicate declarations is the first, is as when the root is checked alone.
  std::vector<uint32_t> members;  // shared module id of each module of the root's program
  std::vector<int> local(shared.modules.size(), -1);
  std::vector<std::pair<uint32_t, std::size_t>> stack{{root, 0}};
  local[root] = 0;
  members.push_back(root);
  while (!stack.empty()) {
    auto& [m, next] = stack.back();
    if (next == shared.imports[m].size()) {
      stack.pop_back();
      continue;
    }
    uint32_t i = shared.imports[m][next++];
    if (local[i] >= 0) continue;
    local[i] = static_cast<int>(members.size());
    members.push_back(i);
    stack.emplace_back(i, 0);
  }
  std::vector<uint32_t> roots;
  for (std::size_t i = 0; i < shared.roots.size(); ++i) {
    if (shared.failed_roots[i] || local[shared.roots[i]] < 0) continue;
    auto id = static_cast<uint32_t>(local[shared.roots[i]]);
    if (std::find(roots.begin(), roots.end(), id) != roots.end()) continue;
    roots.push_back(id);
  }
  sema::AnalyzeOptions analyze;
  analyze.lints = options.lints;
  analyze.threads = options.threads;
  DiagnosticSink sink;
  // The root's program is the shared one when the root reaches every module in the order they
  // were loaded and is the only root (`coplan check problem.task`): analysed in place, without
  // a copy of each source text (a second copy of a 100 MB problem) or of its line table.
  bool whole = members.size() == shared.modules.size() && roots == shared.roots &&
               std::none_of(shared.failed_roots.begin(), shared.failed_roots.end(),
                            [](bool failed) { return failed; });
  for (std::size_t i = 0; whole && i < members.size(); ++i) whole = members[i] == i;
  if (whole) {
    { sema::Model model = sema::analyze(shared, sink, analyze); }
    out.absorb(sink);
    return;
  }

  std::vector<bool> member_file(shared.sources.size(), false);
  for (uint32_t m : members) member_file[shared.modules[m].file] = true;

  Program program;
  for (uint32_t f = 0; f < shared.sources.size(); ++f) {
    const SourceFile& file = shared.sources.file(f);
    program.sources.add(file.path, member_file[f] ? file.text : std::string());
  }
  for (uint32_t m : members) {
    std::vector<uint32_t> imports;
    for (uint32_t i : shared.imports[m]) imports.push_back(static_cast<uint32_t>(local[i]));
    program.imports.push_back(std::move(imports));
  }
  program.roots = roots;
  program.failed_roots.assign(roots.size(), false);
  for (uint32_t m : members) program.modules.push_back(std::move(shared.modules[m]));
  struct MoveBack {
    Program& from;
    Program& to;
    const std::vector<uint32_t>& members;
    ~MoveBack() {
      for (std::size_t i = 0; i < members.size(); ++i) {
        to.modules[members[i]] = std::move(from.modules[i]);
      }
    }
  } move_back{program, shared, members};
  compute_visibility(program);
  { sema::Model model = sema::analyze(program, sink, analyze); }
  out.absorb(sink);
}

}  // namespace

FrontEndResult run_front_end_per_root(std::vector<RootInput> roots,
                                      const FrontEndOptions& options) {
  FrontEndResult r;
  Loader loader(*r.program, r.diagnostics, load_options(options));
  for (auto& root : roots) {
    if (root.text) {
      loader.load_text(root.path, std::move(*root.text));
    } else if (!loader.load_root(root.path)) {
      r.io_error = true;
    }
  }
  loader.finish();
  DiagnosticSink analysed;
  for (uint32_t root : representative_roots(*r.program)) {
    analyse_root(*r.program, root, options, analysed);
  }
  std::set<DiagnosticKey> seen;
  for (const auto& d : r.diagnostics.diagnostics()) seen.insert(key_of(d));
  DiagnosticSink unique;
  for (const auto& d : analysed.diagnostics()) {
    if (!seen.insert(key_of(d)).second) continue;
    Diagnostic& copy = unique.report(d.code, d.range, d.message);
    copy = d;
  }
  r.diagnostics.absorb(unique);
  r.diagnostics.sort();
  return r;
}

FrontEndResult run_front_end(const std::vector<std::string>& paths,
                             const FrontEndOptions& options) {
  FrontEndResult r;
  Loader loader(*r.program, r.diagnostics, load_options(options));
  for (const auto& p : paths) {
    if (!loader.load_root(p)) r.io_error = true;
  }
  loader.finish();
  analyse(r, options);
  return r;
}

FrontEndResult run_front_end_texts(std::vector<std::pair<std::string, std::string>> files,
                                   const FrontEndOptions& options) {
  FrontEndResult r;
  Loader loader(*r.program, r.diagnostics, load_options(options));
  for (auto& [path, text] : files) loader.load_text(path, std::move(text));
  loader.finish();
  analyse(r, options);
  return r;
}

}  // namespace coplan
