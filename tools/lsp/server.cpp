#include "tools/lsp/server.hpp"

#include <cstdio>
#include <filesystem>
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
      {"documentRangeFormattingProvider", true},
      {"codeActionProvider", {{"codeActionKinds", {"quickfix"}}}},
      {"renameProvider", {{"prepareProvider", true}}},
      {"completionProvider", {{"triggerCharacters", {".", ":", " ", "{", "\"", "/"}}}},
      {"workspaceSymbolProvider", true},
      {"foldingRangeProvider", true},
      {"inlayHintProvider", {{"resolveProvider", false}}},
      {"signatureHelpProvider", {{"triggerCharacters", {"(", ","}}}},
      {"documentLinkProvider", {{"resolveProvider", false}}},
      {"semanticTokensProvider",
       {{"legend",
         {{"tokenTypes", semantic_token_types()}, {"tokenModifiers", semantic_token_modifiers()}}},
        {"full", true},
        {"range", false}}},
  };
}

struct Feature {
  json (*run)(const Server&, const json&);
  bool syntax_only;  // needs the syntax tree of the current text, not the analysis
};

const std::map<std::string, Feature>& features() {
  static const std::map<std::string, Feature> table = {
      {"textDocument/hover", {hover, false}},
      {"textDocument/definition", {definition, false}},
      {"textDocument/references", {references, false}},
      {"textDocument/documentHighlight", {highlights, false}},
      {"textDocument/prepareRename", {prepare_rename, false}},
      {"textDocument/rename", {rename, false}},
      {"textDocument/formatting", {formatting, true}},
      {"textDocument/rangeFormatting", {range_formatting, true}},
      {"textDocument/codeAction", {code_actions, false}},
      {"textDocument/documentSymbol", {document_symbols, true}},
      {"textDocument/completion", {completion, false}},
      {"workspace/symbol", {workspace_symbols, false}},
      {"textDocument/foldingRange", {folding_ranges, true}},
      {"textDocument/signatureHelp", {signature_help, false}},
      {"textDocument/inlayHint", {inlay_hints, false}},
      {"textDocument/documentLink", {document_links, true}},
      {"textDocument/semanticTokens/full", {semantic_tokens, true}},
  };
  return table;
}

// Whether a message changes the text of a document: its URI, else empty.
std::string changed_uri(const json& message) {
  if (!message.is_object() || message.contains("id")) return {};
  auto m = message.find("method");
  if (m == message.end() || !m->is_string()) return {};
  const std::string& method = m->get_ref<const std::string&>();
  if (method != "textDocument/didChange" && method != "textDocument/didOpen" &&
      method != "textDocument/didClose") {
    return {};
  }
  auto p = message.find("params");
  if (p == message.end() || !p->is_object()) return {};
  auto td = p->find("textDocument");
  if (td == p->end() || !td->is_object()) return {};
  auto uri = td->find("uri");
  return uri != td->end() && uri->is_string() ? uri->get<std::string>() : std::string();
}

// The id of a `$/cancelRequest`, as JSON text; empty for any other message.
std::string cancelled_id(const json& message) {
  if (!message.is_object() || message.contains("id")) return {};
  auto m = message.find("method");
  if (m == message.end() || *m != "$/cancelRequest") return {};
  auto p = message.find("params");
  if (p == message.end() || !p->is_object() || !p->contains("id")) return {};
  const json& id = (*p)["id"];
  return id.is_string() || id.is_number_integer() ? id.dump() : std::string();
}

}  // namespace

Server::Server(Sink send, ServerOptions options)
    : send_(std::move(send)), options_(std::move(options)) {
  stdlib_ = canonical_path(options_.load.stdlib_dir.empty() ? default_stdlib_dir()
                                                            : options_.load.stdlib_dir);
  workspace_ = std::make_unique<WorkspaceIndex>(options_.load, stdlib_);
}

Server::~Server() {
  workspace_.reset();  // joins the indexing thread, which may still queue messages
}

const WorkspaceIndex& Server::workspace() const {
  if (!workspace_->started()) workspace_->start(folders_, docs_, false, nullptr);
  workspace_->update(docs_);
  return *workspace_;
}

void Server::wait_for_index() {
  workspace();
  send_queued();
}

void Server::send_queued() {
  std::vector<json> queued;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queued.swap(queue_);
  }
  for (auto& m : queued) send_(m);
}

void Server::request_client(const std::string& method, json params) {
  send_({{"jsonrpc", "2.0"},
         {"id", "coplan/" + std::to_string(next_request_++)},
         {"method", method},
         {"params", std::move(params)}});
}

void Server::initialized() {
  if (watch_registration_) {
    json watcher = {{"globPattern", "**/*.task"}};
    request_client(
        "client/registerCapability",
        {{"registrations",
          json::array({{{"id", "coplan/watch"},
                        {"method", "workspace/didChangeWatchedFiles"},
                        {"registerOptions", {{"watchers", json::array({watcher})}}}}})}});
  }
  start_index();
}

