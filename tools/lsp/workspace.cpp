#include "tools/lsp/workspace.hpp"

#include <algorithm>
#include <filesystem>

#include "compiler/support/file_reader.hpp"
#include "tools/lsp/analysis.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

namespace fs = std::filesystem;

bool skipped_folder(const std::string& name) {
  return (!name.empty() && name[0] == '.') || name.rfind("build", 0) == 0;
}

namespace {

bool is_task_file(const fs::directory_entry& e, const IndexLimits& limits) {
  std::error_code ec;
  if (e.path().extension() != ".task" || !e.is_regular_file(ec) || ec) return false;
  auto size = fs::file_size(e.path(), ec);
  return !ec && size <= limits.max_file_bytes;
}

bool below(const std::string& path, const std::string& dir) {
  if (dir.empty() || path.size() <= dir.size() || path.compare(0, dir.size(), dir) != 0) {
    return false;
  }
  return dir.back() == '/' || path[dir.size()] == '/';
}

LspRange lsp_range(const SourceManager& sm, uint32_t file, uint32_t begin, uint32_t end) {
  auto [l0, c0] = sm.lsp_position(file, begin);
  auto [l1, c1] = sm.lsp_position(file, std::max(begin, end));
  return {l0, c0, l1, c1};
}

std::string container_of(const Entity& e) {
  if (e.kind == EntityKind::Value) return e.type;
  if (e.kind == EntityKind::Node) {
    // `node Net.Name ...`
    std::size_t dot = e.signature.find('.');
    return dot == std::string::npos ? std::string() : e.signature.substr(5, dot - 5);
  }
  return {};
}

}  // namespace

std::vector<std::string> workspace_files(const std::vector<std::string>& folders,
                                         const IndexLimits& limits) {
  std::set<std::string> out;
  for (const auto& folder : folders) {
    std::error_code ec;
    fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec);
    for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const auto& e = *it;
      std::error_code kind_ec;
      if (e.is_directory(kind_ec) && !e.is_symlink(kind_ec)) {
        if (skipped_folder(e.path().filename().string())) it.disable_recursion_pending();
        continue;
      }
      if (is_task_file(e, limits)) out.insert(canonical_path(e.path().string()));
      if (out.size() >= limits.max_files) return {out.begin(), out.end()};
    }
  }
  return {out.begin(), out.end()};
}

IndexedFile index_file(const DocumentStore& docs, const std::string& path, const std::string& text,
                       const LoadOptions& load) {
  Document doc;
  doc.uri = path_to_uri(path);
  doc.path = path;
  doc.text = text;
  Analysis a(docs, doc, load, 1);
  const Index& ix = a.index();
  const SourceManager& sm = a.sources();
  IndexedFile f;
  f.path = path;
  f.depends = a.depends();
  for (const auto& imp : scan_imports(text)) {
    f.imports.insert(resolve_import(path, imp, load.stdlib_dir));
  }
  for (const auto& o : ix.occurrences()) {
    if (o.range.file != a.file()) continue;
    const Entity& e = ix.entities()[o.entity];
    f.names.push_back({o.range.begin, lsp_range(sm, o.range.file, o.range.begin, o.range.end),
                       a.path_of(e.range.file), e.range.begin, o.declaration});
  }
  for (const auto& e : ix.entities()) {
    if (e.range.file != a.file() || e.kind == EntityKind::Variable) continue;
    f.symbols.push_back({e.name, e.kind, e.range.begin,
                         lsp_range(sm, e.range.file, e.range.begin, e.range.end), e.signature,
                         container_of(e)});
  }
  return f;
}

WorkspaceIndex::WorkspaceIndex(LoadOptions load, std::string stdlib_dir)
    : load_(std::move(load)), stdlib_(std::move(stdlib_dir)) {
  load_.stdlib_dir = stdlib_;
  limits_.max_file_bytes = load_.max_file_bytes;
}

WorkspaceIndex::~WorkspaceIndex() {
  stop_ = true;
  if (worker_.joinable()) worker_.join();
}

