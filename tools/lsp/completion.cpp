// textDocument/completion. The context comes from a lexical scan of the text before the cursor
// (it works on half-typed files); the names come from the last analysis of the document.
#include <cctype>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "compiler/parser/parser.hpp"
#include "tools/lsp/server.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

// LSP CompletionItemKind values.
enum ItemKind {
  kMethodItem = 2,
  kFunctionItem = 3,
  kFieldItem = 5,
  kVariableItem = 6,
  kClassItem = 7,
  kInterfaceItem = 8,
  kModuleItem = 9,
  kKeywordItem = 14,
  kEnumMemberItem = 20,
  kConstantItem = 21,
  kStructItem = 22,
  kEventItem = 23,
};

struct Token {
  std::string text;
  bool word = false;
};

// The tokens of text[0, end), without comments and strings.
std::vector<Token> tokenize(std::string_view text) {
  std::vector<Token> out;
  auto comments = scan_comments(text);
  std::size_t c = 0;
  for (std::size_t i = 0; i < text.size();) {
    if (c < comments.size() && comments[c].begin == i) {
      i = std::max<std::size_t>(comments[c++].end, i + 1);
      continue;
    }
    auto ch = static_cast<unsigned char>(text[i]);
    if (std::isspace(ch)) {
      ++i;
    } else if (ch == '"') {
      std::size_t close = text.find_first_of("\"\n", i + 1);
      i = close == std::string_view::npos ? text.size() : close + 1;
      out.push_back({"\"\"", false});
    } else if (is_identifier_byte(ch)) {
      std::size_t b = i;
      while (i < text.size() && is_identifier_byte(static_cast<unsigned char>(text[i]))) ++i;
      out.push_back({std::string(text.substr(b, i - b)), true});
    } else {
      out.push_back({std::string(1, text[i]), false});
      ++i;
    }
  }
  return out;
}

// Where the cursor is: the keyword that opened each enclosing `{`, and the tokens of the
// statement being written.
struct Context {
  std::vector<std::string> blocks;
  std::vector<Token> statement;
  std::vector<Token> declaration;  // every token of the enclosing top-level declaration

  const std::string& block() const {
    static const std::string kTop;
    return blocks.empty() ? kTop : blocks.back();
  }
  std::string first() const { return statement.empty() ? "" : statement.front().text; }
  std::string last() const { return statement.empty() ? "" : statement.back().text; }
  bool has(std::string_view word) const {
    for (const auto& t : statement) {
      if (t.text == word) return true;
    }
    return false;
  }
};

Context context_of(const std::vector<Token>& tokens) {
  Context c;
  for (const auto& t : tokens) {
    if (c.blocks.empty() && c.statement.empty()) c.declaration.clear();
    c.declaration.push_back(t);
    if (t.text == "{") {
      c.blocks.push_back(c.first());
      c.statement.clear();
    } else if (t.text == "}") {
      if (!c.blocks.empty()) c.blocks.pop_back();
      c.statement.clear();
    } else if (t.text == ";") {
      c.statement.clear();
    } else {
      c.statement.push_back(t);
    }
  }
  return c;
}

class Completer {
 public:
  Completer(const Analysis& a, const Context& c, bool snippets)
      : a_(a), c_(c), snippets_(snippets) {}

  json run() {
    if (c_.last() == ".") return nodes_of_statement_network();
    if (query_values()) return items_;
    const std::string& block = c_.block();
    if (block.empty()) return top_level();
    if (block == "operator") return operator_body();
    if (block == "effect" || block == "when" || block == "forall") return effects();
    if (block == "method") return method_body();
    if (block == "do" || block == "tasks" || block == "parallel" || block == "sequence") {
      return steps();
    }
    if (block == "bn") return bn_body();
    if (block == "problem") return problem_body();
    if (block == "init") return formula(false);
    return items_;
  }

 private:
  const Analysis& a_;
  const Context& c_;
  bool snippets_ = false;
  json items_ = json::array();

  const Entity* entity_of(const sema::Symbol& s) const {
    const Occurrence* o = a_.index().at(s.range.file, s.range.begin);
    return o ? &a_.index().entities()[o->entity] : nullptr;
  }

