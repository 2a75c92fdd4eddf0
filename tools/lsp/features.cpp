// Diagnostics, hover, navigation, rename, formatting and quick fixes.
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "compiler/diagnostics/codes.hpp"
#include "compiler/format/formatter.hpp"
#include "compiler/parser/parser.hpp"
#include "tools/lsp/server.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

json position_json(const SourceManager& sm, uint32_t file, uint32_t offset) {
  auto [line, character] = sm.lsp_position(file, offset);
  return {{"line", line}, {"character", character}};
}

json range_json(const SourceManager& sm, SourceRange r) {
  return {{"start", position_json(sm, r.file, r.begin)},
          {"end", position_json(sm, r.file, std::max(r.begin, r.end))}};
}

// Diagnostic ranges end where `coplan check` ends them: before trailing space and comments.
json diagnostic_range(const SourceManager& sm, SourceRange r) {
  return range_json(sm, {r.file, r.begin, sm.significant_end(r)});
}

json location_json(const Server& server, const Analysis& a, SourceRange r) {
  return {{"uri", server.uri_of(a.path_of(r.file))}, {"range", range_json(a.sources(), r)}};
}

int severity_of(Severity s) {
  switch (s) {
    case Severity::Error:
      return 1;
    case Severity::Warning:
      return 2;
    case Severity::Note:
      return 3;
  }
  return 1;
}

json diagnostic_json(const Server& server, const Analysis& a, const Diagnostic& d) {
  const auto& sm = a.sources();
  json related = json::array();
  for (const auto& n : d.notes) {
    SourceRange where = n.has_range ? n.range : d.range;
    json loc = {{"uri", server.uri_of(a.path_of(where.file))},
                {"range", diagnostic_range(sm, where)}};
    related.push_back({{"location", loc}, {"message", n.message}});
  }
  json out = {{"range", diagnostic_range(sm, d.range)},
              {"severity", severity_of(d.severity)},
              {"code", d.code},
              {"codeDescription", {{"href", diagnostic_doc_url(d.code)}}},
              {"source", "coplan"},
              {"message", d.message}};
  if (!related.empty()) out["relatedInformation"] = related;
  return out;
}

struct Cursor {
  const Analysis* analysis = nullptr;
  uint32_t offset = 0;
  const Occurrence* occurrence = nullptr;
};

Cursor cursor_at(const Server& server, const json& params) {
  Cursor c;
  c.analysis = server.analysis(params.at("textDocument").at("uri").get<std::string>());
  if (!c.analysis) return c;
  const auto& p = params.at("position");
  c.offset = c.analysis->sources().offset_of_lsp(c.analysis->file(), p.at("line").get<uint32_t>(),
                                                 p.at("character").get<uint32_t>());
  c.occurrence = c.analysis->index().at(c.analysis->file(), c.offset);
  return c;
}

const Entity& entity_of(const Cursor& c) {
  return c.analysis->index().entities()[c.occurrence->entity];
}

std::string hover_markdown(const Entity& e) {
  std::string md = "```coplan\n" + e.signature + "\n```\n";
  md += "*" + std::string(to_string(e.kind)) + "*";
  if (!e.doc.empty()) md += "\n\n" + e.doc;
  if (!e.detail.empty()) md += "\n\n" + e.detail;
  return md;
}

json lsp_range_json(const LspRange& r) {
  return {{"start", {{"line", r.start_line}, {"character", r.start_character}}},
          {"end", {{"line", r.end_line}, {"character", r.end_character}}}};
}

// A name occurrence anywhere, identified by file and offset so that analyses agree.
struct Place {
  std::string path;
  uint32_t begin;
  bool operator<(const Place& o) const { return std::tie(path, begin) < std::tie(o.path, o.begin); }
};

struct Found {
  std::string uri;
  json range;
  bool declaration;
};

