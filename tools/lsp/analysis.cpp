#include "tools/lsp/analysis.hpp"

#include <filesystem>

#include "compiler/parser/parser.hpp"
#include "compiler/support/file_reader.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

namespace fs = std::filesystem;

std::string resolve_import(const std::string& importer, const std::string& path,
                           const std::string& stdlib_dir) {
  std::string p = path;
  if (fs::path(p).extension() != ".task") p += ".task";
  if (p.rfind("std/", 0) == 0) return canonical_path(stdlib_dir + "/" + p.substr(4));
  if (fs::path(p).is_absolute()) return canonical_path(p);
  return canonical_path((fs::path(importer).parent_path() / p).lexically_normal().string());
}

namespace {

constexpr std::size_t kMaxScannedFile = 64u << 20;

// A file on disk scanned for its imports; the loader reports what cannot be read.
std::optional<std::string> read_file(const std::string& path) {
  FileReadError error;
  return read_regular_file(path, kMaxScannedFile, error);
}

// Orders the open documents that `root` reaches (through open or disk files) so that each comes
// after the open documents it imports; the loader then finds them already loaded.
class LoadOrder {
 public:
  LoadOrder(const DocumentStore& docs, std::string stdlib)
      : docs_(docs), stdlib_(std::move(stdlib)) {}

  std::vector<std::pair<std::string, std::string>> from(const Document& root) {
    visit(root.path);
    return std::move(order_);
  }

 private:
  void visit(const std::string& path) {
    if (!seen_.insert(path).second) return;
    const Document* open = docs_.find_path(path);
    std::optional<std::string> text = open ? std::optional(open->text) : read_file(path);
    if (!text) return;
    for (const auto& imp : scan_imports(*text)) visit(resolve_import(path, imp, stdlib_));
    if (open) order_.emplace_back(open->path, open->text);
  }

  const DocumentStore& docs_;
  std::string stdlib_;
  std::set<std::string> seen_;
  std::vector<std::pair<std::string, std::string>> order_;
};

// Brackets nested deeper than this are refused before parsing: the recursive-descent parser
// would run out of stack long before a person could write such a file.
constexpr std::size_t kMaxNesting = 1000;

// The offset of the first bracket nested deeper than kMaxNesting, if any.
std::optional<uint32_t> too_deep(std::string_view text) {
  auto comments = scan_comments(text);
  std::size_t depth = 0, c = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (c < comments.size() && comments[c].begin == i) {
      i = std::max<std::size_t>(comments[c++].end, i + 1) - 1;
    } else if (text[i] == '(' || text[i] == '{') {
      if (++depth > kMaxNesting) return static_cast<uint32_t>(i);
    } else if ((text[i] == ')' || text[i] == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

// The result for a document that is not parsed: its text and one syntax error.
FrontEndResult refused(const std::string& path, const std::string& text, uint32_t at) {
  FrontEndResult r;
  Program& p = *r.program;
  uint32_t file = p.sources.add(path, text);
  p.modules.push_back(ast::Module(file));
  p.imports.emplace_back();
  p.roots.push_back(0);
  p.failed_roots.push_back(false);
  p.visible = {{true}};
  r.diagnostics.report("E0001", {file, at, at + 1},
                       "brackets are nested more than " + std::to_string(kMaxNesting) +
                           " levels deep here; the file is not parsed");
  return r;
}

}  // namespace

Analysis::Analysis(const DocumentStore& docs, const Document& doc, const LoadOptions& options,
                   int threads) {
  std::string stdlib = options.stdlib_dir.empty() ? default_stdlib_dir() : options.stdlib_dir;
  auto files = LoadOrder(docs, stdlib).from(doc);
  if (files.empty() || files.back().first != doc.path) files.emplace_back(doc.path, doc.text);
  // An imported open document that is too deep is read from disk instead.
  std::erase_if(files, [&](const auto& f) { return f.first != doc.path && too_deep(f.second); });
  FrontEndOptions fe;
  fe.load = options;
  fe.threads = threads;
  auto deep = too_deep(doc.text);
  result_ = deep ? refused(doc.path, doc.text, *deep) : run_front_end_texts(files, fe);
  module_ = result_.program->roots.back();
  file_ = result_.program->modules[module_].file;
  for (uint32_t f = 0; f < sources().size(); ++f) {
    paths_.push_back(f == file_ ? doc.path : canonical_path(sources().file(f).path));
  }
  for (const auto& m : program().modules) depends_.insert(paths_[m.file]);
}

SyntaxTree::SyntaxTree(const std::string& path, const std::string& text, long long version)
    : version_(version) {
  file_ = sources_.add(path, text);
  module_ = ast::Module(file_);
  const std::string& t = sources_.file(file_).text;
  if (find_invalid_utf8(t) || t.find('\0') != std::string::npos || too_deep(t)) {
    errors_ = true;
    return;
  }
  DiagnosticSink sink;
  module_ = parse_module(sources_, file_, sink);
  errors_ = sink.has_errors();
}

std::optional<uint32_t> Analysis::file_of(const std::string& path) const {
  for (uint32_t f = 0; f < paths_.size(); ++f) {
    if (paths_[f] == path) return f;
  }
  return std::nullopt;
}

const Index& Analysis::index() const {
  if (!index_) index_ = std::make_unique<Index>(program(), model());
  return *index_;
}

}  // namespace coplan::lsp
