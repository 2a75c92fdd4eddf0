#include "tools/lsp/client.hpp"

namespace coplan::lsp {

using nlohmann::json;

Client::Client(ServerOptions options)
    : server_([this](const json& m) { received_.push_back(m); }, std::move(options)) {}

json Client::request(const std::string& method, json params) {
  long long id = next_id_++;
  server_.handle(json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}});
  for (auto it = received_.rbegin(); it != received_.rend(); ++it) {
    if (it->contains("id") && (*it)["id"] == id) return *it;
  }
  return nullptr;
}

void Client::notify(const std::string& method, json params) {
  server_.handle(json{{"jsonrpc", "2.0"}, {"method", method}, {"params", params}});
}

void Client::send_raw(const std::string& body) {
  server_.handle(body);
}

json Client::start() {
  json r = request("initialize", {{"processId", nullptr}, {"capabilities", json::object()}});
  notify("initialized");
  return r;
}

void Client::open(const std::string& uri, const std::string& text, long long version) {
  notify("textDocument/didOpen",
         {{"textDocument",
           {{"uri", uri}, {"languageId", "coplan"}, {"version", version}, {"text", text}}}});
}

void Client::change_full(const std::string& uri, const std::string& text, long long version) {
  notify("textDocument/didChange", {{"textDocument", {{"uri", uri}, {"version", version}}},
                                    {"contentChanges", json::array({{{"text", text}}})}});
}

void Client::change_range(const std::string& uri, uint32_t line, uint32_t from, uint32_t line_end,
                          uint32_t to, const std::string& text, long long version) {
  json range = {{"start", {{"line", line}, {"character", from}}},
                {"end", {{"line", line_end}, {"character", to}}}};
  notify("textDocument/didChange",
         {{"textDocument", {{"uri", uri}, {"version", version}}},
          {"contentChanges", json::array({{{"range", range}, {"text", text}}})}});
}

void Client::close(const std::string& uri) {
  notify("textDocument/didClose", {{"textDocument", {{"uri", uri}}}});
}

namespace {

bool is_publish_for(const json& m, const std::string& uri) {
  return m.value("method", "") == "textDocument/publishDiagnostics" &&
         m["params"].value("uri", "") == uri;
}

}  // namespace

json Client::diagnostics(const std::string& uri) const {
  for (auto it = received_.rbegin(); it != received_.rend(); ++it) {
    if (is_publish_for(*it, uri)) return (*it)["params"]["diagnostics"];
  }
  return nullptr;
}

std::size_t Client::publish_count(const std::string& uri) const {
  std::size_t n = 0;
  for (const auto& m : received_) n += is_publish_for(m, uri) ? 1 : 0;
  return n;
}

json at(const std::string& uri, uint32_t line, uint32_t character) {
  return {{"textDocument", {{"uri", uri}}},
          {"position", {{"line", line}, {"character", character}}}};
}

}  // namespace coplan::lsp