// Every occurrence of the cursor's entity in the analyses of all open documents.
std::map<Place, Found> occurrences_everywhere(const Server& server, const Cursor& c) {
  const Entity& target = entity_of(c);
  Place key{c.analysis->path_of(target.range.file), target.range.begin};
  std::map<Place, Found> out;
  for (const Document* doc : server.documents().all()) {
    const Analysis* a = server.analysis(doc->uri);
    if (!a || !a->depends().count(key.path)) continue;
    const auto& entities = a->index().entities();
    for (const auto& o : a->index().occurrences()) {
      const Entity& e = entities[o.entity];
      if (e.range.begin != key.begin || a->path_of(e.range.file) != key.path) continue;
      Place where{a->path_of(o.range.file), o.range.begin};
      out.try_emplace(where, Found{server.uri_of(where.path), range_json(a->sources(), o.range),
                                   o.declaration});
    }
  }
  // The workspace: every indexed file that sees the declaration.
  for (const auto& [path, f] : server.workspace().files()) {
    if (!f.depends.count(key.path)) continue;
    for (const auto& n : f.names) {
      if (n.decl_begin != key.begin || n.decl_path != key.path) continue;
      out.try_emplace(Place{path, n.begin},
                      Found{server.uri_of(path), lsp_range_json(n.range), n.declaration});
    }
  }
  return out;
}

bool below_dir(const std::string& path, const std::string& dir) {
  return path.size() > dir.size() && path.compare(0, dir.size(), dir) == 0 &&
         (dir.back() == '/' || path[dir.size()] == '/');
}

std::string shown_name(const Server& server, const std::string& importer, const std::string& path);

// Where a declaration is, for a message: `stool.task:15`.
std::string where_text(const Server& server, const std::string& from, const std::string& path,
                       uint32_t line) {
  return shown_name(server, from, path) + ":" + std::to_string(line + 1);
}

// Names that live in one namespace for the whole program: everything but variables, the nodes
// of a network and the values of a node.
bool global_kind(EntityKind kind, const std::string& container) {
  if (kind == EntityKind::Variable || kind == EntityKind::Node) return false;
  return !(kind == EntityKind::Value && container.find('.') != std::string::npos);
}

// Throws the reason why the cursor's name cannot be renamed to `name`, if there is one.
void check_rename(const Server& server, const Cursor& c, const std::string& name) {
  const Analysis& a = *c.analysis;
  const Entity& target = entity_of(c);
  std::string decl_path = a.path_of(target.range.file);
  if (below_dir(decl_path, server.stdlib_dir())) {
    throw RpcError{kRequestFailed, "'" + target.name + "' is declared in the standard library (" +
                                       shown_name(server, decl_path, decl_path) +
                                       "), which a rename does not change"};
  }
  if (name.empty() || name == target.name) return;
  auto taken = [&](const std::string& what) {
    throw RpcError{kRequestFailed, "cannot rename '" + target.name + "' to '" + name + "': '" +
                                       name + "' is already " + what};
  };
  const auto& entities = a.index().entities();
  const sema::Model& model = a.model();
  if (target.kind == EntityKind::Variable) {
    // Another variable of the same declaration, or a name it would hide.
    for (const auto& d : a.program().modules[a.module()].decls) {
      if (target.range.file != a.file() || target.range.begin < d.range.begin ||
          target.range.begin >= d.range.end) {
        continue;
      }
      for (const auto& e : entities) {
        if (e.kind == EntityKind::Variable && e.name == name && e.range.file == a.file() &&
            e.range.begin >= d.range.begin && e.range.begin < d.range.end) {
          taken("a variable here (" + e.signature + ")");
        }
      }
    }
    if (const auto* s = model.find(name)) {
      auto [line, character] = a.sources().lsp_position(s->range.file, s->range.begin);
      taken("declared (" + std::string(sema::to_string(s->kind)) + " at " +
            where_text(server, decl_path, a.path_of(s->range.file), line) +
            "), which the variable would hide");
    }
    return;
  }
  if (target.kind == EntityKind::Node || !global_kind(target.kind, target.type)) {
    // A node among the nodes of its network; a value among the values of its node.
    for (const auto& net : model.networks) {
      for (const auto& node : net.nodes) {
        if (!node.decl) continue;
        bool is_node = node.decl->name.range.file == target.range.file &&
                       node.decl->name.range.begin == target.range.begin;
        bool has_value = false;
        for (const auto& v : node.decl->values) {
          has_value = has_value ||
                      (v.range.file == target.range.file && v.range.begin == target.range.begin);
        }
        if (is_node && net.find_node(name) != sema::kNone) {
          taken("a node of network " + net.name.str());
        }
        if (has_value) {
          for (const auto& v : node.values) {
            if (v == name) taken("a value of " + net.name.str() + "." + node.name.str());
          }
        }
      }
    }
    return;
  }
  // A declaration of every program that sees the renamed one: the open documents' and, through
  // the workspace index, every indexed file's.
  for (const Document* doc : server.documents().all()) {
    const Analysis* other = server.analysis(doc->uri);
    if (!other || !other->depends().count(decl_path)) continue;
    for (const auto& e : other->index().entities()) {
      if (e.name != name || !global_kind(e.kind, e.type)) continue;
      auto [line, character] = other->sources().lsp_position(e.range.file, e.range.begin);
      taken("declared: " + e.signature + " (" +
            where_text(server, decl_path, other->path_of(e.range.file), line) + ")");
    }
  }
  const auto& files = server.workspace().files();
  std::set<std::string> seen;
  for (const auto& [path, f] : files) {
    if (f.depends.count(decl_path)) seen.insert(f.depends.begin(), f.depends.end());
  }
  for (const auto& path : seen) {
    auto it = files.find(path);
    if (it == files.end()) continue;
    for (const auto& s : it->second.symbols) {
      if (s.name == name && global_kind(s.kind, s.container)) {
        taken("declared: " + s.signature + " (" +
              where_text(server, decl_path, path, s.range.start_line) + ")");
      }
    }
  }
}