void Server::start_index() {
  if (workspace_->started()) return;
  WorkspaceIndex::ProgressSink progress;
  if (work_done_progress_) {
    const std::string token = "coplan/index";
    request_client("window/workDoneProgress/create", {{"token", token}});
    bool background = options_.index_in_background;
    auto out = [this, background](json m) {
      if (!background) {
        send_(m);
      } else if (options_.background_send) {
        options_.background_send(m);
      } else {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        queue_.push_back(std::move(m));
      }
    };
    progress = [out, token](const WorkspaceIndex::Progress& p) {
      json value;
      std::string files = std::to_string(p.total) + (p.total == 1 ? " file" : " files");
      if (p.finished) {
        value = {{"kind", "end"}, {"message", files + " indexed"}};
      } else if (p.done == 0) {
        value = {{"kind", "begin"},
                 {"title", "Indexing the workspace"},
                 {"message", "0/" + files},
                 {"percentage", 0},
                 {"cancellable", false}};
      } else {
        value = {{"kind", "report"},
                 {"message", std::to_string(p.done) + "/" + files},
                 {"percentage", p.total ? p.done * 100 / p.total : 100}};
      }
      out({{"jsonrpc", "2.0"},
           {"method", "$/progress"},
           {"params", {{"token", token}, {"value", value}}}});
    };
  }
  workspace_->start(folders_, docs_, options_.index_in_background, std::move(progress));
}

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
  send_queued();
  handle_message(message);
  if (!deferred_) settle(true);
  send_queued();
}

void Server::post(Frame frame) {
  Posted p;
  if (frame.kind == Frame::Kind::message && !json_too_deep(frame.body) &&
      json_nul_offset(frame.body) == std::string_view::npos) {
    // Parsed here, off the server's thread; what does not parse is left for handle(), which
    // answers it.
    try {
      p.message = json::parse(frame.body);
      frame.body.clear();
      frame.body.shrink_to_fit();
    } catch (const json::exception&) {
    }
  }
  std::string cancel = p.message ? cancelled_id(*p.message) : std::string();
  if (p.message) p.changes = changed_uri(*p.message);
  p.frame = std::move(frame);
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    if (!cancel.empty()) cancelled_.insert(cancel);
    if (!p.changes.empty()) ++changes_waiting_[p.changes];
    inbox_.push_back(std::move(p));
  }
  inbox_ready_.notify_one();
}

void Server::end_of_input() {
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    input_ended_ = true;
  }
  inbox_ready_.notify_one();
}

void Server::stop() {
  workspace_.reset();
  exited_ = true;
}

bool Server::change_waiting(const std::string& uri) {
  std::lock_guard<std::mutex> lock(inbox_mutex_);
  auto it = changes_waiting_.find(uri);
  return it != changes_waiting_.end() && it->second > 0;
}

void Server::run() {
  deferred_ = true;
  while (!exited_) {
    Posted p;
    bool more = false;
    bool cancelled = false;
    {
      std::unique_lock<std::mutex> lock(inbox_mutex_);
      inbox_ready_.wait(lock, [&] { return !inbox_.empty() || input_ended_; });
      if (inbox_.empty()) break;
      p = std::move(inbox_.front());
      inbox_.pop_front();
      more = !inbox_.empty();
      if (!p.changes.empty() && --changes_waiting_[p.changes] <= 0) {
        changes_waiting_.erase(p.changes);
      }
      if (p.message) {
        if (std::string c = cancelled_id(*p.message); !c.empty()) {
          // The request came before its cancellation and has been answered by now.
          cancelled_.erase(c);
        } else if (p.message->is_object() && p.message->contains("id") &&
                   p.message->contains("method")) {
          cancelled = cancelled_.erase((*p.message)["id"].dump()) > 0;
        }
      }
    }
    if (cancelled) {
      reply_error((*p.message)["id"], kRequestCancelled, "the request was cancelled");
    } else if (p.message) {
      handle(*p.message);
    } else {
      handle(p.frame);
    }
    if (!more) {
      settle(false);
      send_queued();
    }
  }
  deferred_ = false;
}

void Server::handle_message(const json& message) {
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
  if (!it->second.syntax_only) settle(true);
  return it->second.run(*this, params);
}

