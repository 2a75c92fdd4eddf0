// One analysis of an open document: the front end run over it and its imports, with the text of
// every open document taking the place of the file on disk.
#pragma once

#include <memory>
#include <optional>
#include <set>
#include <string>

#include "compiler/driver/frontend.hpp"
#include "tools/lsp/documents.hpp"
#include "tools/lsp/index.hpp"

namespace coplan::lsp {

class Analysis {
 public:
  // `threads`: for the front end (0: one per core).
  Analysis(const DocumentStore& docs, const Document& doc, const LoadOptions& options,
           int threads = 0);

  const Program& program() const { return *result_.program; }
  const SourceManager& sources() const { return result_.program->sources; }
  const sema::Model& model() const { return result_.model; }
  const DiagnosticSink& diagnostics() const { return result_.diagnostics; }
  uint32_t module() const { return module_; }
  uint32_t file() const { return file_; }
  const std::string& path_of(uint32_t file) const { return paths_.at(file); }
  std::optional<uint32_t> file_of(const std::string& path) const;
  // Canonical paths of every module the document sees, itself included.
  const std::set<std::string>& depends() const { return depends_; }
  const Index& index() const;  // built on first use

 private:
  FrontEndResult result_;
  uint32_t module_ = 0;
  uint32_t file_ = 0;
  std::vector<std::string> paths_;
  std::set<std::string> depends_;
  mutable std::unique_ptr<Index> index_;
};

// The syntax tree of one text, without its imports or semantic analysis: what documentSymbol,
// formatting and the other purely syntactic requests need.
class SyntaxTree {
 public:
  SyntaxTree(const std::string& path, const std::string& text, long long version);
  const SourceManager& sources() const { return sources_; }
  const ast::Module& module() const { return module_; }
  uint32_t file() const { return file_; }
  // Syntax errors (or the text is not UTF-8, or nests too deep to parse).
  bool has_errors() const { return errors_; }
  long long version() const { return version_; }

 private:
  SourceManager sources_;
  uint32_t file_ = 0;
  ast::Module module_;
  bool errors_ = false;
  long long version_ = 0;
};

// Where `import "path"` in a file at `importer` points, as the loader resolves it.
std::string resolve_import(const std::string& importer, const std::string& path,
                           const std::string& stdlib_dir);

}  // namespace coplan::lsp