json text_edit(json range, const std::string& text) {
  return {{"range", std::move(range)}, {"newText", text}};
}

}  // namespace

namespace {

// How a file is named in a summary: `std/…` in the standard library, relative to the
// importing file's folder below it, else its full path.
std::string shown_name(const Server& server, const std::string& importer, const std::string& path) {
  namespace fs = std::filesystem;
  auto below = [](const fs::path& p, const fs::path& dir) -> std::optional<std::string> {
    fs::path rel = p.lexically_relative(dir);
    if (rel.empty() || *rel.begin() == "..") return std::nullopt;
    return rel.generic_string();
  };
  if (auto in_std = below(path, server.stdlib_dir())) return "std/" + *in_std;
  if (auto rel = below(path, fs::path(importer).parent_path())) return *rel;
  return path;
}

std::string count_text(std::size_t n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

// One diagnostic at an import of the document that summarises the errors and warnings of the
// files reached through it, as clangd does for headers; null when they have none.
json import_summary(const Server& server, const Analysis& a, const ast::Decl& decl,
                    const ast::ImportDecl& imp) {
  const Program& program = a.program();
  std::string target = resolve_import(a.path_of(a.file()), imp.path, server.stdlib_dir());
  auto file = a.file_of(target);
  if (!file || *file == a.file()) return nullptr;
  std::vector<bool> reached(program.modules.size(), false);
  std::vector<uint32_t> todo;
  for (uint32_t m = 0; m < program.modules.size(); ++m) {
    if (program.modules[m].file == *file) todo.push_back(m);
  }
  std::set<uint32_t> files;  // the files reached through the import, not the document itself
  while (!todo.empty()) {
    uint32_t m = todo.back();
    todo.pop_back();
    if (reached[m]) continue;
    reached[m] = true;
    if (program.modules[m].file != a.file()) files.insert(program.modules[m].file);
    for (uint32_t i : program.imports[m]) todo.push_back(i);
  }
  std::size_t errors = 0, warnings = 0;
  const Diagnostic* first = nullptr;
  std::set<uint32_t> with_problems;
  for (const auto& d : a.diagnostics().diagnostics()) {
    if (d.severity == Severity::Note || !files.count(d.range.file)) continue;
    // An open document is a root of the analysis and gets the lints an imported file does
    // not; its warnings are its own to show.
    if (d.severity == Severity::Warning && server.documents().find_path(a.path_of(d.range.file))) {
      continue;
    }
    (d.severity == Severity::Error ? errors : warnings)++;
    with_problems.insert(d.range.file);
    if (!first || (d.severity == Severity::Error && first->severity != Severity::Error)) first = &d;
  }
  if (!first) return nullptr;
  const std::string& importer = a.path_of(a.file());
  std::string names;
  for (uint32_t f : with_problems) {
    names += (names.empty() ? "" : ", ") + shown_name(server, importer, a.path_of(f));
  }
  std::string message =
      std::string(with_problems.size() == 1 ? "in imported file " : "in imported files ") + names +
      ": ";
  if (errors) message += count_text(errors, "error");
  if (warnings) message += (errors ? ", " : "") + count_text(warnings, "warning");
  const auto& sm = a.sources();
  json related = {{"location",
                   {{"uri", server.uri_of(a.path_of(first->range.file))},
                    {"range", diagnostic_range(sm, first->range)}}},
                  {"message", first->code + ": " + first->message}};
  return {{"range", diagnostic_range(sm, decl.range)},
          {"severity", severity_of(first->severity)},
          {"source", "coplan"},
          {"message", message},
          {"relatedInformation", json::array({related})}};
}

}  // namespace

json diagnostics_json(const Server& server, const Analysis& a) {
  json out = file_diagnostics_json(server, a, a.file());
  for (const auto& decl : a.program().modules[a.module()].decls) {
    if (const auto* imp = std::get_if<ast::ImportDecl>(&decl.node)) {
      json summary = import_summary(server, a, decl, *imp);
      if (!summary.is_null()) out.push_back(std::move(summary));
    }
  }
  return out;
}

namespace {

// Appends a JSON string as nlohmann::json dumps it (compact, invalid UTF-8 replaced).
void append_string(std::string& out, std::string_view s) {
  bool plain = true;
  for (char ch : s) {
    auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c >= 0x7F || c == '"' || c == '\\') {
      plain = false;
      break;
    }
  }
  if (plain) {
    out += '"';
    out += s;
    out += '"';
  } else {
    out += json(std::string(s)).dump(-1, ' ', false, json::error_handler_t::replace);
  }
}

void append_position(std::string& out, const SourceManager& sm, uint32_t file, uint32_t offset) {
  auto [line, character] = sm.lsp_position(file, offset);
  out += R"({"character":)";
  out += std::to_string(character);
  out += R"(,"line":)";
  out += std::to_string(line);
  out += '}';
}

// diagnostic_range(), as text.
void append_diagnostic_range(std::string& out, const SourceManager& sm, SourceRange r) {
  uint32_t end = std::max(r.begin, sm.significant_end(r));
  out += R"({"end":)";
  append_position(out, sm, r.file, end);
  out += R"(,"start":)";
  append_position(out, sm, r.file, r.begin);
  out += '}';
}

// diagnostic_json(), as text.
void append_diagnostic(std::string& out, const Server& server, const Analysis& a,
                       const Diagnostic& d) {
  const auto& sm = a.sources();
  out += R"({"code":)";
  append_string(out, d.code);
  out += R"(,"codeDescription":{"href":)";
  append_string(out, diagnostic_doc_url(d.code));
  out += R"(},"message":)";
  append_string(out, d.message);
  out += R"(,"range":)";
  append_diagnostic_range(out, sm, d.range);
  if (!d.notes.empty()) {
    out += R"(,"relatedInformation":[)";
    bool first = true;
    for (const auto& n : d.notes) {
      SourceRange where = n.has_range ? n.range : d.range;
      out += first ? "" : ",";
      first = false;
      out += R"({"location":{"range":)";
      append_diagnostic_range(out, sm, where);
      out += R"(,"uri":)";
      append_string(out, server.uri_of(a.path_of(where.file)));
      out += R"(},"message":)";
      append_string(out, n.message);
      out += '}';
    }
    out += ']';
  }
  out += R"(,"severity":)";
  out += std::to_string(severity_of(d.severity));
  out += R"(,"source":"coplan"})";
}

}  // namespace

