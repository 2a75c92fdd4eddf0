// The requests answered from the syntax tree of the current text alone: folding ranges, the
// document links of import paths and semantic tokens; and where an import path points, for
// definition.
#include <cctype>
#include <filesystem>
#include <map>
#include <set>

#include "compiler/parser/parser.hpp"
#include "tools/lsp/server.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

uint32_t line_of(const SourceManager& sm, uint32_t file, uint32_t offset) {
  return sm.lsp_position(file, offset).first;
}

json folding_range(uint32_t start, uint32_t end, const char* kind) {
  json r = {{"startLine", start}, {"endLine", end}};
  if (kind) r["kind"] = kind;
  return r;
}

}  // namespace

json folding_ranges(const Server& server, const json& params) {
  json out = json::array();
  const SyntaxTree* tree = server.syntax(params.at("textDocument").at("uri").get<std::string>());
  if (!tree) return out;
  const SourceManager& sm = tree->sources();
  uint32_t file = tree->file();
  std::string_view text = sm.file(file).text;
  std::set<std::pair<uint32_t, uint32_t>> seen;
  auto add = [&](uint32_t start, uint32_t end, const char* kind) {
    if (end > start && seen.emplace(start, end).second) {
      out.push_back(folding_range(start, end, kind));
    }
  };
  // Runs of comment lines (`///` doc comments and `//` notes), and block comments.
  auto comments = scan_comments(text);
  for (std::size_t i = 0; i < comments.size();) {
    uint32_t start = line_of(sm, file, comments[i].begin);
    uint32_t end = line_of(sm, file, comments[i].end > 0 ? comments[i].end - 1 : 0);
    std::size_t j = i + 1;
    while (j < comments.size() && line_of(sm, file, comments[j].begin) == end + 1) {
      end = line_of(sm, file, comments[j].end > 0 ? comments[j].end - 1 : 0);
      ++j;
    }
    add(start, end, "comment");
    i = j;
  }
  // Consecutive imports.
  const auto& decls = tree->module().decls;
  for (std::size_t i = 0; i < decls.size();) {
    if (!std::holds_alternative<ast::ImportDecl>(decls[i].node)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < decls.size() && std::holds_alternative<ast::ImportDecl>(decls[j + 1].node)) ++j;
    add(line_of(sm, file, decls[i].range.begin),
        line_of(sm, file, sm.significant_end(decls[j].range)), "imports");
    i = j + 1;
  }
  // Brackets `{ }` and `( )` that span lines, outside comments and strings; a closing bracket
  // stays visible (the range ends on the line before it). A file with unbalanced brackets
  // still folds the pairs that match.
  std::vector<uint32_t> open;
  std::size_t c = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (c < comments.size() && comments[c].begin == i) {
      i = std::max<std::size_t>(comments[c++].end, i + 1) - 1;
      continue;
    }
    char ch = text[i];
    if (ch == '"') {
      while (++i < text.size() && text[i] != '"' && text[i] != '\n') {
        if (text[i] == '\\') ++i;
      }
    } else if (ch == '{' || ch == '(') {
      open.push_back(static_cast<uint32_t>(i));
    } else if ((ch == '}' || ch == ')') && !open.empty()) {
      uint32_t start = line_of(sm, file, open.back());
      uint32_t end = line_of(sm, file, static_cast<uint32_t>(i));
      open.pop_back();
      if (end > start + 1) add(start, end - 1, nullptr);
    }
  }
  // Declarations without brackets over several lines (a long predicate's parameters).
  for (const auto& d : decls) {
    if (std::holds_alternative<ast::ImportDecl>(d.node)) continue;
    uint32_t start = line_of(sm, file, d.range.begin);
    uint32_t end = line_of(sm, file, sm.significant_end(d.range));
    bool covered = false;
    for (const auto& [s, e] : seen) covered = covered || (s == start && e + 1 >= end);
    if (!covered) add(start, end, nullptr);
  }
  return out;
}

std::optional<std::string> import_target(const Server& server, const SyntaxTree& tree,
                                         const std::string& path, uint32_t offset) {
  for (const auto& d : tree.module().decls) {
    const auto* imp = std::get_if<ast::ImportDecl>(&d.node);
    if (!imp || offset < imp->path_range.begin || offset > imp->path_range.end) continue;
    std::string target = resolve_import(path, imp->path, server.stdlib_dir());
    std::error_code ec;
    if (!std::filesystem::is_regular_file(target, ec)) return std::nullopt;
    return target;
  }
  return std::nullopt;
}

