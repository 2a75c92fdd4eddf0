// textDocument/inlayHint: the columns of a CPT's rows named before each cell — the parent
// node before each value of the row's key (`ObjectId:` before `CF`), the node's value before
// each number (`GrabLeft:` before `2`).
#include "tools/lsp/server.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

class HintWriter {
 public:
  HintWriter(const Analysis& a, uint32_t from, uint32_t to) : a_(a), from_(from), to_(to) {}

  void table(const ast::CptDecl& cpt, std::string_view network) {
    const auto* s = a_.model().find(network);
    if (!s || s->kind != sema::SymbolKind::Network) return;
    const sema::Network& net = a_.model().networks[s->index];
    int n = net.find_node(cpt.node.text);
    if (n == sema::kNone) return;
    const sema::BnNode& node = net.nodes[n];
    for (const auto& row : cpt.rows) {
      if (row.range.end < from_ || row.range.begin > to_) continue;
      for (std::size_t k = 0; k < row.key.size() && k < node.parents.size(); ++k) {
        hint(row.key[k].range.begin, std::string(net.nodes[node.parents[k]].name));
      }
      for (std::size_t v = 0; v < row.value_ranges.size() && v < node.values.size(); ++v) {
        hint(row.value_ranges[v].begin, std::string(node.values[v]));
      }
    }
  }

  json take() { return std::move(out_); }

 private:
  void hint(uint32_t offset, const std::string& column) {
    if (offset < from_ || offset > to_) return;
    auto [line, character] = a_.sources().lsp_position(a_.file(), offset);
    out_.push_back({{"position", {{"line", line}, {"character", character}}},
                    {"label", column + ":"},
                    {"kind", 2},  // Parameter
                    {"paddingRight", true}});
  }

  const Analysis& a_;
  uint32_t from_, to_;
  json out_ = json::array();
};

}  // namespace

json inlay_hints(const Server& server, const json& params) {
  const Analysis* a = server.analysis(params.at("textDocument").at("uri").get<std::string>());
  if (!a) return json::array();
  const auto& r = params.at("range");
  const auto& sm = a->sources();
  uint32_t from = sm.offset_of_lsp(a->file(), r.at("start").at("line").get<uint32_t>(),
                                   r.at("start").at("character").get<uint32_t>());
  uint32_t to = sm.offset_of_lsp(a->file(), r.at("end").at("line").get<uint32_t>(),
                                 r.at("end").at("character").get<uint32_t>());
  HintWriter w(*a, from, to);
  for (const auto& d : a->program().modules[a->module()].decls) {
    if (const auto* cpt = std::get_if<ast::CptDecl>(&d.node)) {
      if (cpt->network) w.table(*cpt, cpt->network->text);
    } else if (const auto* bn = std::get_if<ast::BnDecl>(&d.node)) {
      for (const auto& c : bn->cpts) w.table(c, bn->name.text);
    }
  }
  return w.take();
}

}  // namespace coplan::lsp