std::string diagnostics_text(const Server& server, const Analysis& a) {
  std::string out = "[";
  bool first = true;
  for (const auto& d : a.diagnostics().diagnostics()) {
    if (d.range.file != a.file()) continue;
    out += first ? "" : ",";
    first = false;
    append_diagnostic(out, server, a, d);
  }
  for (const auto& decl : a.program().modules[a.module()].decls) {
    if (const auto* imp = std::get_if<ast::ImportDecl>(&decl.node)) {
      json summary = import_summary(server, a, decl, *imp);
      if (summary.is_null()) continue;
      out += first ? "" : ",";
      first = false;
      out += summary.dump(-1, ' ', false, json::error_handler_t::replace);
    }
  }
  out += ']';
  return out;
}

json file_diagnostics_json(const Server& server, const Analysis& a, uint32_t file) {
  json out = json::array();
  for (const auto& d : a.diagnostics().diagnostics()) {
    if (d.range.file == file) out.push_back(diagnostic_json(server, a, d));
  }
  return out;
}

json hover(const Server& server, const json& params) {
  Cursor c = cursor_at(server, params);
  if (!c.occurrence) return nullptr;
  return {{"contents", {{"kind", "markdown"}, {"value", hover_markdown(entity_of(c))}}},
          {"range", range_json(c.analysis->sources(), c.occurrence->range)}};
}