  // Operators and tasks: their doc comment, and a snippet of their parameters.
  void callable_item(json& item, const std::string& name, const Entity& e) {
    if (!e.doc.empty()) item["documentation"] = {{"kind", "markdown"}, {"value", e.doc}};
    if (!snippets_) return;
    std::size_t open = e.signature.find('('), close = e.signature.find(')');
    if (open == std::string::npos || close == std::string::npos || close < open) return;
    std::string params = e.signature.substr(open + 1, close - open - 1);
    std::string snippet = name + "(";
    int n = 0;
    for (std::size_t at = 0; at < params.size();) {
      std::size_t comma = params.find(',', at);
      std::string p = params.substr(at, comma == std::string::npos ? comma : comma - at);
      std::size_t b = p.find_first_not_of(' ');
      std::size_t colon = p.find(':');
      std::string pname =
          b == std::string::npos ? "" : p.substr(b, colon == std::string::npos ? colon : colon - b);
      while (!pname.empty() && pname.back() == ' ') pname.pop_back();
      // `$`, `}` and `\` are special in snippets; parameter names are identifiers.
      if (n++) snippet += ", ";
      snippet += "${" + std::to_string(n) + ":" + pname + "}";
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    snippet += ")";
    item["insertText"] = snippet;
    item["insertTextFormat"] = 2;  // Snippet
  }

  // The values a node takes: listed ones, or the objects of its type and the variables.
  void node_values(const sema::Network& net, const sema::BnNode& node) {
    std::string detail = "value of " + net.name + "." + node.name;
    for (const auto& v : node.values) add(std::string(v), kEnumMemberItem, detail);
    if (node.type == sema::kNone) return;
    variables();
    const auto& m = a_.model();
    for (std::size_t o = 0; o < m.objects.size(); ++o) {
      if (m.objects[o].type != sema::kNone && m.is_subtype(m.objects[o].type, node.type)) {
        add(std::string(m.objects[o].name), kConstantItem, detail);
      }
    }
  }

  // After `given Node =` (or `, Node =`) in a query: the values of that node.
  bool query_values() {
    const auto& s = c_.statement;
    if (!c_.has("given") || c_.last() != "=" || s.size() < 2 || !s[s.size() - 2].word) {
      return false;
    }
    const sema::Network* net = nullptr;
    for (std::size_t i = 0; i + 1 < s.size() && !net; ++i) {
      if (s[i].word && s[i + 1].text == ".") net = network_named(s[i].text);
    }
    if (!net) return false;
    int n = net->find_node(s[s.size() - 2].text);
    if (n == sema::kNone) return false;
    node_values(*net, net->nodes[n]);
    return true;
  }

  // After `method … for task(…) case`: the values of the node the task chooses by.
  bool case_values() {
    const auto& s = c_.statement;
    if (c_.first() != "method" || c_.last() != "case") return false;
    for (std::size_t i = 0; i + 1 < s.size(); ++i) {
      if (s[i].text != "for" || !s[i + 1].word) continue;
      const auto* sym = a_.model().find(s[i + 1].text);
      if (!sym || sym->kind != sema::SymbolKind::Task) return false;
      const sema::Task& t = a_.model().tasks[sym->index];
      if (t.choose_network == sema::kNone || t.choose_node == sema::kNone) return false;
      const sema::Network& net = a_.model().networks[t.choose_network];
      node_values(net, net.nodes[t.choose_node]);
      return true;
    }
    return false;
  }

  void add(const std::string& label, int kind, const std::string& detail = {}) {
    json item = {{"label", label}, {"kind", kind}};
    if (!detail.empty()) item["detail"] = detail;
    items_.push_back(std::move(item));
  }

  void keywords(std::initializer_list<const char*> words) {
    for (const char* w : words) add(w, kKeywordItem);
  }

  std::string signature_of(const sema::Symbol& s) const {
    const Occurrence* o = a_.index().at(s.range.file, s.range.begin);
    return o ? a_.index().entities()[o->entity].signature : std::string();
  }

  void symbols(std::initializer_list<sema::SymbolKind> kinds) {
    for (const auto& [name, s] : a_.model().symbols) {
      for (auto k : kinds) {
        if (s.kind != k) continue;
        add(name, item_kind(s), signature_of(s));
        const Entity* e = entity_of(s);
        if (e && (k == sema::SymbolKind::Operator || k == sema::SymbolKind::Task)) {
          callable_item(items_.back(), name, *e);
        }
      }
    }
  }

  int item_kind(const sema::Symbol& s) const {
    using K = sema::SymbolKind;
    switch (s.kind) {
      case K::Type:
        return a_.model().types[s.index].is_kind ? kInterfaceItem : kClassItem;
      case K::Object:
        return kConstantItem;
      case K::Predicate:
        return kFunctionItem;
      case K::Operator:
        return kMethodItem;
      case K::Task:
        return kEventItem;
      case K::Network:
        return kStructItem;
      case K::Domain:
      case K::Problem:
        return kModuleItem;
    }
    return kVariableItem;
  }

  // Names followed by `:` in the declaration (parameters, variables), and method arguments.
  void variables() {
    const auto& d = c_.declaration;
    for (std::size_t i = 0; i + 1 < d.size(); ++i) {
      if (d[i].word && d[i + 1].text == ":" && !is_keyword(d[i].text)) {
        add(d[i].text, kVariableItem);
      }
    }
    if (d.empty() || d[0].text != "method") return;
    std::size_t i = 0;
    while (i < d.size() && d[i].text != "(") ++i;
    for (++i; i < d.size() && d[i].text != ")"; ++i) {
      if (d[i].word) add(d[i].text, kVariableItem);
    }
  }

  const sema::Network* network_named(const std::string& name) const {
    const auto* s = a_.model().find(name);
    return s && s->kind == sema::SymbolKind::Network ? &a_.model().networks[s->index] : nullptr;
  }

  void nodes(const sema::Network* net) {
    if (!net) return;
    for (const auto& n : net->nodes) add(n.name, kFieldItem, "node " + net->name + "." + n.name);
  }

  // `Network.` in a query, a cpt or a variant: the nodes of that network.
  json nodes_of_statement_network() {
    const auto& s = c_.statement;
    if (s.size() >= 2 && s[s.size() - 2].word) nodes(network_named(s[s.size() - 2].text));
    return items_;
  }

  // After `given` in a query: the nodes of the queried network.
  bool query_nodes() {
    const auto& s = c_.statement;
    for (std::size_t i = 0; i + 1 < s.size(); ++i) {
      if (s[i + 1].text == "." && c_.has("given")) {
        std::string last = c_.last();
        if (last == "given" || last == ",") {
          nodes(network_named(s[i].text));
          return true;
        }
      }
    }
    return false;
  }

  bool after_colon() {
    if (c_.last() != ":") return false;
    symbols({sema::SymbolKind::Type});
    return true;
  }

  json formula(bool with_variables) {
    if (with_variables) variables();
    symbols({sema::SymbolKind::Predicate, sema::SymbolKind::Object});
    keywords({"not", "and", "or", "forall", "exists", "true", "false"});
    return items_;
  }

  json top_level() {
    if (c_.statement.empty()) {
      keywords({"import", "domain", "type", "kind", "object", "agent", "predicate", "state",
                "operator", "task", "method", "bn", "cpt", "init", "problem"});
      return items_;
    }
    if (after_colon() || query_nodes()) return items_;
    std::string first = c_.first(), last = c_.last();
    if (first == "operator" && (last == "by" || (last == "," && c_.has("by")))) variables();
    if (first == "operator" && c_.has(")") && !c_.has("by")) keywords({"by"});
    if (first == "agent" && (last == "can" || (last == "," && c_.has("can")))) {
      symbols({sema::SymbolKind::Operator});
    }
    if ((first == "method" && last == "for") || (first == "task" && last == "choose")) {
      symbols({first == "method" ? sema::SymbolKind::Task : sema::SymbolKind::Network});
    }
    if (first == "problem" && last == "for") symbols({sema::SymbolKind::Domain});
    case_values();
    return items_;
  }

  json operator_body() {
    if (c_.statement.empty()) {
      keywords({"pre", "effect", "duration", "attempts", "variant"});
      return items_;
    }
    if (c_.first() == "pre") return formula(true);
    if (c_.first() == "variant") {
      if (c_.last() == "variant") symbols({sema::SymbolKind::Network});
      query_nodes();
      if (c_.last() == "=") variables();
    }
    return items_;
  }

  json effects() {
    if (c_.statement.empty()) {
      symbols({sema::SymbolKind::Predicate});
      keywords({"not", "when", "forall"});
      return items_;
    }
    if (after_colon()) return items_;
    return formula(true);
  }

  json method_body() {
    if (c_.statement.empty()) {
      keywords({"vars", "pre", "do"});
      return items_;
    }
    if (after_colon()) return items_;
    if (c_.first() == "pre") return formula(true);
    return items_;
  }

  json steps() {
    if (c_.statement.empty()) {
      symbols({sema::SymbolKind::Task, sema::SymbolKind::Operator});
      keywords({"parallel", "sequence"});
      return items_;
    }
    variables();
    symbols({sema::SymbolKind::Object});
    return items_;
  }

  json bn_body() {
    if (c_.statement.empty()) {
      keywords({"node", "cpt"});
      return items_;
    }
    if (after_colon()) return items_;
    if (c_.first() == "node" && (c_.last() == "given" || c_.last() == ",")) {
      const auto& d = c_.declaration;
      for (std::size_t i = 1; i < d.size(); ++i) {
        if (d[i].word && d[i - 1].text == "node") add(d[i].text, kFieldItem);
      }
    }
    return items_;
  }

  json problem_body() {
    if (c_.statement.empty()) {
      keywords({"object", "agent", "init", "tasks"});
      return items_;
    }
    after_colon();
    return items_;
  }
};

}  // namespace

