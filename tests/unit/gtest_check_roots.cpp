// Properties of checking many roots at once (run_front_end_per_root), over seeded random
// programs: a DAG of modules in a directory and a subdirectory, imports and roots spelt in
// different ways (relative, with ./ and .., through a symbolic link to the directory, by a
// hard link), names used that the user may or may not see, and the same name declared in
// several modules. For every case:
//   - each file reached is loaded once (program modules = distinct files);
//   - no diagnostic is reported twice;
//   - the diagnostics are those of checking, on its own, each root that no other root imports
//     together with the roots it imports;
//   - checking one root is what the whole-program front end reports for it.
// COPLAN_CHECK_ROOTS_CASES=N runs N cases (default 300); COPLAN_CHECK_ROOTS_SEED=S another seed.
// A failing case is written to check_roots_failure_<seed>/ next to the test, to be kept under
// tests/data/check/.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/frontend.hpp"

namespace check_roots_test {

namespace fs = std::filesystem;

constexpr uint32_t kSeed = 20261217;
constexpr int kDefaultCases = 300;

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

struct Case {
  fs::path dir;
  int modules = 0;
  std::vector<std::vector<int>> imports;  // module -> imported modules (lower numbers)
  std::vector<std::string> roots;         // paths as given
  std::vector<int> root_modules;
  std::vector<std::string> texts;
};

fs::path module_path(const Case& c, int m) {
  return c.dir / (m % 2 ? "sub" : "top") / ("m" + std::to_string(m) + ".task");
}

// How module `from` names module `to` in an import.
std::string import_spelling(const Case& c, int from, int to, std::mt19937& rng) {
  bool same = (from % 2) == (to % 2);
  std::string name = "m" + std::to_string(to) + ".task";
  std::string other = to % 2 ? "sub" : "top";
  switch (rng() % 3) {
    case 0:
      return same ? name : "../" + other + "/" + name;
    case 1:
      return same ? "./" + name : "./../" + other + "/" + name;
    default:
      return (module_path(c, to)).string();  // absolute
  }
}

// The modules a module reaches through its imports, itself included.
std::set<int> closure(const Case& c, int m) {
  std::set<int> out;
  std::vector<int> todo{m};
  while (!todo.empty()) {
    int x = todo.back();
    todo.pop_back();
    if (!out.insert(x).second) continue;
    for (int y : c.imports[x]) todo.push_back(y);
  }
  return out;
}

Case generate(const fs::path& dir, std::mt19937& rng) {
  Case c;
  c.dir = dir;
  fs::create_directories(dir / "top");
  fs::create_directories(dir / "sub");
  fs::create_directory_symlink(dir / "top", dir / "alias");
  fs::create_directories(dir / "hard");
  c.modules = 2 + static_cast<int>(rng() % 5);
  c.imports.resize(c.modules);
  for (int m = 0; m < c.modules; ++m) {
    std::string text;
    for (int j = 0; j < m; ++j) {
      if (rng() % 3 == 0) {
        c.imports[m].push_back(j);
        text += "import \"" + import_spelling(c, m, j, rng) + "\";\n";
      }
    }
    text += "type T" + std::to_string(m) + ";\n";
    if (rng() % 3 == 0) text += "type Shared;\n";  // a duplicate when two of them meet
    // An object of a type of this module, of one it imports, or of any module (an unknown
    // name unless that module is reachable).
    int of = static_cast<int>(rng() % static_cast<unsigned>(c.modules));
    if (rng() % 2 == 0 && !c.imports[m].empty()) {
      of = c.imports[m][rng() % c.imports[m].size()];
    }
    text += "object o" + std::to_string(m) + " : T" + std::to_string(of) + ";\n";
    if (rng() % 4 == 0)
      text += "predicate idle" + std::to_string(m) + "(x: T" + std::to_string(m) + ");\n";
    c.texts.push_back(text);
    std::ofstream(module_path(c, m)) << text;
  }
  int roots = 1 + static_cast<int>(rng() % static_cast<unsigned>(c.modules));
  for (int i = 0; i < roots; ++i) {
    int m = static_cast<int>(rng() % static_cast<unsigned>(c.modules));
    fs::path p = module_path(c, m);
    std::string given;
    switch (rng() % 4) {
      case 0:
        given = p.string();
        break;
      case 1:
        given = (p.parent_path() / "." / p.filename()).string();
        break;
      case 2:
        // Through the symbolic link to top/ (a module of top only).
        given = m % 2 ? p.string() : (dir / "alias" / p.filename()).string();
        break;
      default: {
        // By a hard link, for a module without imports (its imports would resolve from the
        // hard link's directory, which is another one).
        if (!c.imports[m].empty()) {
          given = p.string();
          break;
        }
        fs::path link = dir / "hard" / p.filename();
        if (!fs::exists(link)) fs::create_hard_link(p, link);
        given = link.string();
        break;
      }
    }
    c.roots.push_back(given);
    c.root_modules.push_back(m);
  }
  return c;
}

// A diagnostic, with its file named by identity so that spellings of one file compare equal.
using Key = std::tuple<std::string, uint32_t, uint32_t, std::string, std::string>;

// Messages name files by the path they were first reached by, which depends on which root
// reached them first: the paths in a message are replaced by the files' identities too.
std::vector<Key> keys(const coplan::FrontEndResult& r) {
  std::vector<Key> out;
  const auto& sm = r.program->sources;
  std::vector<std::pair<std::string, std::string>> names;
  for (uint32_t f = 0; f < sm.size(); ++f) {
    const std::string& p = sm.file(f).path;
    if (!p.empty()) names.emplace_back(p, "<" + coplan::module_identity(p) + ">");
  }
  std::sort(names.begin(), names.end(),
            [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  for (const auto& d : r.diagnostics.diagnostics()) {
    std::string message = d.message;
    for (const auto& [path, id] : names) {
      for (auto at = message.find(path); at != std::string::npos; at = message.find(path, at)) {
        message.replace(at, path.size(), id);
        at += id.size();
      }
    }
    out.emplace_back(coplan::module_identity(sm.file(d.range.file).path), d.range.begin,
                     d.range.end, d.code, message);
  }
  return out;
}

coplan::FrontEndResult check(const std::vector<std::string>& paths) {
  std::vector<coplan::RootInput> roots;
  for (const auto& p : paths) roots.push_back({p, std::nullopt});
  return coplan::run_front_end_per_root(std::move(roots));
}

std::string describe(const Case& c) {
  std::string s = "roots:";
  for (const auto& r : c.roots) s += " " + fs::relative(r, c.dir).string();
  s += "\n";
  for (int m = 0; m < c.modules; ++m) {
    s += "-- " + fs::relative(module_path(c, m), c.dir).string() + "\n" + c.texts[m];
  }
  return s;
}

// Returns "" or what is wrong.
std::string check_case(const Case& c) {
  auto all = check(c.roots);
  // Each file once.
  std::set<int> reached;
  for (int r : c.root_modules) {
    auto cl = closure(c, r);
    reached.insert(cl.begin(), cl.end());
  }
  if (all.program->modules.size() != reached.size()) {
    return "loaded " + std::to_string(all.program->modules.size()) + " modules for " +
           std::to_string(reached.size()) + " files";
  }
  auto got = keys(all);
  std::set<Key> unique(got.begin(), got.end());
  if (unique.size() != got.size()) return "a diagnostic is reported twice";
  // The union over the roots no other root imports, each checked alone with the roots it
  // reaches (whose lints are then reported, as when they are given together).
  std::set<int> roots(c.root_modules.begin(), c.root_modules.end());
  std::set<Key> expected;
  for (int r : roots) {
    bool covered = false;
    for (int s : roots) covered = covered || (s != r && closure(c, s).count(r));
    if (covered) continue;
    std::vector<std::string> group{module_path(c, r).string()};
    auto reach = closure(c, r);
    for (int s : roots) {
      if (s != r && reach.count(s)) group.push_back(module_path(c, s).string());
    }
    auto alone = check(group);
    auto k = keys(alone);
    expected.insert(k.begin(), k.end());
    // As the whole-program front end reports the same files, which is right for one group.
    auto merged = coplan::run_front_end(group);
    auto mk = keys(merged);
    if (std::set<Key>(mk.begin(), mk.end()) != std::set<Key>(k.begin(), k.end())) {
      return "root m" + std::to_string(r) + " differs from the whole-program front end";
    }
  }
  if (unique != expected) {
    return "got " + std::to_string(unique.size()) + " diagnostics, the roots alone give " +
           std::to_string(expected.size());
  }
  return "";
}

TEST(CheckRoots, RandomProgramsCheckEachRootOnceAndEachFileOnce) {
  const int cases = env_int("COPLAN_CHECK_ROOTS_CASES", kDefaultCases);
  const auto seed = static_cast<uint32_t>(env_int("COPLAN_CHECK_ROOTS_SEED", kSeed));
  fs::path base = fs::temp_directory_path() / ("coplan_check_roots_" + std::to_string(getpid()));
  int failures = 0;
  for (int i = 0; i < cases && failures < 3; ++i) {
    std::mt19937 rng(seed + static_cast<uint32_t>(i));
    fs::path dir = base / std::to_string(i);
    Case c = generate(dir, rng);
    std::string problem = check_case(c);
    if (!problem.empty()) {
      ++failures;
      fs::path keep = fs::current_path() / ("check_roots_failure_" + std::to_string(seed + i));
      fs::remove_all(keep);
      fs::copy(dir, keep, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
      ADD_FAILURE() << "case " << i << " (seed " << seed + i << "): " << problem << "\n"
                    << describe(c) << "kept in " << keep;
    }
    fs::remove_all(dir);
  }
  fs::remove_all(base);
}

// A library given by a hard link and imported by its other path is one module, as the
// standard library hard-linked elsewhere and imported as std/... is.
TEST(CheckRoots, HardLinkedRootIsOneModule) {
  fs::path dir = fs::temp_directory_path() / ("coplan_check_roots_hl_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  std::ofstream(dir / "a" / "lib.task") << "type Part;\n";
  fs::create_hard_link(dir / "a" / "lib.task", dir / "b" / "lib.task");
  std::ofstream(dir / "a" / "use.task") << "import \"lib.task\";\nobject bolt : Part;\n";
  auto r = check({(dir / "b" / "lib.task").string(), (dir / "a" / "use.task").string()});
  EXPECT_EQ(r.program->modules.size(), 2u);
  EXPECT_FALSE(r.diagnostics.has_errors());
  fs::remove_all(dir);
}

}  // namespace check_roots_test
