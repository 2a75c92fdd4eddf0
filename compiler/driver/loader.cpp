#include "compiler/driver/loader.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>

#include "compiler/parser/parser.hpp"
#include "compiler/support/file_reader.hpp"

namespace coplan {

namespace fs = std::filesystem;

namespace {

std::optional<fs::path> executable_dir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return std::nullopt;
  return exe.parent_path();
}

bool is_stdlib(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "agents.task", ec);
}

}  // namespace

std::string default_stdlib_dir() {
  if (const char* env = std::getenv("COPLAN_STDLIB"); env && *env) return env;
  auto dir = executable_dir();
  if (!dir) return "share/coplan/stdlib";
  // Installed: PREFIX/bin/coplan and PREFIX/share/coplan/stdlib. In a build tree inside the
  // source tree (build/tools/coplan/coplan): the source tree's stdlib above it.
  for (fs::path d = *dir;; d = d.parent_path()) {
    for (const fs::path& candidate : {d / "share" / "coplan" / "stdlib", d / "stdlib"}) {
      if (is_stdlib(candidate)) return candidate.string();
    }
    if (d == d.parent_path() || d.empty()) break;
  }
  return (dir->parent_path() / "share" / "coplan" / "stdlib").string();
}

std::string module_identity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    return "inode:" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  }
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return "path:" + (ec ? path : p.string());
}

namespace {

std::string canonical_dir(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return (ec ? fs::path(path) : p).parent_path().string();
}

std::string display_path(const std::string& path) {
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) return path;
  fs::path rel = abs.lexically_relative(fs::current_path(ec));
  if (!ec && !rel.empty() && *rel.begin() != "..") return rel.string();
  return abs.string();
}

}  // namespace

Loader::Loader(Program& program, DiagnosticSink& sink, LoadOptions options)
    : program_(program), sink_(sink), options_(std::move(options)) {
  if (options_.stdlib_dir.empty()) options_.stdlib_dir = default_stdlib_dir();
}

bool Loader::read(const std::string& path, SourceRange site, std::string& text) {
  std::string shown = display_path(path);
  FileReadError error;
  auto content = read_regular_file(path, options_.max_file_bytes, error);
  if (content) {
    text = std::move(*content);
    return true;
  }
  switch (error.kind) {
    case ReadFailure::too_large:
      sink_.report("E0004", site, describe_read_error(shown, error));
      break;
    case ReadFailure::not_regular:
      sink_
          .report("E0002", site,
                  "cannot read '" + shown + "': " + error.reason + ", not a task file")
          .note("only regular files, or symbolic links to them, are read as task files");
      break;
    default:
      sink_.report("E0002", site, "cannot read '" + shown + "': " + error.reason);
      break;
  }
  return false;
}

uint32_t Loader::parse(const std::string& shown, const std::string& key, const std::string& dir,
                       std::string text) {
  uint32_t file = program_.sources.add(shown, std::move(text));
  const std::string& t = program_.sources.file(file).text;
  auto module_id = static_cast<uint32_t>(program_.modules.size());
  keys_.push_back(key);
  dirs_.push_back(dir);
  state_.push_back(0);
  program_.imports.emplace_back();
  if (auto nul = t.find('\0'); nul != std::string::npos) {
    sink_.report(
        "E0003", {file, static_cast<uint32_t>(nul), static_cast<uint32_t>(nul)},
        "'" + shown + "' looks like a binary file (it contains a NUL byte), not a task file");
    program_.modules.push_back(ast::Module(file));
  } else if (auto bad = find_invalid_utf8(t)) {
    sink_.report(
        "E0003", {file, static_cast<uint32_t>(*bad), static_cast<uint32_t>(*bad)},
        "'" + shown + "' is not valid UTF-8 (invalid byte sequence here); save it as UTF-8");
    program_.modules.push_back(ast::Module(file));
  } else {
    program_.modules.push_back(parse_module(program_.sources, file, sink_, options_.parse));
  }
  return module_id;
}