namespace {

// The path typed so far when `offset` is inside the string of an `import` on its line, and
// where that string's text starts.
std::optional<std::pair<std::size_t, std::string_view>> import_string_at(std::string_view text,
                                                                         std::size_t offset) {
  std::size_t line = text.rfind('\n', offset == 0 ? 0 : offset - 1);
  line = line == std::string_view::npos || line >= offset ? 0 : line + 1;
  std::string_view before = text.substr(line, offset - line);
  std::size_t i = before.find_first_not_of(" \t");
  if (i == std::string_view::npos || before.substr(i, 6) != "import") return std::nullopt;
  i = before.find_first_not_of(" \t", i + 6);
  if (i == std::string_view::npos || before[i] != '"') return std::nullopt;
  std::string_view typed = before.substr(i + 1);
  if (typed.find('"') != std::string_view::npos) return std::nullopt;
  return std::pair{line + i + 1, typed};
}

std::string without_task(std::string path) {
  if (path.size() > 5 && path.ends_with(".task")) path.resize(path.size() - 5);
  return path;
}

// The modules an import can name, as it would name them: the standard library's as `std/…`,
// the workspace's and the open documents' relative to the importing file's folder.
json import_completions(const Server& server, const Document& doc, std::size_t start,
                        std::string_view typed) {
  namespace fs = std::filesystem;
  std::set<std::string> paths;
  std::error_code ec;
  const std::string& stdlib = server.stdlib_dir();
  for (fs::recursive_directory_iterator it(stdlib, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".task" && it->is_regular_file(ec)) {
      paths.insert("std/" + without_task(fs::path(it->path()).lexically_relative(stdlib).string()));
    }
  }
  std::string dir = fs::path(doc.path).parent_path().string();
  auto add_file = [&](const std::string& path) {
    if (path == doc.path || path.rfind(stdlib + "/", 0) == 0) return;
    std::string rel = fs::path(path).lexically_relative(dir).string();
    if (!rel.empty()) paths.insert(without_task(rel));
  };
  for (const auto& [path, file] : server.workspace().files()) add_file(path);
  for (const Document* d : server.documents().all()) add_file(d->path);
  Position from = position_at(doc.text, start);
  Position to = position_at(doc.text, start + typed.size());
  json range = {{"start", {{"line", from.line}, {"character", from.character}}},
                {"end", {{"line", to.line}, {"character", to.character}}}};
  json items = json::array();
  for (const auto& path : paths) {
    if (path.rfind(typed, 0) != 0 || items.size() >= 1000) continue;
    items.push_back({{"label", path},
                     {"kind", 17},  // File
                     {"detail", path.rfind("std/", 0) == 0 ? "standard library" : "module"},
                     {"textEdit", {{"range", range}, {"newText", path}}}});
  }
  return {{"isIncomplete", false}, {"items", std::move(items)}};
}

}  // namespace

