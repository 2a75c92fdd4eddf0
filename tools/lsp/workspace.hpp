// The workspace index: every `.task` file under the workspace folders, the standard library and
// what they import, each analysed as the root of its own program (as `coplan check FILE` sees
// it), reduced to its declarations and the names it uses with the declarations they refer to.
// References, rename, workspace symbols and the import quick fix read it.
//
// The first build runs on a thread of its own; afterwards the index is kept current on the
// server's thread: edits of open documents and changes on disk mark files, and the marked files
// and every file that sees them are analysed again before the next question is answered.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "compiler/driver/loader.hpp"
#include "tools/lsp/documents.hpp"
#include "tools/lsp/index.hpp"

namespace coplan::lsp {

struct LspRange {
  uint32_t start_line = 0, start_character = 0, end_line = 0, end_character = 0;
};

// A name as written in an indexed file, and the declaration it refers to.
struct IndexedName {
  uint32_t begin = 0;  // byte offset in the file
  LspRange range;
  std::string decl_path;  // canonical path of the declaring file
  uint32_t decl_begin = 0;
  bool declaration = false;
};

// A declaration of an indexed file (variables are left out).
struct IndexedSymbol {
  std::string name;
  EntityKind kind = EntityKind::Type;
  uint32_t begin = 0;
  LspRange range;
  std::string signature;
  std::string container;  // the network of a node, the node or type of a value
};

struct IndexedFile {
  std::string path;
  std::vector<IndexedName> names;  // sorted by offset
  std::vector<IndexedSymbol> symbols;
  std::set<std::string> depends;  // canonical paths of the files its program loads, itself too
  std::set<std::string> imports;  // where its own imports point, whether they exist or not
};

// What a file is for the index: whether it belongs, and why not.
struct IndexLimits {
  std::size_t max_file_bytes = 0;  // the loader's limit
  std::size_t max_files = 20000;
};

// Whether a folder is skipped by the scan: hidden (`.git`) or a build tree (`build`, `build-asan`).
bool skipped_folder(const std::string& name);
// The `.task` files below the folders, bounded: regular files (or links to them) within the
// size limit, hidden and build folders skipped, links to folders not followed, sorted.
std::vector<std::string> workspace_files(const std::vector<std::string>& folders,
                                         const IndexLimits& limits);

// Analyses one file as a root and keeps what the index needs.
IndexedFile index_file(const DocumentStore& docs, const std::string& path, const std::string& text,
                       const LoadOptions& load);

class WorkspaceIndex {
 public:
  struct Progress {
    std::size_t done = 0, total = 0;
    bool finished = false;
  };
  using ProgressSink = std::function<void(const Progress&)>;

  WorkspaceIndex(LoadOptions load, std::string stdlib_dir);
  ~WorkspaceIndex();
  WorkspaceIndex(const WorkspaceIndex&) = delete;
  WorkspaceIndex& operator=(const WorkspaceIndex&) = delete;

  // Starts the first build over the folders (canonical paths) and the standard library, with
  // the open documents as they are now; on a thread when `background`, else before returning.
  void start(std::vector<std::string> folders, DocumentStore open, bool background,
             ProgressSink progress);
  bool started() const { return started_; }
  const std::vector<std::string>& folders() const { return folders_; }
  bool in_workspace(const std::string& path) const;

  // The file changed (an open document edited, opened or closed, or the file on disk created,
  // changed or deleted).
  void changed(const std::string& path);
  // Waits for the first build, then analyses the changed files and those that see them again.
  void update(const DocumentStore& docs);

  const std::map<std::string, IndexedFile>& files() const { return files_; }

 private:
  void build(std::vector<std::string> paths, const DocumentStore& open, ProgressSink progress);
  void index_into(std::map<std::string, IndexedFile>& out, const DocumentStore& docs,
                  const std::string& path);
  // Files imported by indexed files but not indexed themselves (outside the folders).
  void index_imports(std::map<std::string, IndexedFile>& out, const DocumentStore& docs);
  bool belongs(const std::string& path, const DocumentStore& docs) const;

  LoadOptions load_;
  std::string stdlib_;
  IndexLimits limits_;
  std::vector<std::string> folders_;
  bool started_ = false;
  std::thread worker_;
  std::atomic<bool> stop_{false};
  std::map<std::string, IndexedFile> files_;  // by canonical path; the worker's until joined
  std::set<std::string> changed_;
};

}  // namespace coplan::lsp
