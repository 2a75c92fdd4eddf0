#include "tools/lsp/documents.hpp"

#include "compiler/parser/parser.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

Document& DocumentStore::open(const std::string& uri, std::string text, long long version) {
  Document& d = docs_[uri];
  d.uri = uri;
  d.path = canonical_path(uri_to_path(uri));
  d.text = std::move(text);
  d.version = version;
  return d;
}

namespace {

Position position_of(const nlohmann::json& j) {
  return {j.at("line").get<uint32_t>(), j.at("character").get<uint32_t>()};
}

void apply(std::string& text, const nlohmann::json& change) {
  const std::string& with = change.at("text").get_ref<const std::string&>();
  if (!change.contains("range") || change["range"].is_null()) {
    text = with;
    return;
  }
  const auto& r = change["range"];
  std::size_t begin = offset_at(text, position_of(r.at("start")));
  std::size_t end = offset_at(text, position_of(r.at("end")));
  replace(text, begin, std::max(begin, end), with);
}

}  // namespace

Document* DocumentStore::change(const std::string& uri, const nlohmann::json& changes,
                                long long version) {
  auto it = docs_.find(uri);
  if (it == docs_.end()) return nullptr;
  std::string text = it->second.text;
  for (const auto& c : changes) apply(text, c);  // throws on malformed changes: text unchanged
  it->second.text = std::move(text);
  it->second.version = version;
  return &it->second;
}

void DocumentStore::close(const std::string& uri) {
  docs_.erase(uri);
}

const Document* DocumentStore::find(const std::string& uri) const {
  auto it = docs_.find(uri);
  return it == docs_.end() ? nullptr : &it->second;
}

const Document* DocumentStore::find_path(const std::string& path) const {
  for (const auto& [uri, d] : docs_) {
    if (d.path == path) return &d;
  }
  return nullptr;
}

std::vector<const Document*> DocumentStore::all() const {
  std::vector<const Document*> out;
  for (const auto& [uri, d] : docs_) out.push_back(&d);
  return out;
}

std::vector<std::string> scan_imports(std::string_view text) {
  std::vector<std::string> out;
  auto comments = scan_comments(text);
  std::size_t next_comment = 0;
  for (std::size_t i = text.find("import"); i != std::string_view::npos;
       i = text.find("import", i + 1)) {
    while (next_comment < comments.size() && comments[next_comment].end <= i) ++next_comment;
    if (next_comment < comments.size() && comments[next_comment].begin <= i) continue;
    if (i > 0 && is_identifier_byte(static_cast<unsigned char>(text[i - 1]))) continue;
    std::size_t q = text.find_first_not_of(" \t\r\n", i + 6);
    if (q == std::string_view::npos || text[q] != '"') continue;
    std::size_t close = text.find_first_of("\"\n", q + 1);
    if (close == std::string_view::npos || text[close] != '"') continue;
    out.emplace_back(text.substr(q + 1, close - q - 1));
  }
  return out;
}

}  // namespace coplan::lsp
