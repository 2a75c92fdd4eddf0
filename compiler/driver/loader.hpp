// Loads a program: the root files and, transitively, every module they import. Reads files
// safely (regular files only, read without blocking and within a size limit, binary and UTF-8
// checks; see compiler/support/file_reader.hpp), resolves import paths (`std/...` from the
// standard library, anything else relative to the importing file) and detects import cycles.
// A module is its file, not the path it was named by: the same file reached by two paths (a
// symbolic link, `std/x` and `stdlib/x.task`, a hard link) is loaded once.
#pragma once

#include <string>
#include <vector>

#include "compiler/ast/ast.hpp"
#include "compiler/diagnostics/diagnostic.hpp"
#include "compiler/parser/parser.hpp"
#include "compiler/support/file_reader.hpp"

namespace coplan {

struct LoadOptions {
  std::string stdlib_dir;                             // empty: default_stdlib_dir()
  std::size_t max_file_bytes = kDefaultMaxFileBytes;  // larger inputs are refused (E0004)
  bool follow_imports = true;  // false: parse the roots alone (fmt, dump-ast)
  ParseOptions parse;          // threads for large files
};

struct Program {
  SourceManager sources;
  std::vector<ast::Module> modules;            // index = module id
  std::vector<std::vector<uint32_t>> imports;  // module id -> imported module ids
  std::vector<uint32_t> roots;                 // module ids of the files asked for
  std::vector<bool> failed_roots;              // root could not be read at all
  // visible[m][n]: module n is m itself or reachable through m's imports.
  std::vector<std::vector<bool>> visible;
};

// $COPLAN_STDLIB when set; else, searching from the running executable's directory upwards,
// the first `share/coplan/stdlib` (an installed prefix) or `stdlib` (the source tree above a
// build tree) that holds agents.task; else PREFIX/share/coplan/stdlib next to the executable.
std::string default_stdlib_dir();
// What makes two paths the same module: the device and inode of an existing file, else the
// absolute path with symbolic links resolved.
std::string module_identity(const std::string& path);
// Fills program.visible from program.imports.
void compute_visibility(Program& program);

class Loader {
 public:
  Loader(Program& program, DiagnosticSink& sink, LoadOptions options = {});
  // Loads a root file; returns false when it could not be read (an I/O error, exit code 2).
  bool load_root(const std::string& path);
  // Loads a root from text already in memory (editors, tests).
  uint32_t load_text(const std::string& path, std::string text);
  void finish();  // computes visibility; call once after the roots

 private:
  int load(const std::string& display_path, const std::string& key, SourceRange import_site);
  bool read(const std::string& path, SourceRange site, std::string& text);
  uint32_t parse(const std::string& display_path, const std::string& key, const std::string& dir,
                 std::string text);
  std::string resolve_import(const std::string& importer_dir, const std::string& path) const;
  // Loads a module's imports with the module on the cycle-detection stack, then marks it done.
  void walk_imports(uint32_t module);
  void load_imports(uint32_t module);

  Program& program_;
  DiagnosticSink& sink_;
  LoadOptions options_;
  std::vector<std::string> keys_;  // module_identity() per module
  std::vector<std::string> dirs_;  // directory its relative imports are resolved from
  std::vector<int> state_;         // 0 loading, 1 done
  std::vector<uint32_t> stack_;    // modules being loaded, for cycle reports
};

}  // namespace coplan
