#include "tools/lsp/server.hpp"

#include <cstdio>
#include <set>

#include "compiler/support/json_text.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

// JSON-RPC messages of the protocol nest a dozen levels; this is far beyond any of them.
constexpr std::size_t kMaxJsonDepth = 512;

bool json_too_deep(std::string_view text) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return true;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return false;
}

const std::string& uri_param(const json& params) {
  return params.at("textDocument").at("uri").get_ref<const std::string&>();
}

json capabilities() {
  return {
      {"positionEncoding", "utf-16"},
      {"textDocumentSync", {{"openClose", true}, {"change", 2}, {"save", false}}},
      {"hoverProvider", true},
      {"definitionProvider", true},
      {"referencesProvider", true},
      {"documentHighlightProvider", true},
      {"documentSymbolProvider", true},
      {"documentFormattingProvider", true},
      {"codeActionProvider", {{"codeActionKinds", {"quickfix"}}}},
      {"renameProvider", {{"prepareProvider", true}}},
      {"completionProvider", {{"triggerCharacters", {".", ":", " ", "{"}}}},
  };
}

using Feature = json (*)(const Server&, const json&);

const std::map<std::string, Feature>& features() {
  static const std::map<std::string, Feature> table = {
      {"textDocument/hover", hover},
      {"textDocument/definition", definition},
      {"textDocument/references", references},
      {"textDocument/documentHighlight", highlights},
      {"textDocument/prepareRename", prepare_rename},
      {"textDocument/rename", rename},
      {"textDocument/formatting", formatting},
      {"textDocument/codeAction", code_actions},
      {"textDocument/documentSymbol", document_symbols},
      {"textDocument/completion", completion},
  };
  return table;
}

}  // namespace

Server::Server(Sink send, ServerOptions options)
    : send_(std::move(send)), options_(std::move(options)) {
  stdlib_ = canonical_path(options_.load.stdlib_dir.empty() ? default_stdlib_dir()
                                                            : options_.load.stdlib_dir);
}

Server::~Server() = default;

const Analysis* Server::analysis(const std::string& uri) const {
  auto it = analyses_.find(uri);
  return it == analyses_.end() ? nullptr : it->second.get();
}

std::string Server::uri_of(const std::string& path) const {
  if (const Document* d = docs_.find_path(path)) return d->uri;
  return path_to_uri(path);
}

void Server::handle(const std::string& body) {
  if (json_too_deep(body)) {
    // Valid JSON perhaps, but copying or printing it would recurse as deep as it nests.
    Frame head;
    scan_message_head(std::string_view(body).substr(0, 64 << 10), head);
    std::string problem =
        "a message nested more than " + std::to_string(kMaxJsonDepth) + " levels deep was not read";
    if (head.id.is_null() || head.response) {
      log_error(problem);
    } else {
      reply_error(head.id, kInvalidRequest, problem);
    }
    return;
  }
  if (json_nul_offset(body) != std::string_view::npos) {
    reply_error(nullptr, kParseError, "invalid JSON: " + json_nul_message());
    return;
  }
  json message;
  try {
    message = json::parse(body);
  } catch (const json::exception& e) {
    reply_error(nullptr, kParseError, std::string("invalid JSON: ") + e.what());
    return;
  }
  handle(message);
}

void Server::handle(const Frame& frame) {
  switch (frame.kind) {
    case Frame::Kind::message:
      handle(frame.body);
      return;
    case Frame::Kind::bad_header:
      log_error(frame.problem);
      reply_error(nullptr, kParseError, frame.problem);
      return;
    case Frame::Kind::too_large: {
      std::string what = frame.method.empty() ? frame.problem : frame.method + ": " + frame.problem;
      log_error(what);
      if (!frame.id.is_null() && !frame.response) reply_error(frame.id, kInvalidRequest, what);
      return;
    }
  }
}

void Server::handle(const json& message) {
  if (!message.is_object() || !message.contains("method") || !message["method"].is_string()) {
    // Responses to requests we never send are ignored; anything else is an invalid request.
    if (message.is_object() && (message.contains("result") || message.contains("error"))) return;
    json id = message.is_object() && message.contains("id") ? message["id"] : json();
    reply_error(id, kInvalidRequest, "not a JSON-RPC request or notification");
    return;
  }
  const std::string& method = message["method"].get_ref<const std::string&>();
  json params = message.value("params", json::object());
  if (!message.contains("id")) {
    try {
      notification(method, params);
    } catch (const std::exception& e) {
      if (options_.log) options_.log(method + ": " + e.what());
    }
    return;
  }
  const json& id = message["id"];
  try {
    reply(id, request(method, params));
  } catch (const RpcError& e) {
    reply_error(id, e.code, e.message);
  } catch (const json::exception& e) {
    reply_error(id, kInvalidParams, std::string("invalid params: ") + e.what());
  } catch (const std::exception& e) {
    reply_error(id, kInternalError, e.what());
  }
}

json Server::request(const std::string& method, const json& params) {
  if (method == "initialize") return initialize(params);
  if (!initialized_) throw RpcError{kServerNotInitialized, "the server is not initialized"};
  if (method == "shutdown") {
    shutdown_ = true;
    return nullptr;
  }
  if (shutdown_) throw RpcError{kInvalidRequest, "the server is shutting down"};
  auto it = features().find(method);
  if (it == features().end()) throw RpcError{kMethodNotFound, "unknown method " + method};
  if (!params.is_object()) throw RpcError{kInvalidParams, "params must be an object"};
  return it->second(*this, params);
}