json document_links(const Server& server, const json& params) {
  json out = json::array();
  const std::string& uri = params.at("textDocument").at("uri").get_ref<const std::string&>();
  const SyntaxTree* tree = server.syntax(uri);
  const Document* doc = server.documents().find(uri);
  if (!tree || !doc) return out;
  const SourceManager& sm = tree->sources();
  for (const auto& d : tree->module().decls) {
    const auto* imp = std::get_if<ast::ImportDecl>(&d.node);
    if (!imp) continue;
    auto target = import_target(server, *tree, doc->path, imp->path_range.begin);
    if (!target) continue;
    // The path between the quotes.
    uint32_t begin = imp->path_range.begin + 1;
    uint32_t end = std::max(begin, imp->path_range.end - 1);
    auto [sl, sc] = sm.lsp_position(tree->file(), begin);
    auto [el, ec] = sm.lsp_position(tree->file(), end);
    out.push_back({{"range",
                    {{"start", {{"line", sl}, {"character", sc}}},
                     {"end", {{"line", el}, {"character", ec}}}}},
                   {"target", server.uri_of(*target)},
                   {"tooltip", *target}});
  }
  return out;
}

// ---- Semantic tokens ------------------------------------------------------------------------

const std::vector<std::string>& semantic_token_types() {
  static const std::vector<std::string> types = {"namespace",  "type",     "interface", "enum",
                                                 "enumMember", "variable", "parameter", "function",
                                                 "property",   "event",    "method",    "keyword",
                                                 "comment",    "string",   "number"};
  return types;
}

const std::vector<std::string>& semantic_token_modifiers() {
  static const std::vector<std::string> modifiers = {"declaration", "documentation"};
  return modifiers;
}

namespace {

namespace token {
enum Type {
  kNamespace,
  kType,
  kInterface,
  kEnum,
  kEnumMember,
  kVariable,
  kParameter,
  kFunction,
  kProperty,
  kEvent,
  kMethod,
  kKeyword,
  kComment,
  kString,
  kNumber,
};
}  // namespace token
constexpr uint32_t kDeclaration = 1, kDocumentation = 2;

// What the names of a document are, from its declarations: global names by their text, and
// the parameters and variables of each declaration within its range.
struct NameKinds {
  std::map<std::string_view, int> global;
  std::set<uint32_t> declarations;  // offsets of declared names
  struct Scoped {
    SourceRange range;
    std::string_view name;
    int kind;
  };
  std::vector<Scoped> scoped;

  void declare(const ast::Name& n, int kind) {
    if (n.text.empty()) return;
    global.emplace(std::string_view(n.text), kind);
    declarations.insert(n.range.begin);
  }
  void local(SourceRange in, const ast::Name& n, int kind) {
    if (n.text.empty()) return;
    scoped.push_back({in, std::string_view(n.text), kind});
    declarations.insert(n.range.begin);
  }
  void params(SourceRange in, const ast::List<ast::Param>& ps, int kind) {
    for (const auto& p : ps) local(in, p.name, kind);
  }

  explicit NameKinds(const ast::Module& m) {
    for (const auto& d : m.decls) {
      std::visit([&](const auto& x) { add(x, d.range); }, d.node);
    }
  }
  void add(const ast::ImportDecl&, SourceRange) {}
  void add(const ast::InitBlock&, SourceRange) {}
  void add(const ast::CptDecl&, SourceRange) {}
  void add(const ast::DomainDecl& x, SourceRange) { declare(x.name, token::kNamespace); }
  void add(const ast::TypeDecl& x, SourceRange) {
    declare(x.name, x.is_kind ? token::kInterface : x.is_enum ? token::kEnum : token::kType);
    for (const auto& v : x.values) declare(v, token::kEnumMember);
  }
  void add(const ast::ObjectDecl& x, SourceRange) {
    for (const auto& n : x.names) declare(n, token::kVariable);
  }
  void add(const ast::AgentDecl& x, SourceRange) { declare(x.name, token::kVariable); }
  void add(const ast::PredicateDecl& x, SourceRange r) {
    declare(x.name, x.value_type ? token::kProperty : token::kFunction);
    params(r, x.params, token::kParameter);
  }
  void add(const ast::OperatorDecl& x, SourceRange r) {
    declare(x.name, token::kFunction);
    params(r, x.params, token::kParameter);
  }
  void add(const ast::TaskDecl& x, SourceRange r) {
    declare(x.name, token::kEvent);
    params(r, x.params, token::kParameter);
  }
  void add(const ast::MethodDecl& x, SourceRange r) {
    declare(x.name, token::kMethod);
    for (const auto& a : x.args) local(r, a, token::kParameter);
    params(r, x.vars, token::kVariable);
  }
  void add(const ast::BnDecl& x, SourceRange) {
    declare(x.name, token::kNamespace);
    for (const auto& n : x.nodes) {
      declare(n.name, token::kProperty);
      for (const auto& v : n.values) declare(v, token::kEnumMember);
    }
  }
  void add(const ast::ProblemDecl& x, SourceRange) {
    declare(x.name, token::kNamespace);
    for (const auto& o : x.objects) {
      for (const auto& n : o.names) declare(n, token::kVariable);
    }
    for (const auto& a : x.agents) declare(a.name, token::kVariable);
  }