json definition(const Server& server, const json& params) {
  // An import path opens the file it names.
  const std::string& uri = params.at("textDocument").at("uri").get_ref<const std::string&>();
  const Document* doc = server.documents().find(uri);
  if (const SyntaxTree* tree = doc ? server.syntax(uri) : nullptr) {
    const auto& p = params.at("position");
    uint32_t offset = tree->sources().offset_of_lsp(tree->file(), p.at("line").get<uint32_t>(),
                                                    p.at("character").get<uint32_t>());
    if (auto target = import_target(server, *tree, doc->path, offset)) {
      json start = {{"line", 0}, {"character", 0}};
      return {{"uri", server.uri_of(*target)}, {"range", {{"start", start}, {"end", start}}}};
    }
  }
  Cursor c = cursor_at(server, params);
  if (!c.occurrence) return nullptr;
  return location_json(server, *c.analysis, entity_of(c).range);
}

json references(const Server& server, const json& params) {
  Cursor c = cursor_at(server, params);
  json out = json::array();
  if (!c.occurrence) return out;
  bool with_decl = params.value("context", json::object()).value("includeDeclaration", true);
  for (const auto& [place, found] : occurrences_everywhere(server, c)) {
    if (found.declaration && !with_decl) continue;
    out.push_back({{"uri", found.uri}, {"range", found.range}});
  }
  return out;
}

json highlights(const Server& server, const json& params) {
  Cursor c = cursor_at(server, params);
  json out = json::array();
  if (!c.occurrence) return out;
  for (const auto* o : c.analysis->index().references(c.occurrence->entity)) {
    if (o->range.file != c.analysis->file()) continue;
    out.push_back(
        {{"range", range_json(c.analysis->sources(), o->range)}, {"kind", o->declaration ? 3 : 2}});
  }
  return out;
}

json prepare_rename(const Server& server, const json& params) {
  Cursor c = cursor_at(server, params);
  if (!c.occurrence) return nullptr;
  check_rename(server, c, {});
  return {{"range", range_json(c.analysis->sources(), c.occurrence->range)},
          {"placeholder", entity_of(c).name}};
}

json rename(const Server& server, const json& params) {
  std::string name = params.at("newName").get<std::string>();
  if (!is_valid_name(name) || find_invalid_utf8(name)) {
    throw RpcError{kRequestFailed, "'" + name + "' is not a valid Coplan name"};
  }
  Cursor c = cursor_at(server, params);
  if (!c.occurrence) throw RpcError{kRequestFailed, "there is no name to rename here"};
  check_rename(server, c, name);
  json changes = json::object();
  for (const auto& [place, found] : occurrences_everywhere(server, c)) {
    changes[found.uri].push_back(text_edit(found.range, name));
  }
  return {{"changes", changes}};
}

json formatting(const Server& server, const json& params) {
  const std::string& uri = params.at("textDocument").at("uri").get_ref<const std::string&>();
  const Document* doc = server.documents().find(uri);
  const SyntaxTree* tree = server.syntax(uri);
  // Never format a file that does not parse.
  if (!doc || !tree || tree->has_errors()) return json::array();
  std::string formatted = format_module(tree->module(), doc->text);
  if (formatted == doc->text) return json::array();
  Position end = position_at(doc->text, doc->text.size());
  json range = {{"start", {{"line", 0}, {"character", 0}}},
                {"end", {{"line", end.line}, {"character", end.character}}}};
  return json::array({text_edit(range, formatted)});
}

