// textDocument/documentSymbol: the declarations of a document as a tree (operators with their
// parameters, networks with their nodes, problems with their objects and agents, ...).
#include "tools/lsp/server.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

// LSP SymbolKind values.
enum Kind {
  kModule = 2,
  kNamespace = 3,
  kPackage = 4,
  kClass = 5,
  kMethod = 6,
  kProperty = 7,
  kField = 8,
  kEnum = 10,
  kInterface = 11,
  kFunction = 12,
  kVariable = 13,
  kConstant = 14,
  kObject = 19,
  kEnumMember = 22,
  kEvent = 24,
};

class SymbolBuilder {
 public:
  explicit SymbolBuilder(const SourceManager& sm) : sm_(sm) {}

  json decl(const ast::Decl& d) {
    return std::visit([&](const auto& node) { return of(node, d.range); }, d.node);
  }

 private:
  const SourceManager& sm_;

  json pos(uint32_t file, uint32_t offset) const {
    auto [line, character] = sm_.lsp_position(file, offset);
    return {{"line", line}, {"character", character}};
  }

  json range(SourceRange r) const {
    uint32_t end = std::max(r.begin, sm_.significant_end(r));
    return {{"start", pos(r.file, r.begin)}, {"end", pos(r.file, end)}};
  }

  // The full range must contain the selection range.
  json symbol(const ast::Name& n, int kind, SourceRange full, std::string detail = {},
              json children = json::array()) const {
    SourceRange sel{n.range.file, n.range.begin,
                    static_cast<uint32_t>(n.range.begin + n.text.size())};
    full.begin = std::min(full.begin, sel.begin);
    full.end = std::max(sm_.significant_end(full), sel.end);
    // `detail` and `children` are optional: left out when empty (a large file has tens of
    // thousands of leaves).
    json out = {{"name", n.text.empty() ? "?" : n.text.str()},
                {"kind", kind},
                {"range", range(full)},
                {"selectionRange", range(sel)}};
    if (!detail.empty()) out["detail"] = std::move(detail);
    if (!children.empty()) out["children"] = std::move(children);
    return out;
  }

  json params(const ast::List<ast::Param>& ps) const {
    json out = json::array();
    for (const auto& p : ps) out.push_back(symbol(p.name, kVariable, p.range, p.type.text));
    return out;
  }

  json of(const ast::ImportDecl&, SourceRange) const { return nullptr; }
  json of(const ast::InitBlock&, SourceRange) const { return nullptr; }

  json of(const ast::DomainDecl& x, SourceRange r) const { return symbol(x.name, kModule, r); }

  json of(const ast::TypeDecl& x, SourceRange r) const {
    json values = json::array();
    for (const auto& v : x.values) values.push_back(symbol(v, kEnumMember, v.range));
    int kind = x.is_kind ? kInterface : x.is_enum ? kEnum : kClass;
    return symbol(x.name, kind, r, x.parent ? x.parent->text.str() : "", values);
  }

  json of(const ast::ObjectDecl& x, SourceRange r) const {
    json out = json::array();
    for (const auto& n : x.names) out.push_back(symbol(n, kConstant, r, x.type.text));
    return out;
  }

  json of(const ast::AgentDecl& x, SourceRange r) const {
    return symbol(x.name, kObject, r, x.kind.text);
  }

  json of(const ast::PredicateDecl& x, SourceRange r) const {
    return symbol(x.name, x.value_type ? kProperty : kFunction, r,
                  x.value_type ? "state : " + x.value_type->text : "predicate", params(x.params));
  }

  json of(const ast::OperatorDecl& x, SourceRange r) const {
    return symbol(x.name, kFunction, r, "operator", params(x.params));
  }

  json of(const ast::TaskDecl& x, SourceRange r) const {
    return symbol(x.name, kEvent, r, "task", params(x.params));
  }

  json of(const ast::MethodDecl& x, SourceRange r) const {
    return symbol(x.name, kMethod, r, "for " + x.task.text, params(x.vars));
  }

  json of(const ast::BnDecl& x, SourceRange r) const {
    json nodes = json::array();
    for (const auto& n : x.nodes) {
      json values = json::array();
      for (const auto& v : n.values) values.push_back(symbol(v, kEnumMember, v.range));
      nodes.push_back(symbol(n.name, kField, n.range, n.type ? n.type->text.str() : "", values));
    }
    return symbol(x.name, kNamespace, r, "bn", nodes);
  }

  json of(const ast::CptDecl&, SourceRange) const { return nullptr; }

  json of(const ast::ProblemDecl& x, SourceRange r) const {
    json items = json::array();
    for (const auto& o : x.objects) {
      for (const auto& n : o.names) items.push_back(symbol(n, kConstant, n.range, o.type.text));
    }
    for (const auto& a : x.agents)
      items.push_back(symbol(a.name, kObject, a.name.range, a.kind.text));
    return symbol(x.name, kPackage, r, "for " + x.domain.text, items);
  }
};

}  // namespace

json document_symbols(const Server& server, const json& params) {
  json out = json::array();
  const SyntaxTree* tree = server.syntax(params.at("textDocument").at("uri").get<std::string>());
  if (!tree) return out;
  SymbolBuilder builder(tree->sources());
  for (const auto& d : tree->module().decls) {
    json s = builder.decl(d);
    if (s.is_array()) {
      for (auto& item : s) out.push_back(std::move(item));
    } else if (!s.is_null()) {
      out.push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace coplan::lsp