json completion(const Server& server, const json& params) {
  json list = {{"isIncomplete", false}, {"items", json::array()}};
  const std::string& uri = params.at("textDocument").at("uri").get_ref<const std::string&>();
  const Analysis* a = server.analysis(uri);
  const Document* doc = server.documents().find(uri);
  if (!a || !doc) return list;
  const auto& p = params.at("position");
  std::size_t offset =
      offset_at(doc->text, {p.at("line").get<uint32_t>(), p.at("character").get<uint32_t>()});
  if (auto in_import = import_string_at(doc->text, offset)) {
    return import_completions(server, *doc, in_import->first, in_import->second);
  }
  // `"` and `/` ask for completion only in import paths.
  if (params.contains("context") && params["context"].is_object()) {
    std::string trigger = params["context"].value("triggerCharacter", "");
    if (trigger == "\"" || trigger == "/") return list;
  }
  // The word being typed is not part of the context.
  while (offset > 0 && is_identifier_byte(static_cast<unsigned char>(doc->text[offset - 1]))) {
    --offset;
  }
  Context c = context_of(tokenize(std::string_view(doc->text).substr(0, offset)));
  json items = Completer(*a, c, server.snippet_support()).run();
  // A stable order, each label once (a variable hides an object of the same name).
  std::map<std::string, json> by_label;
  for (auto& item : items) by_label.try_emplace(item["label"].get<std::string>(), std::move(item));
  for (auto& [label, item] : by_label) list["items"].push_back(std::move(item));
  return list;
}

}  // namespace coplan::lsp
