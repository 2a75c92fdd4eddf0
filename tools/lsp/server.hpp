// The Coplan language server: one JSON-RPC message in, zero or more messages out. The server is
// synchronous; the stdio loop (`coplan lsp`), the unit tests and the benchmark all drive it
// through handle().
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "compiler/driver/loader.hpp"
#include "tools/lsp/analysis.hpp"
#include "tools/lsp/documents.hpp"
#include "tools/lsp/transport.hpp"
#include "tools/lsp/workspace.hpp"

namespace coplan::lsp {

// JSON-RPC and LSP error codes.
enum ErrorCode {
  kParseError = -32700,
  kInvalidRequest = -32600,
  kMethodNotFound = -32601,
  kInvalidParams = -32602,
  kInternalError = -32603,
  kServerNotInitialized = -32002,
  kRequestFailed = -32803,
};

struct RpcError {
  int code;
  std::string message;
};

struct ServerOptions {
  LoadOptions load;
  // Where failures of notifications are reported (they have no response); empty: nowhere.
  std::function<void(const std::string&)> log;
  // The workspace index is first built on a thread of its own; false: while `initialized` is
  // handled (the order of all messages is then fixed, for transcript tests).
  bool index_in_background = true;
  // Where the indexing thread sends its progress notifications; it must be safe to call from
  // that thread while the server sends. Empty: they are queued and sent by the server's thread
  // with the next message it handles.
  std::function<void(const nlohmann::json&)> background_send;
};

class Server {
 public:
  using Sink = std::function<void(const nlohmann::json&)>;
  explicit Server(Sink send, ServerOptions options = {});
  ~Server();

  // Handles one message body; a body that is not JSON gets a ParseError response.
  void handle(const std::string& body);
  void handle(const nlohmann::json& message);
  // Handles what the transport read: a message, or a bad header block (a ParseError response,
  // id null) or a body over the size limit (an InvalidRequest response when it had an id); both
  // are also reported to the client as window/logMessage.
  void handle(const Frame& frame);

  bool exited() const { return exited_; }
  int exit_code() const { return shutdown_ ? 0 : 1; }

  // For features and tests.
  const DocumentStore& documents() const { return docs_; }
  const Analysis* analysis(const std::string& uri) const;
  std::string uri_of(const std::string& path) const;
  const std::string& stdlib_dir() const { return stdlib_; }
  // The workspace index, current with the open documents and the changes on disk reported so
  // far (waits for the first build; builds it here if `initialized` never came).
  const WorkspaceIndex& workspace() const;
  // Waits for the workspace index and sends what its thread queued.
  void wait_for_index();

 private:
  void handle_message(const nlohmann::json& message);
  nlohmann::json request(const std::string& method, const nlohmann::json& params);
  void notification(const std::string& method, const nlohmann::json& params);
  void reply(const nlohmann::json& id, nlohmann::json result);
  void reply_error(const nlohmann::json& id, int code, const std::string& message);
  void log_error(const std::string& message);  // window/logMessage, and options_.log

  nlohmann::json initialize(const nlohmann::json& params);
  void did_open(const nlohmann::json& params);
  void did_change(const nlohmann::json& params);
  void did_close(const nlohmann::json& params);
  void did_change_watched_files(const nlohmann::json& params);
  void initialized();
  void start_index();
  void send_queued();
  // Requests of the server to the client (their responses are ignored).
  void request_client(const std::string& method, nlohmann::json params);
  // Re-analyses the open documents that are `path` or see it, and publishes their diagnostics.
  void refresh(const std::string& path);
  void analyse(const Document& doc);
  void publish(const Document& doc);
  // Publishes the diagnostics of the files the open documents import and that are not open
  // themselves (what every analysis that loads the file reports there, once), when they
  // changed; a file that no longer has any gets an empty list once.
  void publish_imported();

  Sink send_;
  ServerOptions options_;
  DocumentStore docs_;
  std::map<std::string, std::unique_ptr<Analysis>> analyses_;  // by URI
  std::map<std::string, nlohmann::json> imported_published_;   // by URI: the last list sent
  std::string stdlib_;
  std::unique_ptr<WorkspaceIndex> workspace_;
  std::vector<std::string> folders_;  // canonical paths of the workspace folders
  bool work_done_progress_ = false;   // the client accepts window/workDoneProgress/create
  bool watch_registration_ = false;   // ... and registering didChangeWatchedFiles
  long long next_request_ = 1;
  std::mutex queue_mutex_;
  std::vector<nlohmann::json> queue_;  // from the indexing thread
  bool initialized_ = false;
  bool shutdown_ = false;
  bool exited_ = false;
};

// The features, over the server's documents and analyses (features.cpp, symbols.cpp,
// completion.cpp).
// The diagnostics of the analysed document itself, with a summary at each of its imports
// through which diagnostics of other files are reached.
nlohmann::json diagnostics_json(const Server& server, const Analysis& a);
// The diagnostics an analysis reports in one of the files it loaded.
nlohmann::json file_diagnostics_json(const Server& server, const Analysis& a, uint32_t file);
nlohmann::json hover(const Server& server, const nlohmann::json& params);
nlohmann::json definition(const Server& server, const nlohmann::json& params);
nlohmann::json references(const Server& server, const nlohmann::json& params);
nlohmann::json highlights(const Server& server, const nlohmann::json& params);
nlohmann::json prepare_rename(const Server& server, const nlohmann::json& params);
nlohmann::json rename(const Server& server, const nlohmann::json& params);
nlohmann::json formatting(const Server& server, const nlohmann::json& params);
nlohmann::json code_actions(const Server& server, const nlohmann::json& params);
nlohmann::json document_symbols(const Server& server, const nlohmann::json& params);
nlohmann::json completion(const Server& server, const nlohmann::json& params);
nlohmann::json workspace_symbols(const Server& server, const nlohmann::json& params);

}  // namespace coplan::lsp
