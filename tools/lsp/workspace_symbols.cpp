// workspace/symbol: the declarations of the workspace index and of the open documents whose
// names match the query, best matches first.
#include <algorithm>
#include <cctype>
#include <set>
#include <tuple>

#include "tools/lsp/server.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

// The most symbols one answer holds; a client asks again as the query grows.
constexpr std::size_t kMaxWorkspaceSymbols = 500;

// LSP SymbolKind values, as textDocument/documentSymbol uses them.
int symbol_kind(EntityKind k) {
  switch (k) {
    case EntityKind::Domain:
      return 2;  // Module
    case EntityKind::Network:
      return 3;  // Namespace
    case EntityKind::Problem:
      return 4;  // Package
    case EntityKind::Type:
      return 5;  // Class
    case EntityKind::Method:
      return 6;  // Method
    case EntityKind::State:
      return 7;  // Property
    case EntityKind::Node:
      return 8;  // Field
    case EntityKind::Kind:
      return 11;  // Interface
    case EntityKind::Predicate:
    case EntityKind::Operator:
      return 12;  // Function
    case EntityKind::Variable:
      return 13;  // Variable
    case EntityKind::Object:
      return 14;  // Constant
    case EntityKind::Agent:
      return 19;  // Object
    case EntityKind::Value:
      return 22;  // EnumMember
    case EntityKind::Task:
      return 24;  // Event
  }
  return 13;
}

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// How well a name matches a query, lower is better; -1: not at all. Without regard to case:
// the name itself (0), a prefix (1), a part of the name (2), the query's characters in order,
// such as `asst` for `assemble_stool` (3). The same case as the query is better still.
int match_rank(const std::string& name, const std::string& query, const std::string& lquery) {
  if (query.empty()) return 4;
  std::string lname = lowercase(name);
  int rank;
  if (lname == lquery) {
    rank = 0;
  } else if (lname.rfind(lquery, 0) == 0) {
    rank = 1;
  } else if (lname.find(lquery) != std::string::npos) {
    rank = 2;
  } else {
    std::size_t i = 0;
    for (char c : lname) {
      if (i < lquery.size() && c == lquery[i]) ++i;
    }
    if (i < lquery.size()) return -1;
    rank = 3;
  }
  bool same_case = name.find(query) != std::string::npos;
  return rank * 2 + (same_case ? 0 : 1);
}

struct Candidate {
  int rank;
  std::string name;
  std::string path;
  uint32_t begin;
  json symbol;
};

}  // namespace

json workspace_symbols(const Server& server, const json& params) {
  std::string query = params.value("query", "");
  std::string lquery = lowercase(query);
  std::vector<Candidate> found;
  std::set<std::pair<std::string, uint32_t>> seen;
  auto consider = [&](const std::string& path, const std::string& name, EntityKind kind,
                      uint32_t begin, json range, const std::string& container) {
    if (kind == EntityKind::Variable || !seen.insert({path, begin}).second) return;
    int rank = match_rank(name, query, lquery);
    if (rank < 0) return;
    json symbol = {{"name", name},
                   {"kind", symbol_kind(kind)},
                   {"location", {{"uri", server.uri_of(path)}, {"range", std::move(range)}}}};
    if (!container.empty()) symbol["containerName"] = container;
    found.push_back({rank, name, path, begin, std::move(symbol)});
  };
  // The open documents first: their analyses are what the editor shows.
  for (const Document* doc : server.documents().all()) {
    const Analysis* a = server.analysis(doc->uri);
    if (!a) continue;
    const auto& sm = a->sources();
    for (const auto& e : a->index().entities()) {
      if (e.range.file != a->file()) continue;
      auto [l0, c0] = sm.lsp_position(e.range.file, e.range.begin);
      auto [l1, c1] = sm.lsp_position(e.range.file, std::max(e.range.begin, e.range.end));
      json range = {{"start", {{"line", l0}, {"character", c0}}},
                    {"end", {{"line", l1}, {"character", c1}}}};
      std::string container = e.kind == EntityKind::Value ? e.type : std::string();
      if (e.kind == EntityKind::Node) {
        std::size_t dot = e.signature.find('.');
        if (dot != std::string::npos) container = e.signature.substr(5, dot - 5);
      }
      consider(doc->path, e.name, e.kind, e.range.begin, range, container);
    }
  }
  for (const auto& [path, f] : server.workspace().files()) {
    for (const auto& s : f.symbols) {
      json range = {
          {"start", {{"line", s.range.start_line}, {"character", s.range.start_character}}},
          {"end", {{"line", s.range.end_line}, {"character", s.range.end_character}}}};
      consider(path, s.name, s.kind, s.begin, range, s.container);
    }
  }
  std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) {
    return std::make_tuple(a.rank, a.name.size(), a.name, a.path, a.begin) <
           std::make_tuple(b.rank, b.name.size(), b.name, b.path, b.begin);
  });
  json out = json::array();
  for (std::size_t i = 0; i < found.size() && i < kMaxWorkspaceSymbols; ++i) {
    out.push_back(std::move(found[i].symbol));
  }
  return out;
}

}  // namespace coplan::lsp