  // The kind of the word at `offset`; -1 when the document does not declare it.
  int of(std::string_view word, uint32_t offset) const {
    const Scoped* best = nullptr;
    for (const auto& s : scoped) {
      if (s.name == word && s.range.begin <= offset && offset < s.range.end &&
          (!best || s.range.begin >= best->range.begin)) {
        best = &s;
      }
    }
    if (best) return best->kind;
    auto it = global.find(word);
    return it == global.end() ? -1 : it->second;
  }
};

uint32_t utf16_units(std::string_view text) {
  uint32_t n = 0;
  for (char ch : text) {
    auto c = static_cast<unsigned char>(ch);
    if ((c & 0xC0) == 0x80) continue;
    n += c >= 0xF0 ? 2 : 1;
  }
  return n;
}

class TokenWriter {
 public:
  TokenWriter(const SourceManager& sm, uint32_t file) : sm_(sm), file_(file) {}
  // A token within one line.
  void add(uint32_t begin, uint32_t end, int type, uint32_t modifiers) {
    std::string_view text = sm_.file(file_).text;
    uint32_t length = utf16_units(text.substr(begin, end - begin));
    if (length == 0) return;
    auto [line, character] = sm_.lsp_position(file_, begin);
    data_.push_back(line - line_);
    data_.push_back(line == line_ ? character - character_ : character);
    data_.push_back(length);
    data_.push_back(static_cast<uint32_t>(type));
    data_.push_back(modifiers);
    line_ = line;
    character_ = character;
  }
  // A token that may span lines: one per line.
  void add_lines(uint32_t begin, uint32_t end, int type, uint32_t modifiers) {
    std::string_view text = sm_.file(file_).text;
    while (begin < end) {
      std::size_t nl = text.find('\n', begin);
      uint32_t stop = nl == std::string_view::npos || nl >= end ? end : static_cast<uint32_t>(nl);
      uint32_t trimmed = stop > begin && text[stop - 1] == '\r' ? stop - 1 : stop;
      add(begin, trimmed, type, modifiers);
      begin = stop + 1;
    }
  }
  std::vector<uint32_t>& data() { return data_; }

 private:
  const SourceManager& sm_;
  uint32_t file_;
  uint32_t line_ = 0, character_ = 0;
  std::vector<uint32_t> data_;
};

}  // namespace

json semantic_tokens(const Server& server, const json& params) {
  const SyntaxTree* tree = server.syntax(params.at("textDocument").at("uri").get<std::string>());
  if (!tree) return nullptr;
  const SourceManager& sm = tree->sources();
  uint32_t file = tree->file();
  std::string_view text = sm.file(file).text;
  NameKinds kinds(tree->module());
  TokenWriter out(sm, file);
  auto comments = scan_comments(text);
  std::size_t c = 0;
  for (uint32_t i = 0; i < text.size();) {
    if (c < comments.size() && comments[c].begin <= i) {
      uint32_t end = std::max<uint32_t>(comments[c].end, i + 1);
      out.add_lines(i, std::min<uint32_t>(end, static_cast<uint32_t>(text.size())), token::kComment,
                    comments[c].is_doc ? kDocumentation : 0);
      ++c;
      i = end;
      continue;
    }
    auto ch = static_cast<unsigned char>(text[i]);
    if (ch == '"') {
      uint32_t j = i + 1;
      while (j < text.size() && text[j] != '"' && text[j] != '\n') j += text[j] == '\\' ? 2 : 1;
      j = std::min<uint32_t>(static_cast<uint32_t>(text.size()), j + 1);
      out.add(i, j, token::kString, 0);
      i = j;
    } else if (std::isdigit(ch)) {
      uint32_t j = i;
      while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) ||
                                 text[j] == '.' || text[j] == '_')) {
        ++j;
      }
      out.add(i, j, token::kNumber, 0);
      i = j;
    } else if (is_identifier_byte(ch)) {
      uint32_t j = i;
      while (j < text.size() && is_identifier_byte(static_cast<unsigned char>(text[j]))) ++j;
      std::string_view word = text.substr(i, j - i);
      if (is_keyword(word)) {
        out.add(i, j, token::kKeyword, 0);
      } else if (int kind = kinds.of(word, i); kind >= 0) {
        out.add(i, j, kind, kinds.declarations.count(i) ? kDeclaration : 0);
      }
      i = j;
    } else {
      ++i;
    }
  }
  return {{"data", std::move(out.data())}};
}

}  // namespace coplan::lsp