bool WorkspaceIndex::in_workspace(const std::string& path) const {
  for (const auto& f : folders_) {
    if (!below(path, f)) continue;
    // Not inside a skipped folder below the workspace folder.
    fs::path rel = fs::path(path).lexically_relative(f);
    bool skipped = false;
    for (auto it = rel.begin(); it != rel.end() && std::next(it) != rel.end(); ++it) {
      skipped = skipped || skipped_folder(it->string());
    }
    if (!skipped) return true;
  }
  return false;
}

void WorkspaceIndex::start(std::vector<std::string> folders, DocumentStore open, bool background,
                           ProgressSink progress) {
  if (started_) return;
  started_ = true;
  folders_ = std::move(folders);
  std::vector<std::string> roots = folders_;
  roots.push_back(stdlib_);
  if (!background) {
    build(workspace_files(roots, limits_), open, std::move(progress));
    return;
  }
  worker_ = std::thread([this, roots, open = std::move(open), progress = std::move(progress)] {
    build(workspace_files(roots, limits_), open, progress);
  });
}

void WorkspaceIndex::build(std::vector<std::string> paths, const DocumentStore& open,
                           ProgressSink progress) {
  Progress p;
  p.total = paths.size();
  if (progress) progress(p);
  std::size_t step = std::max<std::size_t>(1, paths.size() / 10);
  for (const auto& path : paths) {
    if (stop_) return;
    index_into(files_, open, path);
    ++p.done;
    if (progress && p.done % step == 0 && p.done < p.total) progress(p);
  }
  index_imports(files_, open);
  p.finished = true;
  if (progress) progress(p);
}

void WorkspaceIndex::index_into(std::map<std::string, IndexedFile>& out, const DocumentStore& docs,
                                const std::string& path) {
  std::optional<std::string> text;
  if (const Document* d = docs.find_path(path)) {
    text = d->text;
  } else {
    FileReadError error;
    text = read_regular_file(path, limits_.max_file_bytes, error);
  }
  if (!text) {
    out.erase(path);
    return;
  }
  try {
    out[path] = index_file(docs, path, *text, load_);
  } catch (const std::exception&) {
    out.erase(path);  // not indexed; the document's own analysis reports what is wrong
  }
}

void WorkspaceIndex::index_imports(std::map<std::string, IndexedFile>& out,
                                   const DocumentStore& docs) {
  for (bool more = true; more && out.size() < limits_.max_files;) {
    more = false;
    std::set<std::string> missing;
    for (const auto& [path, f] : out) {
      for (const auto& d : f.depends) {
        if (!out.count(d)) missing.insert(d);
      }
    }
    for (const auto& path : missing) {
      if (stop_ || out.size() >= limits_.max_files) return;
      index_into(out, docs, path);
      // A file that cannot be read is not indexed: mark it so it is not tried again.
      if (!out.count(path)) out[path].path = path;
      more = true;
    }
  }
}

bool WorkspaceIndex::belongs(const std::string& path, const DocumentStore& docs) const {
  if (fs::path(path).extension() != ".task") return false;
  if (!in_workspace(path) && !below(path, stdlib_)) {
    // Outside the folders: only as an import of an indexed file.
    bool imported = false;
    for (const auto& [p, f] : files_) imported = imported || (p != path && f.depends.count(path));
    if (!imported) return false;
  }
  if (docs.find_path(path)) return true;
  std::error_code ec;
  fs::directory_entry e(path, ec);
  return !ec && is_task_file(e, limits_);
}

void WorkspaceIndex::changed(const std::string& path) {
  if (started_) changed_.insert(path);
}

void WorkspaceIndex::update(const DocumentStore& docs) {
  if (worker_.joinable()) worker_.join();
  if (changed_.empty()) return;
  // The changed files and every file that loads one of them or imports one (a file created
  // where an import pointed), until nothing is added.
  std::set<std::string> again = std::move(changed_);
  changed_.clear();
  auto touches = [&](const std::set<std::string>& paths) {
    for (const auto& p : paths) {
      if (again.count(p)) return true;
    }
    return false;
  };
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& [p, f] : files_) {
      if (!again.count(p) && (touches(f.depends) || touches(f.imports))) {
        again.insert(p);
        grew = true;
      }
    }
  }
  for (const auto& path : again) {
    if (belongs(path, docs)) {
      index_into(files_, docs, path);
    } else {
      files_.erase(path);
    }
  }
  index_imports(files_, docs);
}

}  // namespace coplan::lsp
