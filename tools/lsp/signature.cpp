// textDocument/signatureHelp: the signature of the operator, task, predicate or state variable
// whose argument list the cursor is in, with the parameter being written.
#include "compiler/parser/parser.hpp"
#include "tools/lsp/server.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

struct OpenCall {
  std::size_t paren = 0;  // offset of the `(`
  uint32_t commas = 0;    // at its depth, before the cursor
};

// The innermost `(` before `offset` that is not closed before it, outside comments and
// strings; none at the top level of the text.
std::optional<OpenCall> open_call(std::string_view text, std::size_t offset) {
  auto comments = scan_comments(text.substr(0, offset));
  std::vector<OpenCall> open;
  std::size_t c = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (c < comments.size() && comments[c].begin == i) {
      i = std::max<std::size_t>(comments[c++].end, i + 1) - 1;
      continue;
    }
    char ch = text[i];
    if (ch == '"') {
      while (++i < offset && text[i] != '"' && text[i] != '\n') {
        if (text[i] == '\\') ++i;
      }
    } else if (ch == '(') {
      open.push_back({i, 0});
    } else if (ch == ')') {
      if (!open.empty()) open.pop_back();
    } else if (ch == ',') {
      if (!open.empty()) ++open.back().commas;
    } else if (ch == ';' || ch == '{' || ch == '}') {
      open.clear();  // a call does not go on past the end of a statement
    }
  }
  if (open.empty()) return std::nullopt;
  return open.back();
}

// The parameters of a one-line signature `operator get(a: Arm, p: Part) by a`.
std::vector<std::string> parameters_of(const std::string& signature) {
  std::vector<std::string> out;
  std::size_t open = signature.find('(');
  if (open == std::string::npos) return out;
  int depth = 0;
  std::string current;
  for (std::size_t i = open + 1; i < signature.size(); ++i) {
    char ch = signature[i];
    if (ch == '(') ++depth;
    if (ch == ')' && depth-- == 0) break;
    if (ch == ',' && depth == 0) {
      out.push_back(current);
      current.clear();
      continue;
    }
    if (!(current.empty() && ch == ' ')) current += ch;
  }
  if (!current.empty()) out.push_back(current);
  return out;
}

bool callable(EntityKind k) {
  return k == EntityKind::Operator || k == EntityKind::Task || k == EntityKind::Predicate ||
         k == EntityKind::State;
}

}  // namespace

json signature_help(const Server& server, const json& params) {
  const std::string& uri = params.at("textDocument").at("uri").get_ref<const std::string&>();
  const Document* doc = server.documents().find(uri);
  const Analysis* a = server.analysis(uri);
  if (!doc || !a) return nullptr;
  const auto& p = params.at("position");
  std::size_t offset =
      offset_at(doc->text, {p.at("line").get<uint32_t>(), p.at("character").get<uint32_t>()});
  auto call = open_call(doc->text, offset);
  if (!call) return nullptr;
  // The name just before the `(`.
  std::size_t end = call->paren;
  while (end > 0 && (doc->text[end - 1] == ' ' || doc->text[end - 1] == '\t')) --end;
  std::size_t begin = end;
  while (begin > 0 && is_identifier_byte(static_cast<unsigned char>(doc->text[begin - 1]))) {
    --begin;
  }
  if (begin == end) return nullptr;
  std::string name = doc->text.substr(begin, end - begin);
  // The declaration the name refers to where the analysis resolved it, else the first callable
  // declaration of that name the document sees.
  const Index& index = a->index();
  const Entity* entity = nullptr;
  if (const Occurrence* o = index.at(a->file(), static_cast<uint32_t>(begin))) {
    const Entity& e = index.entities()[o->entity];
    if (e.name == name && callable(e.kind)) entity = &e;
  }
  for (const auto& e : index.entities()) {
    if (entity) break;
    if (e.name == name && callable(e.kind)) entity = &e;
  }
  if (!entity) return nullptr;
  auto names = parameters_of(entity->signature);
  json parameters = json::array();
  for (const auto& n : names) parameters.push_back({{"label", n}});
  json signature = {{"label", entity->signature}, {"parameters", parameters}};
  if (!entity->doc.empty()) {
    signature["documentation"] = {{"kind", "markdown"}, {"value", entity->doc}};
  }
  uint32_t active = names.empty() ? 0 : std::min<uint32_t>(call->commas, names.size() - 1);
  signature["activeParameter"] = active;
  return {{"signatures", json::array({signature})},
          {"activeSignature", 0},
          {"activeParameter", active}};
}

}  // namespace coplan::lsp
