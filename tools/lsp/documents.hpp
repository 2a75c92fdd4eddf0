// The documents open in the editor: their text overrides the file on disk.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace coplan::lsp {

struct Document {
  std::string uri;
  std::string path;  // canonical file system path (or the URI for non-file schemes)
  std::string text;
  long long version = 0;
};

class DocumentStore {
 public:
  Document& open(const std::string& uri, std::string text, long long version);
  // Applies TextDocumentContentChangeEvents in order; returns nullptr for an unknown document.
  Document* change(const std::string& uri, const nlohmann::json& changes, long long version);
  void close(const std::string& uri);
  const Document* find(const std::string& uri) const;
  const Document* find_path(const std::string& path) const;
  std::vector<const Document*> all() const;

 private:
  std::map<std::string, Document> docs_;  // by URI
};

// Import paths written in a text (`import "x";`), found by a lexical scan that skips comments.
std::vector<std::string> scan_imports(std::string_view text);

}  // namespace coplan::lsp