namespace {

// What a fix-it does, as the title of its quick fix: "Change to 'has'".
std::string fixit_title(const SourceManager& sm, const FixIt& f) {
  const std::string& text = sm.file(f.range.file).text;
  uint32_t end = std::min<uint32_t>(std::max(f.range.begin, f.range.end), text.size());
  std::string old = f.range.begin < end ? text.substr(f.range.begin, end - f.range.begin) : "";
  auto shorten = [](std::string t) {
    std::size_t nl = t.find('\n');
    if (nl != std::string::npos || t.size() > 40)
      t = t.substr(0, std::min<std::size_t>(nl, 40)) + "…";
    return t;
  };
  if (f.replacement.empty()) return "Remove '" + shorten(old) + "'";
  if (old.empty()) return "Insert '" + shorten(f.replacement) + "'";
  return "Change to '" + shorten(f.replacement) + "'";
}

// The kinds of declaration an unknown-name diagnostic asks for, from its message
// ("unknown predicate 'hass'"); empty: not a name an import could bring.
std::set<EntityKind> wanted_kinds(const std::string& message) {
  using K = EntityKind;
  static const std::pair<const char*, std::set<EntityKind>> table[] = {
      {"unknown type or kind '", {K::Type, K::Kind}},
      {"unknown type '", {K::Type, K::Kind}},
      {"unknown kind '", {K::Kind}},
      {"unknown agent kind '", {K::Kind}},
      {"unknown predicate or state variable '", {K::Predicate, K::State}},
      {"unknown predicate '", {K::Predicate, K::State}},
      {"unknown state variable '", {K::State}},
      {"unknown operator '", {K::Operator}},
      {"unknown task or operator '", {K::Task, K::Operator}},
      {"unknown task '", {K::Task}},
      {"unknown network '", {K::Network}},
      {"unknown domain '", {K::Domain}},
      {"unknown variable or object '", {K::Object, K::Agent, K::Value}},
      {"unknown object '", {K::Object, K::Agent, K::Value}},
      {"unknown agent '", {K::Agent}},
  };
  for (const auto& [prefix, kinds] : table) {
    if (message.rfind(prefix, 0) == 0) return kinds;
  }
  if (message.find("which this module does not import") != std::string::npos) {
    return {K::Type,     K::Kind, K::Object,  K::Agent,  K::Predicate, K::State,
            K::Operator, K::Task, K::Network, K::Domain, K::Value};
  }
  return {};
}

// How the document would import a file: `std/assembly` in the standard library, else the path
// relative to the document's folder.
std::string import_path(const Server& server, const std::string& doc, const std::string& file) {
  namespace fs = std::filesystem;
  if (below_dir(file, server.stdlib_dir())) {
    std::string rel = fs::path(file).lexically_relative(server.stdlib_dir()).generic_string();
    if (rel.size() > 5 && rel.compare(rel.size() - 5, 5, ".task") == 0) rel.resize(rel.size() - 5);
    return "std/" + rel;
  }
  return fs::path(file).lexically_relative(fs::path(doc).parent_path()).generic_string();
}

// Where a new import goes: on the line after the last import, else after a leading domain
// declaration, else at the top.
std::pair<uint32_t, std::string> import_insertion(const Analysis& a, const std::string& line) {
  const auto& sm = a.sources();
  const std::string& text = sm.file(a.file()).text;
  const ast::Decl* after = nullptr;
  const auto& decls = a.program().modules[a.module()].decls;
  for (const auto& d : decls) {
    if (std::holds_alternative<ast::ImportDecl>(d.node)) after = &d;
  }
  if (!after && !decls.empty() && std::holds_alternative<ast::DomainDecl>(decls.front().node)) {
    after = &decls.front();
  }
  if (!after) return {0, line + "\n"};
  std::size_t end = std::min<std::size_t>(sm.significant_end(after->range), text.size());
  std::size_t nl = text.find('\n', end);
  if (nl == std::string::npos) return {static_cast<uint32_t>(text.size()), "\n" + line};
  return {static_cast<uint32_t>(nl + 1), line + "\n"};
}

// The files, other than the document and what it already loads, that declare `name` as one of
// the kinds: from the workspace index (the standard library is in it) and the open documents.
std::set<std::string> declaring_files(const Server& server, const Analysis& a,
                                      const std::string& name, const std::set<EntityKind>& kinds) {
  std::set<std::string> out;
  const std::string& self = a.path_of(a.file());
  auto consider = [&](const std::string& path, const std::set<std::string>& depends) {
    if (path == self || a.depends().count(path) || depends.count(self)) return;  // no cycles
    out.insert(path);
  };
  for (const auto& [path, f] : server.workspace().files()) {
    for (const auto& s : f.symbols) {
      if (s.name == name && kinds.count(s.kind) && global_kind(s.kind, s.container)) {
        consider(path, f.depends);
      }
    }
  }
  for (const Document* doc : server.documents().all()) {
    const Analysis* other = server.analysis(doc->uri);
    if (!other || server.workspace().files().count(doc->path)) continue;
    for (const auto& e : other->index().entities()) {
      if (e.range.file == other->file() && e.name == name && kinds.count(e.kind) &&
          global_kind(e.kind, e.type)) {
        consider(doc->path, other->depends());
      }
    }
  }
  return out;
}

}  // namespace