std::string Loader::resolve_import(const std::string& importer_dir, const std::string& path) const {
  std::string p = path;
  if (fs::path(p).extension() != ".task") p += ".task";
  if (p.rfind("std/", 0) == 0) return options_.stdlib_dir + "/" + p.substr(4);
  if (fs::path(p).is_absolute()) return p;
  return (fs::path(importer_dir) / p).lexically_normal().string();
}

int Loader::load(const std::string& path, const std::string& key, SourceRange site) {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] != key) continue;
    if (state_[i] == 0) return -2 - static_cast<int>(i);  // a cycle through module i
    return static_cast<int>(i);
  }
  std::string text;
  if (!read(path, site, text)) return -1;
  uint32_t module = parse(display_path(path), key, canonical_dir(path), std::move(text));
  walk_imports(module);
  return static_cast<int>(module);
}

void Loader::walk_imports(uint32_t module) {
  stack_.push_back(module);
  load_imports(module);
  stack_.pop_back();
  state_[module] = 1;
}

void Loader::load_imports(uint32_t module) {
  if (!options_.follow_imports) return;
  std::string dir = dirs_[module];
  // Copy what is needed: loading may grow program_.modules.
  std::vector<std::pair<std::string, SourceRange>> imports;
  for (const auto& d : program_.modules[module].decls) {
    if (const auto* imp = std::get_if<ast::ImportDecl>(&d.node)) {
      imports.emplace_back(imp->path, imp->path_range);
    }
  }
  for (const auto& [path, range] : imports) {
    std::string resolved = resolve_import(dir, path);
    std::error_code ec;
    if (!fs::exists(resolved, ec)) {
      auto& d = sink_.report("E0101", range, "cannot find module \"" + path + "\"");
      d.note("looked for '" + display_path(resolved) + "'");
      if (path.rfind("std/", 0) == 0) d.note("the standard library is " + options_.stdlib_dir);
      continue;
    }
    int id = load(resolved, module_identity(resolved), range);
    if (id <= -2) {
      uint32_t target = static_cast<uint32_t>(-2 - id);
      auto& d =
          sink_.report("E0104", range, "import cycle: \"" + path + "\" imports this module back");
      for (auto it = stack_.rbegin(); it != stack_.rend(); ++it) {
        d.note("via " + program_.sources.file(program_.modules[*it].file).path);
        if (*it == target) break;
      }
      continue;
    }
    if (id >= 0) program_.imports[module].push_back(static_cast<uint32_t>(id));
  }
}

bool Loader::load_root(const std::string& path) {
  std::string key = module_identity(path);
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) {
      program_.roots.push_back(static_cast<uint32_t>(i));
      program_.failed_roots.push_back(false);
      return true;
    }
  }
  std::string text;
  // A file that cannot be read still gets a source entry so the diagnostic has a place.
  uint32_t placeholder = program_.sources.add(path, "");
  SourceRange site{placeholder, 0, 0};
  if (!read(path, site, text)) {
    program_.failed_roots.push_back(true);
    return false;
  }
  uint32_t module = parse(display_path(path), key, canonical_dir(path), std::move(text));
  walk_imports(module);
  program_.roots.push_back(module);
  program_.failed_roots.push_back(false);
  return true;
}

uint32_t Loader::load_text(const std::string& path, std::string text) {
  // The text stands for the file at `path` when there is one: imports of that file reach it.
  std::string key = module_identity(path);
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) key = "text:" + std::to_string(keys_.size()) + ":" + path;
  }
  uint32_t module = parse(path, key, canonical_dir(path), std::move(text));
  walk_imports(module);
  program_.roots.push_back(module);
  program_.failed_roots.push_back(false);
  return module;
}

void compute_visibility(Program& program) {
  std::size_t n = program.modules.size();
  program.visible.assign(n, std::vector<bool>(n, false));
  for (std::size_t m = 0; m < n; ++m) {
    std::vector<uint32_t> todo{static_cast<uint32_t>(m)};
    while (!todo.empty()) {
      uint32_t x = todo.back();
      todo.pop_back();
      if (program.visible[m][x]) continue;
      program.visible[m][x] = true;
      for (uint32_t y : program.imports[x]) todo.push_back(y);
    }
  }
}

void Loader::finish() {
  compute_visibility(program_);
}

}  // namespace coplan