json Server::initialize(const json& params) {
  if (initialized_) throw RpcError{kInvalidRequest, "initialize was already received"};
  if (!params.is_object()) throw RpcError{kInvalidParams, "params must be an object"};
  initialized_ = true;
  json caps = params.value("capabilities", json::object());
  auto flag = [&](std::initializer_list<const char*> keys) {
    const json* j = &caps;
    for (const char* k : keys) {
      if (!j->is_object() || !j->contains(k)) return false;
      j = &(*j)[k];
    }
    return j->is_boolean() && j->get<bool>();
  };
  work_done_progress_ = flag({"window", "workDoneProgress"});
  watch_registration_ = flag({"workspace", "didChangeWatchedFiles", "dynamicRegistration"});
  snippet_support_ = flag({"textDocument", "completion", "completionItem", "snippetSupport"});
  // The workspace folders; else the root (rootUri, or the older rootPath).
  std::vector<std::string> uris;
  if (params.contains("workspaceFolders") && params["workspaceFolders"].is_array()) {
    for (const auto& f : params["workspaceFolders"]) {
      if (f.is_object() && f.contains("uri") && f["uri"].is_string()) uris.push_back(f["uri"]);
    }
  }
  if (uris.empty() && params.contains("rootUri") && params["rootUri"].is_string()) {
    uris.push_back(params["rootUri"]);
  }
  if (uris.empty() && params.contains("rootPath") && params["rootPath"].is_string()) {
    uris.push_back(path_to_uri(params["rootPath"].get<std::string>()));
  }
  for (const auto& u : uris) {
    std::string path = canonical_path(uri_to_path(u));
    std::error_code ec;
    // Only folders, and never the whole file system.
    if (path != "/" && std::filesystem::is_directory(path, ec)) folders_.push_back(path);
  }
  return {{"capabilities", capabilities()},
          {"serverInfo", {{"name", "coplan"}, {"version", COPLAN_LSP_VERSION}}}};
}

void Server::notification(const std::string& method, const json& params) {
  if (method == "exit") {
    exited_ = true;
    return;
  }
  if (!initialized_ || shutdown_) return;
  if (method == "initialized") initialized();
  if (method == "workspace/didChangeWatchedFiles") did_change_watched_files(params);
  if (method == "textDocument/didOpen") did_open(params);
  if (method == "textDocument/didChange") did_change(params);
  if (method == "textDocument/didClose") did_close(params);
}

void Server::did_change_watched_files(const json& params) {
  bool any = false;
  for (const auto& change : params.at("changes")) {
    std::string path = canonical_path(uri_to_path(change.at("uri").get<std::string>()));
    workspace_->changed(path);
    any = true;
  }
  if (!any) return;
  // The open documents read the files they import again: every one of them, since a file
  // created where an import pointed is not yet among what it depends on.
  for (const Document* doc : docs_.all()) stale_.insert(doc->uri);
  imported_stale_ = true;
}

void Server::did_open(const json& params) {
  const auto& td = params.at("textDocument");
  const Document& doc = docs_.open(td.at("uri").get<std::string>(),
                                   td.at("text").get<std::string>(), td.value("version", 0LL));
  syntax_.erase(doc.uri);
  workspace_->changed(doc.path);
  refresh(doc.path);
}

void Server::did_change(const json& params) {
  const std::string& uri = uri_param(params);
  long long version = params["textDocument"].value("version", 0LL);
  const Document* doc = docs_.change(uri, params.at("contentChanges"), version);
  if (!doc) return;
  syntax_.erase(uri);
  workspace_->changed(doc->path);
  refresh(doc->path);
}

void Server::did_close(const json& params) {
  std::string uri = uri_param(params);
  const Document* doc = docs_.find(uri);
  if (!doc) return;
  std::string path = doc->path;
  docs_.close(uri);
  workspace_->changed(path);
  analyses_.erase(uri);
  syntax_.erase(uri);
  stale_.erase(uri);
  send_({{"jsonrpc", "2.0"},
         {"method", "textDocument/publishDiagnostics"},
         {"params", {{"uri", uri}, {"diagnostics", json::array()}}}});
  refresh(path);
  imported_stale_ = true;  // what only the closed document imported is cleared
}

void Server::refresh(const std::string& path) {
  for (const Document* doc : docs_.all()) {
    const Analysis* a = analysis(doc->uri);
    if (doc->path == path || !a || a->depends().count(path)) stale_.insert(doc->uri);
  }
}

void Server::settle(bool all) {
  bool any = false;
  for (auto it = stale_.begin(); it != stale_.end();) {
    const Document* doc = docs_.find(*it);
    if (!doc) {
      it = stale_.erase(it);
      continue;
    }
    // A change of the document is waiting: its analysis would be out of date at once.
    if (!all && change_waiting(doc->uri)) {
      ++it;
      continue;
    }
    analyse(*doc);
    it = stale_.erase(it);
    any = true;
    // A publish for a version already superseded is not sent; the waiting change's is.
    if (!change_waiting(doc->uri)) publish(*doc);
  }
  if (any || imported_stale_) {
    imported_stale_ = false;
    publish_imported();
  }
}

const SyntaxTree* Server::syntax(const std::string& uri) const {
  const Document* doc = docs_.find(uri);
  if (!doc) return nullptr;
  auto& tree = syntax_[uri];
  if (!tree) {
    tree = std::make_unique<SyntaxTree>(doc->path, doc->text, doc->version);
  }
  return tree.get();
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
  if (options_.send_text) {
    // Keys in the order the JSON value would dump them.
    std::string text =
        R"({"jsonrpc":"2.0","method":"textDocument/publishDiagnostics","params":{"diagnostics":)";
    text += diagnostics_text(*this, *a);
    text += R"(,"uri":)";
    text += json(doc.uri).dump(-1, ' ', false, json::error_handler_t::replace);
    text += R"(,"version":)";
    text += std::to_string(doc.version);
    text += "}}";
    options_.send_text(std::move(text));
    return;
  }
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