json code_actions(const Server& server, const json& params) {
  json out = json::array();
  const std::string& uri = params.at("textDocument").at("uri").get_ref<const std::string&>();
  const Analysis* a = server.analysis(uri);
  if (!a) return out;
  const auto& r = params.at("range");
  const auto& sm = a->sources();
  uint32_t begin =
      sm.offset_of_lsp(a->file(), r.at("start").at("line"), r.at("start").at("character"));
  uint32_t end = sm.offset_of_lsp(a->file(), r.at("end").at("line"), r.at("end").at("character"));
  const std::string& text = sm.file(a->file()).text;
  for (const auto& d : a->diagnostics().diagnostics()) {
    if (d.range.file != a->file()) continue;
    if (sm.significant_end(d.range) < begin || d.range.begin > end) continue;
    json diagnostic = json::array({diagnostic_json(server, *a, d)});
    // Imports that bring the unknown name, when it is declared in a module not imported.
    json imports = json::array();
    std::set<EntityKind> kinds =
        d.code == "E0102" ? wanted_kinds(d.message) : std::set<EntityKind>{};
    uint32_t name_end = std::min<uint32_t>(sm.significant_end(d.range), text.size());
    if (!kinds.empty() && d.range.begin < name_end) {
      std::string name = text.substr(d.range.begin, name_end - d.range.begin);
      for (const auto& file : declaring_files(server, *a, name, kinds)) {
        std::string line = "import \"" + import_path(server, a->path_of(a->file()), file) + "\";";
        auto [at, insert] = import_insertion(*a, line);
        json edit = text_edit(range_json(sm, {a->file(), at, at}), insert);
        imports.push_back({{"title", "Add `" + line + "`"},
                           {"kind", "quickfix"},
                           {"diagnostics", diagnostic},
                           {"edit", {{"changes", {{uri, json::array({edit})}}}}}});
      }
    }
    // The diagnostic's own fix-it: the confident repair, unless an import brings the name
    // exactly as written.
    if (!d.fixits.empty()) {
      json edits = json::object();
      std::string title;
      for (const auto& f : d.fixits) {
        edits[server.uri_of(a->path_of(f.range.file))].push_back(
            text_edit(range_json(sm, f.range), f.replacement));
        title += (title.empty() ? "" : "; ") + fixit_title(sm, f);
      }
      json action = {{"title", title},
                     {"kind", "quickfix"},
                     {"diagnostics", diagnostic},
                     {"edit", {{"changes", edits}}}};
      if (imports.empty()) action["isPreferred"] = true;
      out.push_back(std::move(action));
    }
    if (imports.size() == 1) imports[0]["isPreferred"] = true;
    for (auto& action : imports) out.push_back(std::move(action));
  }
  return out;
}

}  // namespace coplan::lsp