json Server::initialize(const json& params) {
  if (initialized_) throw RpcError{kInvalidRequest, "initialize was already received"};
  if (!params.is_object()) throw RpcError{kInvalidParams, "params must be an object"};
  initialized_ = true;
  return {{"capabilities", capabilities()},
          {"serverInfo", {{"name", "coplan"}, {"version", COPLAN_LSP_VERSION}}}};
}

void Server::notification(const std::string& method, const json& params) {
  if (method == "exit") {
    exited_ = true;
    return;
  }
  if (!initialized_ || shutdown_) return;
  if (method == "textDocument/didOpen") did_open(params);
  if (method == "textDocument/didChange") did_change(params);
  if (method == "textDocument/didClose") did_close(params);
}

void Server::did_open(const json& params) {
  const auto& td = params.at("textDocument");
  const Document& doc = docs_.open(td.at("uri").get<std::string>(),
                                   td.at("text").get<std::string>(), td.value("version", 0LL));
  refresh(doc.path);
}

void Server::did_change(const json& params) {
  const std::string& uri = uri_param(params);
  long long version = params["textDocument"].value("version", 0LL);
  const Document* doc = docs_.change(uri, params.at("contentChanges"), version);
  if (doc) refresh(doc->path);
}

void Server::did_close(const json& params) {
  std::string uri = uri_param(params);
  const Document* doc = docs_.find(uri);
  if (!doc) return;
  std::string path = doc->path;
  docs_.close(uri);
  analyses_.erase(uri);
  send_({{"jsonrpc", "2.0"},
         {"method", "textDocument/publishDiagnostics"},
         {"params", {{"uri", uri}, {"diagnostics", json::array()}}}});
  refresh(path);
  publish_imported();  // what only the closed document imported is cleared
}

void Server::refresh(const std::string& path) {
  bool any = false;
  for (const Document* doc : docs_.all()) {
    const Analysis* a = analysis(doc->uri);
    if (doc->path == path || !a || a->depends().count(path)) {
      analyse(*doc);
      publish(*doc);
      any = true;
    }
  }
  if (any) publish_imported();
}

void Server::publish_imported() {
  // What each analysis reports in the files it loaded that are not open documents; a file
  // loaded by several analyses gets each diagnostic once.
  std::map<std::string, std::map<std::string, json>> now;  // URI -> sorted key -> diagnostic
  for (const auto& [uri, a] : analyses_) {
    std::set<uint32_t> files;
    for (const auto& d : a->diagnostics().diagnostics()) {
      if (d.range.file != a->file()) files.insert(d.range.file);
    }
    for (uint32_t f : files) {
      const std::string& path = a->path_of(f);
      if (docs_.find_path(path)) continue;  // an open document publishes its own
      auto& out = now[uri_of(path)];
      for (auto& d : file_diagnostics_json(*this, *a, f)) {
        const auto& start = d["range"]["start"];
        char key[32];
        std::snprintf(key, sizeof key, "%010u:%010u:", start["line"].get<uint32_t>(),
                      start["character"].get<uint32_t>());
        out.try_emplace(key + d.dump(), std::move(d));
      }
    }
  }
  for (auto it = imported_published_.begin(); it != imported_published_.end();) {
    bool open = docs_.find(it->first) != nullptr;
    if (now.count(it->first) || open) {
      it = open ? imported_published_.erase(it) : std::next(it);
      continue;
    }
    send_({{"jsonrpc", "2.0"},
           {"method", "textDocument/publishDiagnostics"},
           {"params", {{"uri", it->first}, {"diagnostics", json::array()}}}});
    it = imported_published_.erase(it);
  }
  for (auto& [uri, sorted] : now) {
    json list = json::array();
    for (auto& [key, d] : sorted) list.push_back(std::move(d));
    auto [it, inserted] = imported_published_.try_emplace(uri, list);
    if (!inserted && it->second == list) continue;
    it->second = list;
    send_({{"jsonrpc", "2.0"},
           {"method", "textDocument/publishDiagnostics"},
           {"params", {{"uri", uri}, {"diagnostics", std::move(list)}}}});
  }
}

void Server::analyse(const Document& doc) {
  analyses_[doc.uri] = std::make_unique<Analysis>(docs_, doc, options_.load);
}

void Server::publish(const Document& doc) {
  const Analysis* a = analysis(doc.uri);
  if (!a) return;
  send_({{"jsonrpc", "2.0"},
         {"method", "textDocument/publishDiagnostics"},
         {"params",
          {{"uri", doc.uri},
           {"version", doc.version},
           {"diagnostics", diagnostics_json(*this, *a)}}}});
}

void Server::reply(const json& id, json result) {
  send_({{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result)}});
}

void Server::log_error(const std::string& message) {
  if (options_.log) options_.log(message);
  send_({{"jsonrpc", "2.0"},
         {"method", "window/logMessage"},
         {"params", {{"type", 1}, {"message", "coplan: " + message}}}});
}

void Server::reply_error(const json& id, int code, const std::string& message) {
  send_({{"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", code}, {"message", message}}}});
}

}  // namespace coplan::lsp
